//! Verotti et al. 2016 §11: the PUMA example (local isotropy, parallel arrangement) reproduces eq. 86, 87, 88 and 89 to
//! every printed digit. Inputs and printed matrices come from `tests/golden/puma_verotti2016.json`, shared with
//! the Python test suite.

use isocomp::classify::local_form;
use isocomp::classify::ClassifyParams;
use isocomp::mapping::JointStiffness;
use isocomp::synthesis::{synthesize, Arrangement, Synthesis, SynthesisParams, Target};
use nalgebra::{DMatrix, Point3};
use screw_core::SerialChain;
use serde_json::Value;

fn golden() -> Value {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/golden/puma_verotti2016.json"
    );
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn vec_of(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn matrix_of(v: &Value) -> (DMatrix<f64>, i32) {
    let rows: Vec<Vec<f64>> = v["matrix"].as_array().unwrap().iter().map(vec_of).collect();
    let m = DMatrix::from_fn(rows.len(), rows[0].len(), |r, c| rows[r][c]);
    (m, v["decimals"].as_i64().unwrap() as i32)
}

fn synthesis(g: &Value) -> Synthesis {
    let alpha: Vec<f64> = vec_of(&g["dh"]["alpha_deg"])
        .into_iter()
        .map(f64::to_radians)
        .collect();
    let arm = SerialChain::from_dh(&vec_of(&g["dh"]["d"]), &vec_of(&g["dh"]["a"]), &alpha).unwrap();
    let q: Vec<f64> = vec_of(&g["q_deg"])
        .into_iter()
        .map(f64::to_radians)
        .collect();
    let kp = JointStiffness::diagonal(&vec_of(&g["kp"])).unwrap();
    let tool = vec_of(&g["tool_point_in_tip"]);
    let target = Target::local(g["c_d"].as_f64().unwrap(), g["c_r"].as_f64().unwrap())
        .with_tool_point(Point3::new(tool[0], tool[1], tool[2]));
    assert_eq!(g["kind"], "local");
    assert_eq!(g["arrangement"], "parallel");
    synthesize(
        &arm,
        &q,
        &kp,
        &target,
        Arrangement::Parallel,
        &SynthesisParams::default(),
    )
    .unwrap()
}

/// Every computed entry must round to the printed one: `|x − printed| ≤ ½·10^−decimals` (plus 1e-9 for the
/// binary representation of the printed decimal).
fn assert_rounds_to(name: &str, computed: &DMatrix<f64>, printed: &DMatrix<f64>, decimals: i32) {
    assert_eq!(computed.shape(), printed.shape(), "{name} shape");
    let half_ulp = 0.5 * 10f64.powi(-decimals);
    let mut worst = 0.0f64;
    for r in 0..printed.nrows() {
        for c in 0..printed.ncols() {
            let err = (computed[(r, c)] - printed[(r, c)]).abs();
            worst = worst.max(err / half_ulp);
            assert!(
                err <= half_ulp + 1e-9,
                "{name}[{r},{c}] = {:.6} does not round to the printed {:.*}",
                computed[(r, c)],
                decimals as usize,
                printed[(r, c)]
            );
        }
    }
    eprintln!("{name}: worst |error| = {worst:.3} of half a printed unit");
}

fn to_dmatrix(m: &nalgebra::Matrix6<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(6, 6, |r, c| m[(r, c)])
}

#[test]
fn eq86_jacobian() {
    let g = golden();
    let s = synthesis(&g);
    let (printed, dec) = matrix_of(&g["eq86_J"]);
    assert_rounds_to(
        "J (eq. 86)",
        &DMatrix::from_fn(6, 6, |r, c| s.j[(r, c)]),
        &printed,
        dec,
    );
}

#[test]
fn eq87_passive_stiffness() {
    let g = golden();
    let s = synthesis(&g);
    let (printed, dec) = matrix_of(&g["eq87_Kp"]);
    assert_rounds_to("K_p (eq. 87)", &to_dmatrix(&s.k_p.matrix), &printed, dec);
    // The Schur-complement route of eq. 52–54 agrees with a direct inverse of C_p.
    let direct = s.c_p.matrix.try_inverse().unwrap();
    assert!((direct - s.k_p.matrix).norm() < 1e-9 * direct.norm());
}

#[test]
fn eq88_control_stiffness() {
    let g = golden();
    let s = synthesis(&g);
    let (printed, dec) = matrix_of(&g["eq88_Kc"]);
    assert_rounds_to("K_c (eq. 88)", &to_dmatrix(&s.k_c.matrix), &printed, dec);
}

#[test]
fn eq89_joint_control_stiffness() {
    let g = golden();
    let s = synthesis(&g);
    let (printed, dec) = matrix_of(&g["eq89_kc"]);
    assert_rounds_to("k_c (eq. 89)", &s.kc_joint, &printed, dec);
}

#[test]
fn result_is_local_stable_and_conservative() {
    let g = golden();
    let s = synthesis(&g);
    let (cd, cr) = local_form(&s.realise().unwrap().c.matrix)
        .expect("the realised compliance is of local form");
    assert!((cd - 2.0e-3).abs() < 1e-12 && (cr - 1.7e-3).abs() < 1e-12);
    let r = &s.report(&ClassifyParams::default()).unwrap();
    assert!(r.all_checks_hold, "{r}");
    assert_eq!(r.checks.len(), 6);
    assert!(r.target_residual < 1e-10);
    let want = g["min_eigenvalue_kp_plus_kc"]["value"].as_f64().unwrap();
    assert!(
        (r.min_joint_eigenvalue - want).abs() <= 0.005,
        "{}",
        r.min_joint_eigenvalue
    );
    assert!(r.stable && !r.non_conservative);
    // The synthesised joint control itself is indefinite (eq. 89 has k_c[3,3] < 0).
    assert!(s.kc_joint[(3, 3)] < 0.0);
}

#[test]
fn eq88_recovered_from_eq89() {
    // The inverse map of eq. 70 for n = 6: K_c = (J k_c⁻¹ Jᵀ)⁻¹ = J⁻ᵀ k_c J⁻¹.
    let g = golden();
    let s = synthesis(&g);
    let k_c = isocomp::mapping::cartesian_stiffness(&s.j, &s.kc_joint, s.point).unwrap();
    let (printed, dec) = matrix_of(&g["eq88_Kc"]);
    assert_rounds_to("K_c from k_c", &to_dmatrix(&k_c.matrix), &printed, dec);
}
