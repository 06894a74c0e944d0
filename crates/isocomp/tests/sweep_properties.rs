//! `isocomp::sweep`: every metric against an independent computation from the general synthesis
//! (`synthesis::synthesize`) and plain nalgebra decompositions, the passive worst angle against a brute-force
//! maximisation over forces (and its maximiser), refused postures (NaN synthesis metrics, defined kinematic
//! ones), chunking invariance of the bits, the 7-joint general path, and typed errors for bad input.

use isocomp::examples::{panda, puma_verotti2016};
use isocomp::mapping::JointStiffness;
use isocomp::sweep::{passive_angle, Metric, Sweep, SweepOutputs, SWEEP_ALIGN, SWEEP_CHUNK};
use isocomp::synthesis::Synthesizer;
use isocomp::synthesis::{synthesize, Arrangement, SynthesisParams, Target};
use isocomp::IsotropyError;
use nalgebra::{DMatrix, Matrix3, Point3, Vector3};
use proptest::prelude::*;
use screw_core::SerialChain;

/// Every metric of a sweep, owned.
#[derive(Debug, Clone, PartialEq)]
struct All {
    cond: Vec<f64>,
    sigma_min: Vec<f64>,
    manipulability: Vec<f64>,
    feasible: Vec<bool>,
    stability_margin: Vec<f64>,
    kc_max: Vec<f64>,
    passive_angle: Vec<f64>,
}

impl All {
    fn bits(&self) -> Vec<u64> {
        [
            &self.cond,
            &self.sigma_min,
            &self.manipulability,
            &self.stability_margin,
            &self.kc_max,
            &self.passive_angle,
        ]
        .iter()
        .flat_map(|v| v.iter().map(|x| x.to_bits()))
        .chain(self.feasible.iter().map(|&b| b as u64))
        .collect()
    }
}

fn run_all(s: &Sweep, qs: &[f64]) -> All {
    let n = qs.len() / s.dof();
    let mut a = All {
        cond: vec![0.0; n],
        sigma_min: vec![0.0; n],
        manipulability: vec![0.0; n],
        feasible: vec![false; n],
        stability_margin: vec![0.0; n],
        kc_max: vec![0.0; n],
        passive_angle: vec![0.0; n],
    };
    s.run_into(
        qs,
        SweepOutputs {
            cond: &mut a.cond,
            sigma_min: &mut a.sigma_min,
            manipulability: &mut a.manipulability,
            feasible: &mut a.feasible,
            stability_margin: &mut a.stability_margin,
            kc_max: &mut a.kc_max,
            passive_angle: &mut a.passive_angle,
        },
    )
    .unwrap();
    a
}

fn puma_sweep(arr: Arrangement) -> (SerialChain, JointStiffness, Target, Sweep) {
    let ex = puma_verotti2016();
    let kp = JointStiffness::diagonal(&ex.kp).unwrap();
    let t = Target::local(ex.cd, ex.cr);
    let s = Sweep::new(&ex.arm, &kp, &t, arr, &SynthesisParams::default()).unwrap();
    (ex.arm, kp, t, s)
}

/// A deterministic spread of postures in [−π, π]⁶ (a Weyl sequence), plus the paper's posture.
fn postures(n: usize, dof: usize) -> Vec<f64> {
    let mut q: Vec<f64> = (0..n * dof)
        .map(|i| ((i as f64 * 0.618_033_988_749_895).fract() * 2.0 - 1.0) * std::f64::consts::PI)
        .collect();
    if dof == 6 {
        q[..6].copy_from_slice(&puma_verotti2016().q);
    }
    q
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

/// The independent reference of one posture: the general synthesis, SVD of J, eigenvalues of the dense
/// sym(k_p + k_c), and the passive angle by its arccosine form from the 3×3 block of C_p.
fn check_against_general(
    arm: &SerialChain,
    kp: &JointStiffness,
    t: &Target,
    arr: Arrangement,
    q: &[f64],
    a: &All,
    i: usize,
) {
    let n = arm.dof();
    let j = arm.jacobian(q, &Point3::origin()).unwrap();
    let sv = j.clone().svd(false, false).singular_values;
    let (smax, smin) = (sv.max(), sv.min());
    let gram = &j * j.transpose();
    let manip = gram.determinant().sqrt();
    assert!(
        rel(a.cond[i], smax / smin) < 1e-10,
        "cond {} vs {}",
        a.cond[i],
        smax / smin
    );
    assert!(rel(a.sigma_min[i], smin) < 1e-10);
    assert!(rel(a.manipulability[i], manip) < 1e-8 * (smax / smin));
    match synthesize(arm, q, kp, t, arr, &SynthesisParams::default()) {
        Ok(s) => {
            // The total joint stiffness: parallel k_p + k_c, serial the springs in series.
            let m = match arr {
                Arrangement::Parallel => &s.kc_joint + kp.to_matrix(),
                Arrangement::Serial if n == 6 => {
                    let c = kp.to_matrix().try_inverse().unwrap()
                        + s.kc_joint.clone().try_inverse().unwrap();
                    c.try_inverse().unwrap()
                }
                Arrangement::Serial => s.realise().unwrap().total_joint,
            };
            let sym = (&m + m.transpose()) * 0.5;
            let lmin = sym.symmetric_eigenvalues().min();
            let scale = sym.amax();
            assert!(
                (a.stability_margin[i] - lmin).abs() < 1e-9 * scale,
                "margin {} vs {lmin}",
                a.stability_margin[i]
            );
            assert_eq!(a.feasible[i], lmin > 0.0);
            let report = s.report(&Default::default()).unwrap();
            assert_eq!(a.feasible[i], report.stable);
            assert!((report.min_joint_eigenvalue - lmin).abs() < 1e-9 * scale);
            let kmax = s.kc_joint.amax();
            assert!(rel(a.kc_max[i], kmax) < 1e-9, "{} vs {kmax}", a.kc_max[i]);
            let blk = s.c_p.matrix.fixed_view::<3, 3>(0, 0).into_owned();
            let ev = blk.symmetric_eigenvalues();
            let (a1, a3) = (ev.max(), ev.min());
            let acos = (2.0 * (a1 * a3).sqrt() / (a1 + a3)).acos().to_degrees();
            // acos loses half the digits near 0: compare at the arccosine's own precision.
            assert!(
                (a.passive_angle[i] - acos).abs() < 1e-6,
                "passive angle {} vs {acos}",
                a.passive_angle[i]
            );
        }
        Err(_) => {
            assert!(!a.feasible[i]);
            assert!(a.stability_margin[i].is_nan());
            assert!(a.kc_max[i].is_nan());
            assert!(a.passive_angle[i].is_nan());
        }
    }
}

#[test]
fn puma_metrics_match_the_general_synthesis_and_svd() {
    for arr in [Arrangement::Parallel, Arrangement::Serial] {
        let (arm, kp, t, s) = puma_sweep(arr);
        let qs = postures(300, 6);
        let a = run_all(&s, &qs);
        for i in 0..300 {
            check_against_general(&arm, &kp, &t, arr, &qs[6 * i..6 * i + 6], &a, i);
        }
        // The paper's posture is feasible in the parallel arrangement (Verotti et al. 2016 §11.1).
        if arr == Arrangement::Parallel {
            assert!(a.feasible[0] && a.stability_margin[0] > 0.0);
        }
    }
}

#[test]
fn paper_posture_kc_max_is_the_largest_joint_gain_of_eq_89() {
    let ex = puma_verotti2016();
    let kp = JointStiffness::diagonal(&ex.kp).unwrap();
    let t = Target::local(ex.cd, ex.cr);
    let f = Synthesizer::new(
        &ex.arm,
        &kp,
        &t,
        Arrangement::Parallel,
        &SynthesisParams::default(),
    )
    .unwrap();
    let kc = f.synthesize(&ex.q).unwrap().kc_joint;
    let (_, _, _, s) = puma_sweep(Arrangement::Parallel);
    let a = run_all(&s, &ex.q);
    assert_eq!(a.kc_max[0], kc.amax());
    // k_c[3, 3] = −163.36 (eq. 89) is one entry: the maximum is at least that.
    assert!(a.kc_max[0] >= 163.36);
}

#[test]
fn refused_postures_have_nan_synthesis_metrics_and_defined_kinematics() {
    let (_, _, _, s) = puma_sweep(Arrangement::Parallel);
    // q = 0: joints 4 and 6 aligned (wrist singular); q5 = 1e-7: cond ≈ 1e7 > 1e4.
    let mut qs = vec![0.0; 6];
    qs.extend_from_slice(&[0.3, 0.4, -0.6, 0.2, 1e-7, 0.1]);
    let a = run_all(&s, &qs);
    for i in 0..2 {
        assert!(!a.feasible[i]);
        assert!(
            a.stability_margin[i].is_nan() && a.kc_max[i].is_nan() && a.passive_angle[i].is_nan()
        );
    }
    assert!(a.cond[0] > 1e12 && a.sigma_min[0] < 1e-12);
    assert!(a.cond[1] > 1e6 && a.cond[1].is_finite() && a.manipulability[1] > 0.0);
}

#[test]
fn chunk_starts_on_pack_boundaries_keep_the_bits() {
    let (_, _, _, s) = puma_sweep(Arrangement::Parallel);
    let count = 3 * SWEEP_CHUNK + 37;
    let mut qs = postures(count, 6);
    // Sprinkle refusals (the scalar fallback) through the packs.
    for i in (5..count).step_by(97) {
        qs[6 * i..6 * i + 6].fill(0.0);
    }
    let whole = run_all(&s, &qs);
    for split in [SWEEP_ALIGN, 100 * SWEEP_ALIGN, 2 * SWEEP_CHUNK] {
        let a = run_all(&s, &qs[..6 * split]);
        let b = run_all(&s, &qs[6 * split..]);
        // bits() lays the metrics one after the other: compare metric by metric.
        let (aa, bb, w) = (a.bits(), b.bits(), whole.bits());
        let (na, nb) = (split, count - split);
        for m in 0..6 {
            let ws = &w[m * count..(m + 1) * count];
            assert_eq!(
                &ws[..na],
                &aa[m * na..(m + 1) * na],
                "metric {m}, split {split}"
            );
            assert_eq!(
                &ws[na..],
                &bb[m * nb..(m + 1) * nb],
                "metric {m}, split {split}"
            );
        }
    }
    // Reproducible: any split, the single call's bits.
    let r = s.clone().reproducible(true);
    let whole = run_all(&r, &qs).bits();
    let a = run_all(&r, &qs[..6 * 7]).bits();
    let b = run_all(&r, &qs[6 * 7..]).bits();
    for m in 0..6 {
        assert_eq!(&whole[m * count..m * count + 7], &a[m * 7..(m + 1) * 7]);
        assert_eq!(
            &whole[m * count + 7..(m + 1) * count],
            &b[m * (count - 7)..(m + 1) * (count - 7)]
        );
    }
}

#[test]
fn only_the_wanted_outputs_are_written_and_agree_with_the_full_run() {
    let (_, _, _, s) = puma_sweep(Arrangement::Parallel);
    let qs = postures(500, 6);
    let all = run_all(&s, &qs);
    let mut kc = vec![-1.0; 500];
    let mut feas = vec![true; 500];
    s.run_into(
        &qs,
        SweepOutputs {
            kc_max: &mut kc,
            feasible: &mut feas,
            ..SweepOutputs::default()
        },
    )
    .unwrap();
    assert_eq!(
        kc.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        all.kc_max.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
    );
    assert_eq!(feas, all.feasible);
    let mut angle = vec![0.0; 500];
    s.run_into(
        &qs,
        SweepOutputs {
            passive_angle: &mut angle,
            ..SweepOutputs::default()
        },
    )
    .unwrap();
    assert_eq!(
        angle.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        all.passive_angle
            .iter()
            .map(|x| x.to_bits())
            .collect::<Vec<_>>()
    );
}

#[test]
fn panda_runs_the_general_path_with_the_same_metrics() {
    let ex = panda();
    let kp = JointStiffness::diagonal(&ex.kp).unwrap();
    let t = Target::local(ex.cd, ex.cr);
    for arr in [Arrangement::Parallel, Arrangement::Serial] {
        let s = Sweep::new(&ex.arm, &kp, &t, arr, &SynthesisParams::default()).unwrap();
        assert_eq!(s.dof(), 7);
        let mut qs = postures(60, 7);
        qs[..7].copy_from_slice(&ex.q);
        let a = run_all(&s, &qs);
        for i in 0..60 {
            check_against_general(&ex.arm, &kp, &t, arr, &qs[7 * i..7 * i + 7], &a, i);
        }
        assert!(a.feasible[0], "the Panda's nominal posture");
    }
}

#[test]
fn bad_input_gets_typed_errors() {
    let (_, kp, t, s) = puma_sweep(Arrangement::Parallel);
    let mut out = vec![0.0; 2];
    let e = s
        .run_into(
            &[0.0; 7],
            SweepOutputs {
                cond: &mut out,
                ..SweepOutputs::default()
            },
        )
        .unwrap_err();
    assert!(matches!(
        e,
        IsotropyError::DimensionMismatch { found: 7, .. }
    ));
    let e = s
        .run_into(
            &[0.0; 6],
            SweepOutputs {
                cond: &mut out,
                ..SweepOutputs::default()
            },
        )
        .unwrap_err();
    assert!(matches!(
        e,
        IsotropyError::DimensionMismatch {
            expected: 1,
            found: 2,
            ..
        }
    ));
    let mut one = vec![false; 1];
    let mut q = [0.1; 6];
    q[2] = f64::NAN;
    let e = s
        .run_into(
            &q,
            SweepOutputs {
                feasible: &mut one,
                ..SweepOutputs::default()
            },
        )
        .unwrap_err();
    assert!(matches!(e, IsotropyError::NonFinite { .. }));
    // Empty batch: nothing to do, no error.
    s.run_into(&[], SweepOutputs::default()).unwrap();
    let arm5 = SerialChain::from_dh(&[0.0; 5], &[0.1; 5], &[0.5; 5]).unwrap();
    let kp5 = JointStiffness::diagonal(&[100.0; 5]).unwrap();
    let e = Sweep::new(
        &arm5,
        &kp5,
        &t,
        Arrangement::Parallel,
        &SynthesisParams::default(),
    )
    .unwrap_err();
    assert!(matches!(e, IsotropyError::TooFewJoints { n: 5 }));
    let ex = panda();
    let e = Sweep::new(
        &ex.arm,
        &kp,
        &t,
        Arrangement::Parallel,
        &SynthesisParams::default(),
    )
    .unwrap_err();
    assert!(matches!(
        e,
        IsotropyError::DimensionMismatch {
            expected: 7,
            found: 6,
            ..
        }
    ));
    let kp7 = JointStiffness::diagonal(&ex.kp).unwrap();
    let e = Sweep::new(
        &ex.arm,
        &kp7,
        &Target::local(-1.0, 1e-3),
        Arrangement::Parallel,
        &SynthesisParams::default(),
    )
    .unwrap_err();
    assert!(matches!(e, IsotropyError::NonPositive { .. }));
    for m in Metric::ALL {
        assert_eq!(Metric::from_name(m.name()), Some(m));
    }
}

/// An SPD 3×3 matrix with eigenvalues spread over `spread` decades.
fn spd3() -> impl Strategy<Value = Matrix3<f64>> {
    (
        prop::array::uniform3(-1.0f64..1.0),
        prop::array::uniform3(0.0f64..4.0),
        -6.0f64..0.0,
    )
        .prop_map(|(axis, logs, scale)| {
            let v = Vector3::from(axis);
            let rot = nalgebra::Rotation3::new(v * 1.5);
            let d = Matrix3::from_diagonal(&Vector3::from(logs.map(|l| 10f64.powf(l + scale))));
            rot.matrix() * d * rot.matrix().transpose()
        })
}

fn angle_deg(a: &Matrix3<f64>, f: &Vector3<f64>) -> f64 {
    let d = a * f;
    (d.dot(f) / (d.norm() * f.norm()))
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees()
}

proptest! {
    /// No force does worse than the formula, and the Kantorovich maximiser attains it.
    #[test]
    fn passive_angle_is_the_worst_force_displacement_angle(a in spd3(), fs in prop::collection::vec(prop::array::uniform3(-1.0f64..1.0), 64)) {
        let worst = passive_angle(&a);
        prop_assert!((0.0..90.0).contains(&worst));
        for f in fs {
            let f = Vector3::from(f);
            prop_assume!(f.norm() > 1e-3);
            prop_assert!(angle_deg(&a, &f) <= worst + 1e-7, "{} > {worst}", angle_deg(&a, &f));
        }
        let e = a.symmetric_eigen();
        let (i1, i3) = (e.eigenvalues.imax(), e.eigenvalues.imin());
        let (a1, a3) = (e.eigenvalues[i1], e.eigenvalues[i3]);
        let f = e.eigenvectors.column(i1) * a3.sqrt() + e.eigenvectors.column(i3) * a1.sqrt();
        prop_assert!((angle_deg(&a, &f) - worst).abs() < 1e-6, "{} vs {worst}", angle_deg(&a, &f));
    }

    /// The angle depends only on the shape of A: scaling and rotating A leave it unchanged.
    #[test]
    fn passive_angle_is_scale_and_rotation_invariant(a in spd3(), s in 1e-3f64..1e3, axis in prop::array::uniform3(-2.0f64..2.0)) {
        let r = nalgebra::Rotation3::new(Vector3::from(axis));
        let b = r.matrix() * a * r.matrix().transpose() * s;
        prop_assert!((passive_angle(&a) - passive_angle(&b)).abs() < 1e-8);
    }

    /// Random postures: the sweep's metrics are the general path's.
    #[test]
    fn random_postures_agree_with_the_general_path(q in prop::collection::vec(-3.1f64..3.1, 6 * 8)) {
        let (arm, kp, t, s) = puma_sweep(Arrangement::Parallel);
        let a = run_all(&s, &q);
        for i in 0..8 {
            check_against_general(&arm, &kp, &t, Arrangement::Parallel, &q[6 * i..6 * i + 6], &a, i);
        }
    }
}

#[test]
fn full_joint_stiffness_matrices_are_used_in_the_margin() {
    let ex = puma_verotti2016();
    let k = DMatrix::from_fn(6, 6, |r, c| if r == c { ex.kp[r] } else { 20.0 });
    let kp = JointStiffness::full(k).unwrap();
    let t = Target::local(ex.cd, ex.cr);
    for arr in [Arrangement::Parallel, Arrangement::Serial] {
        let s = Sweep::new(&ex.arm, &kp, &t, arr, &SynthesisParams::default()).unwrap();
        let qs = postures(64, 6);
        let a = run_all(&s, &qs);
        for i in 0..64 {
            check_against_general(&ex.arm, &kp, &t, arr, &qs[6 * i..6 * i + 6], &a, i);
        }
    }
}
