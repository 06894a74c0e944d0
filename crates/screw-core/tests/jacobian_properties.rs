//! Property tests of forward kinematics and Jacobians on random chains (DH standard/modified, prismatic joints,
//! arbitrary URDF-like axes, random tool offsets and tool points).
mod common;
use nalgebra::{Isometry3, Matrix6xX, Point3, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;
use screw_core::strategies::{
    chain_and_posture_away_from_singularity, chain_posture_point, dh_chain, posture,
};
use screw_core::{adjoint, JointKind, SerialChain};

/// Forward kinematics written out from the public joint data, as the plain product
/// `Π (origin_i · motion_i(q_i + offset_i)) · tip`: the reference the optimised implementation must match.
fn reference_fk(arm: &SerialChain, q: &[f64]) -> Isometry3<f64> {
    let mut t = Isometry3::identity();
    for (j, &qi) in arm.joints().iter().zip(q) {
        let s = qi + j.offset;
        let motion = match j.kind {
            JointKind::Revolute => Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&j.axis, s),
            ),
            JointKind::Prismatic => {
                Isometry3::translation(j.axis.x * s, j.axis.y * s, j.axis.z * s)
            }
            _ => unreachable!("only two joint kinds exist"),
        };
        t = t * j.origin * motion;
    }
    t * arm.tip()
}

/// Central finite difference of FK: linear part from the tool point's motion, angular part from
/// `log(R(q + h eᵢ) R(q − h eᵢ)ᵀ) / 2h` (the rotation increment in base axes).
fn fd_jacobian(arm: &SerialChain, q: &[f64], p: &Point3<f64>, h: f64) -> Matrix6xX<f64> {
    let n = q.len();
    let mut j = Matrix6xX::zeros(n);
    for i in 0..n {
        let mut qp = q.to_vec();
        let mut qm = q.to_vec();
        qp[i] += h;
        qm[i] -= h;
        let tp = arm.base_from_tip(&qp).unwrap();
        let tm = arm.base_from_tip(&qm).unwrap();
        let lin = ((tp * p) - (tm * p)) / (2.0 * h);
        let ang = (tp.rotation * tm.rotation.inverse()).scaled_axis() / (2.0 * h);
        j.fixed_view_mut::<3, 1>(0, i).copy_from(&lin);
        j.fixed_view_mut::<3, 1>(3, i).copy_from(&ang);
    }
    j
}

fn max_abs(m: &Matrix6xX<f64>) -> f64 {
    m.iter().fold(0.0, |a, x| a.max(x.abs()))
}

proptest! {
    #![proptest_config(common::config(256))]

    #[test]
    fn fk_equals_product_of_joint_transforms((arm, q, _p) in chain_posture_point(7)) {
        let fast = arm.base_from_tip(&q).unwrap();
        let slow = reference_fk(&arm, &q);
        prop_assert!((fast.translation.vector - slow.translation.vector).norm() < 1e-12);
        prop_assert!(fast.rotation.angle_to(&slow.rotation) < 1e-12);
        // The last pose of base_from_joints is the tip; each earlier one is the frame after that joint's motion.
        let frames = arm.base_from_joints(&q).unwrap();
        prop_assert_eq!(frames.len(), q.len() + 1);
        let last = frames[q.len()];
        prop_assert!((last.translation.vector - slow.translation.vector).norm() < 1e-12);
    }

    #[test]
    fn jacobian_is_the_finite_difference_of_fk((arm, q, p) in chain_posture_point(7)) {
        let j = arm.jacobian(&q, &p).unwrap();
        let fd = fd_jacobian(&arm, &q, &p, 1e-6);
        let err = max_abs(&(&j - &fd));
        // Truncation O(h²) and round-off O(ε|P|/h) are both below 1e-8 for these sizes; a wrong sign, axis or
        // point gives an error of order one.
        prop_assert!(err < 1e-7, "max |J − FD| = {err:e}\nJ = {j}\nFD = {fd}");
    }

    #[test]
    fn jacobian_into_returns_fk_and_fills_every_column((arm, q, p) in chain_posture_point(7)) {
        let mut out = Matrix6xX::from_element(q.len(), f64::NAN);
        let tip = arm.jacobian_into(&q, &p, &mut out).unwrap();
        prop_assert!(out.iter().all(|x| x.is_finite()));
        let fk = arm.base_from_tip(&q).unwrap();
        prop_assert!((tip.translation.vector - fk.translation.vector).norm() < 1e-12);
        prop_assert!(tip.rotation.angle_to(&fk.rotation) < 1e-12);
    }

    #[test]
    fn jacobian_at_another_point_is_the_shifted_twist((arm, q, p) in chain_posture_point(6)) {
        // Column by column, J(P) is J(tip origin) with its twists moved to P: δp_P = δp_O + δθ × (P − O).
        let j0 = arm.jacobian(&q, &Point3::origin()).unwrap();
        let jp = arm.jacobian(&q, &p).unwrap();
        let tip = arm.base_from_tip(&q).unwrap();
        let d = (tip * p) - Point3::from(tip.translation.vector);
        let shifted = screw_core::twist_shift(&d) * &j0;
        prop_assert!(max_abs(&(&jp - &shifted)) < 1e-12);
    }

    #[test]
    fn body_jacobian_is_the_adjoint_of_the_spatial_jacobian((arm, q, _p) in chain_posture_point(7)) {
        let tip = arm.base_from_tip(&q).unwrap();
        // The spatial Jacobian J_s is referred to the base origin, i.e. the tool point tip⁻¹ · O_base.
        let js = arm.jacobian(&q, &(tip.inverse() * Point3::origin())).unwrap();
        let jb = arm.body_jacobian(&q).unwrap();
        let via_adjoint = adjoint(&tip.inverse()) * &js;
        prop_assert!(max_abs(&(&jb - &via_adjoint)) < 1e-11, "{jb} vs {via_adjoint}");
        // And back: J_s = Ad(base_from_tip) J_b.
        prop_assert!(max_abs(&(&js - adjoint(&tip) * &jb)) < 1e-11);
    }

    #[test]
    fn body_jacobian_is_invariant_under_base_relocation(arm in dh_chain(5), q in posture(5)) {
        // Moving the whole robot (prepending a fixed base pose) changes J_s but not the body Jacobian.
        let jb = arm.body_jacobian(&q).unwrap();
        let mut joints = arm.joints().to_vec();
        joints[0].origin = Isometry3::new(Vector3::new(0.3, -1.0, 2.0), Vector3::new(0.4, 0.1, -0.7))
            * joints[0].origin;
        let moved = SerialChain::new(joints, *arm.tip()).unwrap();
        let jb2 = moved.body_jacobian(&q).unwrap();
        prop_assert!(max_abs(&(&jb - &jb2)) < 1e-11);
    }

    #[test]
    fn prismatic_columns_are_pure_translations((arm, q, p) in chain_posture_point(7)) {
        let j = arm.jacobian(&q, &p).unwrap();
        for (i, joint) in arm.joints().iter().enumerate() {
            let col = j.column(i);
            match joint.kind {
                JointKind::Prismatic => {
                    prop_assert!(col.fixed_rows::<3>(3).norm() == 0.0);
                    prop_assert!((col.fixed_rows::<3>(0).norm() - 1.0).abs() < 1e-12);
                }
                _ => prop_assert!((col.fixed_rows::<3>(3).norm() - 1.0).abs() < 1e-12),
            }
        }
    }

    #[test]
    fn chains_away_from_singularity_have_full_rank(
        (arm, q) in chain_and_posture_away_from_singularity(6, 1e3)
    ) {
        let j = arm.jacobian(&q, &Point3::origin()).unwrap();
        let sv = j.svd(false, false).singular_values;
        prop_assert!(sv.min() > 0.0 && sv.max() / sv.min() < 1e3);
    }
}

#[test]
fn modified_dh_matches_the_standard_dh_of_the_same_arm() {
    // A standard-DH arm rewritten in Craig's convention: row i of the modified table holds (α_{i−1}, a_{i−1}, d_i),
    // and the last standard link (a_n, α_n) becomes the tip pose. Both must give the same FK.
    let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
    let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
    let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
    let standard = SerialChain::from_dh(&d, &a, &alpha).unwrap();
    let mut a_mod = [0.0; 6];
    let mut alpha_mod = [0.0; 6];
    a_mod[1..].copy_from_slice(&a[..5]);
    alpha_mod[1..].copy_from_slice(&alpha[..5]);
    let opts = screw_core::DhOptions {
        modified: true,
        ..Default::default()
    };
    let tool =
        Isometry3::translation(a[5], 0.0, 0.0) * Isometry3::rotation(Vector3::x() * alpha[5]);
    let modified = SerialChain::from_dh_with(&d, &a_mod, &alpha_mod, &opts)
        .unwrap()
        .with_tool(tool);
    let q = [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians);
    let ts = standard.base_from_tip(&q).unwrap();
    let tm = modified.base_from_tip(&q).unwrap();
    assert!((ts.translation.vector - tm.translation.vector).norm() < 1e-12);
    assert!(ts.rotation.angle_to(&tm.rotation) < 1e-12);
    let js = standard.jacobian(&q, &Point3::origin()).unwrap();
    let jm = modified.jacobian(&q, &Point3::origin()).unwrap();
    assert!(max_abs(&(js - jm)) < 1e-12);
}

#[test]
fn axes_nearly_along_plus_or_minus_z_are_exact() {
    // The canonical form maps each axis onto local z; axes within 1e-9 … 1e-5 rad of ±z must not be rounded
    // onto ±z (an `acos` of the dot product, or a "parallel" shortcut, would).
    for tilt in [1e-12, 1e-9, 1e-7, 1e-5, 1e-3] {
        for sign in [1.0, -1.0] {
            let axis = nalgebra::Unit::new_normalize(Vector3::new(tilt, -0.5 * tilt, sign));
            for kind in [JointKind::Revolute, JointKind::Prismatic] {
                let joints = vec![
                    screw_core::Joint::new("a", kind, Isometry3::translation(0.1, 0.2, 0.3), axis),
                    screw_core::Joint::new(
                        "b",
                        JointKind::Revolute,
                        Isometry3::translation(0.5, 0.0, 0.0),
                        axis,
                    ),
                ];
                let arm = SerialChain::new(joints, Isometry3::translation(0.0, 0.7, 0.0)).unwrap();
                let q = [2.5, -1.5];
                let (fast, slow) = (arm.base_from_tip(&q).unwrap(), reference_fk(&arm, &q));
                let dt = (fast.translation.vector - slow.translation.vector).norm();
                let dr = fast.rotation.angle_to(&slow.rotation);
                assert!(
                    dt < 1e-14 && dr < 1e-14,
                    "tilt {tilt}, sign {sign}, {kind:?}: Δt {dt:e}, Δr {dr:e}"
                );
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// Four postures of a random chain (DH, modified DH, prismatic joints, arbitrary axes, tool offsets) as one
    /// pack: `jacobian_lanes` on `F64x4` is `jacobian_into` bit for bit per lane, on `F64x4Fma` within rounding
    /// (fused multiply-adds), and its tip frame is `base_from_tip`.
    #[test]
    fn packed_jacobian_is_the_scalar_one_per_lane(
        // Up to 10 joints: the single-posture walk precomputes the first eight joints' sines and cosines.
        (arm, q0, p) in chain_posture_point(10),
        shifts in prop::collection::vec(-2.0..2.0f64, 3),
    ) {
        use screw_core::lanes::{F64x4, F64x4Fma, Lanes};
        let n = arm.dof();
        let postures: Vec<Vec<f64>> = std::iter::once(q0.clone())
            .chain(shifts.iter().map(|s| q0.iter().map(|x| x + s).collect()))
            .collect();
        let q4: Vec<F64x4> = (0..n).map(|j| F64x4::from_fn(|l| postures[l][j])).collect();
        let qf: Vec<F64x4Fma> = (0..n).map(|j| F64x4Fma::from_fn(|l| postures[l][j])).collect();
        let mut c4 = vec![[F64x4::splat(0.0); 6]; n];
        let mut cf = vec![[F64x4Fma::splat(0.0); 6]; n];
        let tip4 = arm.jacobian_lanes(&q4, &p, &mut c4).unwrap();
        arm.jacobian_lanes(&qf, &p, &mut cf).unwrap();
        for (l, q) in postures.iter().enumerate() {
            let mut j = Matrix6xX::zeros(n);
            let tip = arm.jacobian_into(q, &p, &mut j).unwrap();
            let scale = j.amax().max(1.0);
            for c in 0..n {
                for r in 0..6 {
                    prop_assert_eq!(c4[c][r].lane(l), j[(r, c)]);
                    prop_assert!((cf[c][r].lane(l) - j[(r, c)]).abs() <= 1e-13 * scale);
                }
            }
            let origin = tip4.transform_point(&Point3::origin());
            for (o, t) in origin.iter().zip(tip.translation.vector.iter()) {
                prop_assert!((o.lane(l) - t).abs() <= 1e-13 * scale);
            }
        }
        prop_assert!(arm.jacobian_lanes(&q4[..n - 1], &p, &mut c4).is_err());
    }
}
