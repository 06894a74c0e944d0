//! The synthesis report on the §11 PUMA: what it says for a conservative (local) and a non-conservative
//! (screw-A) control, in numbers and in its printed form.

use isocomp::classify::ClassifyParams;
use isocomp::mapping::JointStiffness;
use isocomp::synthesis::{synthesize, Arrangement, SynthesisParams, Target};
use nalgebra::Vector3;
use screw_core::{SerialChain, Wrench};

fn puma() -> SerialChain {
    let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
    let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
    let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
    SerialChain::from_dh(&d, &a, &alpha).unwrap()
}

fn qe() -> [f64; 6] {
    [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians)
}

fn kp() -> JointStiffness {
    JointStiffness::diagonal(&[550.0, 470.0, 630.0, 770.0, 660.0, 530.0]).unwrap()
}

#[test]
fn local_report() {
    let s = synthesize(
        &puma(),
        &qe(),
        &kp(),
        &Target::local(2e-3, 1.7e-3),
        Arrangement::Parallel,
        &SynthesisParams::default(),
    )
    .unwrap();
    let r = &s.report(&ClassifyParams::default()).unwrap();
    let labels: Vec<&str> = r.checks.iter().map(|c| c.label).collect();
    assert_eq!(labels, ["f_x", "f_y", "f_z", "m_x", "m_y", "m_z"]);
    assert!(r
        .checks
        .iter()
        .all(|c| c.holds && c.angle_deg.is_some_and(|a| a < 1e-8)));
    // Pure forces give no rotation and pure moments no displacement: those angles are None.
    assert!(r.checks[0].classification.moment_rotation_deg.is_none());
    assert!(r.checks[3].classification.force_displacement_deg.is_none());
    assert!(r
        .joint_sym_eigenvalues
        .as_slice()
        .windows(2)
        .all(|w| w[0] <= w[1]));
    assert_eq!(r.min_joint_eigenvalue, r.joint_sym_eigenvalues[0]);
    assert!((r.jacobian_cond - 15.0).abs() < 0.1, "{}", r.jacobian_cond);
    assert!(!r.non_conservative && r.kc_cartesian.relative_skew() < 1e-12);
    let text = r.to_string();
    assert!(
        text.contains("all hold")
            && text.contains("statically stable")
            && text.contains("conservative")
    );
    assert!(text.contains("8.31"));
}

#[test]
fn screw_a_report_flags_non_conservative_control() {
    let p = puma().base_from_tip(&qe()).unwrap().translation.vector;
    let task = Wrench::new(
        Vector3::y(),
        Vector3::y() * 0.02,
        (p + Vector3::new(0.05, 0.0, 0.0)).into(),
    );
    let s = synthesize(
        &puma(),
        &qe(),
        &kp(),
        &Target::screw_a(2e-3, 1.7e-3, task),
        Arrangement::Serial,
        &SynthesisParams::default(),
    )
    .unwrap();
    let r = &s.report(&ClassifyParams::default()).unwrap();
    let labels: Vec<&str> = r.checks.iter().map(|c| c.label).collect();
    assert_eq!(labels, ["task", "x", "y", "z"]);
    assert!(r.all_checks_hold, "{r}");
    // Twist pitch of eq. 43 on every check: ν = c_d / (c_r λ).
    let nu = 2e-3 / (1.7e-3 * 0.02);
    assert!(r
        .checks
        .iter()
        .all(|c| (c.classification.twist_pitch.unwrap() - nu).abs() < 1e-6 * nu));
    assert!(r.non_conservative);
    assert!(r.kc_cartesian.skew_norm > 1e-3 * r.kc_cartesian.norm);
    assert!(r.kc_joint.skew_norm > 1e-3 * r.kc_joint.norm);
    assert!(r.to_string().contains("non-conservative"));
    assert!(r.stable);
    // The target itself is not symmetric: the skew part comes from S(p) and S(r).
    let k = s.target.stiffness.matrix;
    assert!((k - k.transpose()).norm() > 1e-3 * k.norm());
}
