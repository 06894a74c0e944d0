//! Property tests of the stiffness ↔ compliance mapping (Verotti et al. 2016 eq. 3, 5, 50–54) and of changes of reference
//! point, on random arms away from singularity.

use isocomp::mapping::{
    cartesian_compliance, compliance_at, cond6, joint_stiffness, stiffness_at, stiffness_blocks,
    ComplianceBlocks, JointStiffness,
};
use nalgebra::{DMatrix, Matrix6, Point3, Vector3};
use proptest::prelude::*;
use screw_core::strategies::{chain_and_posture_away_from_singularity, vector3};
use screw_core::{SerialChain, Wrench};

fn spd(n: usize) -> impl Strategy<Value = DMatrix<f64>> {
    (
        prop::collection::vec(-1.0..1.0f64, n * n),
        prop::collection::vec(50.0..2000.0f64, n),
    )
        .prop_map(move |(l, d)| {
            let l = DMatrix::from_row_slice(n, n, &l) * 10.0;
            &l * l.transpose() + DMatrix::from_diagonal(&nalgebra::DVector::from_vec(d))
        })
}

/// The small motion of the tool point `tool` (tip coordinates) between postures `q − δq` and `q + δq`,
/// halved: `[δp; δθ]` with `δθ` the rotation vector of `R₊ R₋ᵀ`, halved.
fn central_motion(arm: &SerialChain, q: &[f64], dq: &[f64], tool: &Point3<f64>) -> [f64; 6] {
    let plus: Vec<f64> = q.iter().zip(dq).map(|(a, b)| a + b).collect();
    let minus: Vec<f64> = q.iter().zip(dq).map(|(a, b)| a - b).collect();
    let tp = arm.base_from_tip(&plus).unwrap();
    let tm = arm.base_from_tip(&minus).unwrap();
    let dp = (tp * tool - tm * tool) / 2.0;
    // Quaternion log: accurate for tiny angles (the rotation-matrix route goes through acos).
    let dth = (tp.rotation * tm.rotation.inverse()).scaled_axis() / 2.0;
    [dp.x, dp.y, dp.z, dth.x, dth.y, dth.z]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Finite differences of the forward kinematics: a wrench `w` at the tool point deflects the joints by
    /// `δq = k⁻¹ Jᵀ w` (joint-space equilibrium); the resulting motion of the tool, computed by central
    /// differences of the forward kinematics, is `C w` with `C = J k⁻¹ Jᵀ` (eq. 5), up to O(ε²).
    #[test]
    fn compliance_predicts_the_finite_difference_motion(
        (arm, q) in chain_and_posture_away_from_singularity(7, 100.0),
        k in spd(7),
        tool in vector3(0.2),
        f in vector3(1.0),
        m in vector3(1.0),
    ) {
        let tool = Point3::from(tool);
        let j = arm.jacobian(&q, &tool).unwrap();
        let p = arm.base_from_tip(&q).unwrap() * tool;
        let kj = JointStiffness::full(k.clone()).unwrap();
        let c = cartesian_compliance(&j, &kj, p).unwrap();
        let w = Wrench::new(f, m, p);
        let tau = j.transpose() * w.to_vector();
        let dq = k.clone().cholesky().unwrap().solve(&tau);
        let t = c.twist(&w).to_vector();
        for eps in [1e-3, 1e-4] {
            let dqe: Vec<f64> = dq.iter().map(|x| x * eps).collect();
            let fd = central_motion(&arm, &q, &dqe, &tool);
            let err: f64 = (0..6).map(|i| (fd[i] / eps - t[i]).powi(2)).sum::<f64>().sqrt();
            // Central differences are second-order: the truncation error is ~ε²|δq|²|t| with |δq| ≲ 1e-2 here,
            // far below 1e-6 |t|; the 1e-14 floor covers the rounding of the forward kinematics divided by ε.
            prop_assert!(err <= 1e-6 * t.norm() + 1e-14 / eps, "eps {eps}: err {err}, |t| {}", t.norm());
        }
    }

    /// Changing the tool point: the compliance computed from the Jacobian at Q equals the one at P moved to Q
    /// by congruence; likewise the stiffness.
    #[test]
    fn change_of_reference_point(
        (arm, q) in chain_and_posture_away_from_singularity(6, 100.0),
        kd in prop::collection::vec(50.0..2000.0f64, 6),
        tool in vector3(0.3),
    ) {
        let k = JointStiffness::diagonal(&kd).unwrap();
        let pose = arm.base_from_tip(&q).unwrap();
        let p = Point3::from(pose.translation.vector);
        let qpt = pose * Point3::from(tool);
        let c_p = cartesian_compliance(&arm.jacobian(&q, &Point3::origin()).unwrap(), &k, p).unwrap();
        let c_q = cartesian_compliance(&arm.jacobian(&q, &Point3::from(tool)).unwrap(), &k, qpt).unwrap();
        let moved = compliance_at(&c_p.matrix, &p, &qpt);
        prop_assert!((moved - c_q.matrix).norm() <= 1e-10 * c_q.matrix.norm());
        prop_assert!((c_p.at(qpt).matrix - c_q.matrix).norm() <= 1e-10 * c_q.matrix.norm());
        let k_p = c_p.matrix.try_inverse().unwrap();
        let k_q = c_q.matrix.try_inverse().unwrap();
        prop_assert!((stiffness_at(&k_p, &p, &qpt) - k_q).norm() <= 1e-8 * k_q.norm());
    }

    /// eq. 52–54 invert the compliance, and for n = 6 the pull-back `Jᵀ C⁻¹ J` recovers k (full or diagonal).
    #[test]
    fn schur_blocks_and_pull_back(
        (arm, q) in chain_and_posture_away_from_singularity(6, 100.0),
        k in spd(6),
    ) {
        let j = arm.jacobian(&q, &Point3::origin()).unwrap();
        let c = cartesian_compliance(&j, &JointStiffness::full(k.clone()).unwrap(), Point3::origin()).unwrap();
        // A backward-stable inverse satisfies ‖K C − I‖ ≲ ε·cond(C); the pull-back scales that error by ‖J‖²‖K‖.
        let cond = cond6(&c.matrix);
        let k_direct = c.matrix.cholesky().unwrap().inverse();
        let err = (k_direct * c.matrix - Matrix6::identity()).norm();
        prop_assert!(err < 100.0 * f64::EPSILON * cond, "{err}, cond {cond}");
        let back = joint_stiffness(&j, &k_direct);
        let bound = 100.0 * f64::EPSILON * cond * j.norm_squared() * k_direct.norm();
        prop_assert!((&back - &k).norm() <= bound, "{} > {bound}", (&back - &k).norm());
        // The Schur complements of eq. 52–54 give the same blocks; they also amplify rounding by the
        // conditioning of the diagonal blocks A and B.
        let blocks = ComplianceBlocks::of(&c.matrix);
        let cond3 = |m: &nalgebra::Matrix3<f64>| {
            let sv = m.svd_unordered(false, false).singular_values;
            sv.max() / sv.min()
        };
        let schur = stiffness_blocks(&blocks).unwrap().to_matrix();
        let gap = (schur - k_direct).norm() / k_direct.norm();
        let bound = 100.0 * f64::EPSILON * cond * cond3(&blocks.a).max(cond3(&blocks.b));
        prop_assert!(gap <= bound, "{gap} > {bound}");
        // ComplianceBlocks round-trips a symmetric matrix.
        prop_assert_eq!(ComplianceBlocks::of(&c.matrix).to_matrix(), c.matrix);
    }
}

#[test]
fn redundant_pull_back_is_a_projection_not_k() {
    // 7 joints: Jᵀ C⁻¹ J = k^{1/2} Π k^{1/2}-like, of rank 6, not k.
    let arm = SerialChain::from_dh(
        &[0.3, 0.1, 0.2, 0.4, 0.1, 0.2, 0.15],
        &[0.2, 0.4, 0.1, 0.3, 0.2, 0.1, 0.25],
        &[1.2, -0.7, 0.9, -1.3, 0.8, -0.4, 1.0],
    )
    .unwrap();
    let q = [0.3, -0.5, 0.8, 1.1, -0.4, 0.6, 0.2];
    let j = arm.jacobian(&q, &Point3::origin()).unwrap();
    let k = JointStiffness::diagonal(&[500.0, 400.0, 300.0, 600.0, 200.0, 700.0, 350.0]).unwrap();
    let c = cartesian_compliance(&j, &k, Point3::origin()).unwrap();
    let back = joint_stiffness(&j, &c.matrix.try_inverse().unwrap());
    let sv = back.clone().svd(false, false).singular_values;
    assert!(sv.min() < 1e-9 * sv.max(), "rank 6: {sv:?}");
    assert!((&back - k.to_matrix()).norm() > 1.0);
    // …but it reproduces C: J (Jᵀ K J)⁺ Jᵀ = C.
    let pinv = back.pseudo_inverse(1e-9 * sv.max()).unwrap();
    let again: Matrix6<f64> = &j * pinv * j.transpose();
    assert!((again - c.matrix).norm() < 1e-8 * c.matrix.norm());
    let _ = Vector3::<f64>::zeros();
}
