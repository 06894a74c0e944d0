//! The control laws of eq. 31–41 against finite differences of the forward kinematics: `τ_comp = ∂(U∘L)/∂θ`
//! (revolute and prismatic joints), `τ_damp·θ̇ = P_damp` (eq. 28, 34), `τ_ff·θ̇ = (γ − 1) P_int` (eq. 38),
//! and the assembly of eq. 41.

use isocomp::impedance::{
    ControlInput, DampingLaw, ImpedanceController, ImpedanceError, MovingFrame, SpatialCompliance,
    SpatialDamping,
};
use nalgebra::{DMatrix, Isometry3, Point3, Rotation3, Vector3};
use proptest::prelude::*;
use screw_core::{strategies, DhOptions, JointKind, ScrewError, SerialChain, Twist, Wrench};

fn rotation() -> impl Strategy<Value = Rotation3<f64>> {
    strategies::pose().prop_map(|p| p.rotation.to_rotation_matrix())
}

fn compliance() -> impl Strategy<Value = SpatialCompliance> {
    (
        rotation(),
        prop::array::uniform3(1.0..100.0f64),
        prop::array::uniform3(0.1..10.0f64),
    )
        .prop_map(|(r, g, l)| {
            SpatialCompliance::new(r, Vector3::from(g), Vector3::from(l)).expect("valid")
        })
}

fn damping() -> impl Strategy<Value = SpatialDamping> {
    (
        rotation(),
        prop::array::uniform3(0.1..50.0f64),
        prop::array::uniform3(0.1..5.0f64),
    )
        .prop_map(|(r, g, l)| {
            SpatialDamping::new(r, Vector3::from(g), Vector3::from(l)).expect("valid")
        })
}

fn joints(n: usize, scale: f64) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(-scale..scale, n)
}

/// Body velocity of the tip for joint velocity `qdot`, by central differences of the forward kinematics.
fn fd_body_velocity(arm: &SerialChain, q: &[f64], qdot: &[f64]) -> Twist {
    let h = 1e-6;
    let at = |s: f64| {
        let qs: Vec<f64> = q.iter().zip(qdot).map(|(a, b)| a + s * b).collect();
        arm.base_from_tip(&qs).unwrap()
    };
    let (minus, plus) = (at(-h), at(h));
    let rel = minus.inverse() * plus; // body-frame displacement over 2h (first order is all we need)
    let h0 = arm.base_from_tip(q).unwrap();
    let rot0 = h0.rotation.inverse() * minus.rotation; // bring the minus-frame axes to the current frame
    Twist::new(
        rot0 * rel.translation.vector / (2.0 * h),
        rot0 * rel.rotation.scaled_axis() / (2.0 * h),
        Point3::origin(),
    )
}

fn zero_wrench() -> Wrench {
    Wrench::zero(Point3::origin())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Eq. 32: τ_comp equals the finite-difference gradient of U∘L in joint space, for random DH chains
    /// with revolute and prismatic joints.
    #[test]
    fn compliance_torque_is_gradient_of_potential(
        arm in strategies::dh_chain(6), c in compliance(), q in joints(6, 3.0), h_v in strategies::pose()
    ) {
        let ctl = ImpedanceController::new(arm.clone(), c, DampingLaw::None, 1.0).unwrap();
        let mut ws = ctl.workspace();
        let mut tau = vec![0.0; 6];
        ctl.compliance_torque_into(&q, &h_v, &mut ws, &mut tau).unwrap();
        let h = 1e-6;
        for i in 0..6 {
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[i] += h;
            qm[i] -= h;
            let up = c.potential(&arm.base_from_tip(&qp).unwrap(), &h_v).unwrap();
            let um = c.potential(&arm.base_from_tip(&qm).unwrap(), &h_v).unwrap();
            let fd = (up - um) / (2.0 * h);
            prop_assert!((tau[i] - fd).abs() < 1e-5 * (1.0 + fd.abs()), "joint {i}: {} vs {fd}", tau[i]);
        }
    }

    /// Eq. 34–35: τ_damp·θ̇ equals the damping power of eq. 28 evaluated on the FD end-effector velocity,
    /// for a moving virtual frame; eq. 36 is eq. 35 with Ḣ_v = 0.
    #[test]
    fn damping_torque_power_matches_eq28(
        arm in strategies::dh_chain(5), c in compliance(), d in damping(), q in joints(5, 3.0),
        qdot in joints(5, 1.0), h_v in strategies::pose(), v_v in strategies::twist()
    ) {
        let virt = MovingFrame::new(h_v, Twist::new(v_v.linear, v_v.angular, Point3::origin()));
        let spatial = ImpedanceController::new(arm.clone(), c, DampingLaw::Spatial(d), 1.0).unwrap();
        let mut ws = spatial.workspace();
        let mut tau = vec![0.0; 5];
        spatial.damping_torque_into(&q, &qdot, &virt, &mut ws, &mut tau).unwrap();
        let power: f64 = tau.iter().zip(&qdot).map(|(a, b)| a * b).sum();
        let r = MovingFrame::new(arm.base_from_tip(&q).unwrap(), fd_body_velocity(&arm, &q, &qdot));
        let expected = d.power(&r, &virt).unwrap();
        prop_assert!((power - expected).abs() < 1e-5 * (1.0 + expected.abs()), "{power} vs {expected}");

        let inertial = ImpedanceController::new(arm.clone(), c, DampingLaw::Inertial(d), 1.0).unwrap();
        let mut tau_i = vec![0.0; 5];
        inertial.damping_torque_into(&q, &qdot, &virt, &mut ws, &mut tau_i).unwrap();
        let mut tau_rest = vec![0.0; 5];
        spatial.damping_torque_into(&q, &qdot, &MovingFrame::at_rest(h_v), &mut ws, &mut tau_rest).unwrap();
        for (a, b) in tau_i.iter().zip(&tau_rest) {
            prop_assert!((a - b).abs() < 1e-9 * (1.0 + a.abs()));
        }
        // Claim 4 in joint space: τ'_damp·θ̇ ≥ 0.
        prop_assert!(tau_i.iter().zip(&qdot).map(|(a, b)| a * b).sum::<f64>() >= -1e-12);
    }

    /// Eq. 38–40: τ_ff·θ̇ = (γ − 1)(f_s·v_b + m_s·ω_b) for a sensed body wrench.
    #[test]
    fn force_feedback_torque_power(
        arm in strategies::dh_chain(6), c in compliance(), q in joints(6, 3.0), qdot in joints(6, 1.0),
        w in strategies::wrench(), gamma in 0.5..2.5f64
    ) {
        let ctl = ImpedanceController::new(arm.clone(), c, DampingLaw::None, gamma).unwrap();
        let mut ws = ctl.workspace();
        let mut tau = vec![0.0; 6];
        ctl.force_feedback_torque_into(&q, &w, &mut ws, &mut tau).unwrap();
        let power: f64 = tau.iter().zip(&qdot).map(|(a, b)| a * b).sum();
        let v_b = fd_body_velocity(&arm, &q, &qdot);
        let expected = (gamma - 1.0) * w.pairing(&v_b);
        prop_assert!((power - expected).abs() < 1e-5 * (1.0 + expected.abs()), "{power} vs {expected}");
    }

    /// Eq. 31/41: the assembled law is τ_−gr + τ_−fr − τ_comp − τ_damp + τ_ff, term by term.
    #[test]
    fn assembled_law_is_sum_of_terms(
        arm in strategies::dh_chain(6), c in compliance(), d in damping(), q in joints(6, 3.0),
        qdot in joints(6, 1.0), h_v in strategies::pose(), w in strategies::wrench(),
        grav in joints(6, 5.0), fric in joints(6, 1.0), gamma in 0.5..2.0f64, joint_damping in any::<bool>()
    ) {
        let law = if joint_damping {
            DampingLaw::Joint(DMatrix::from_fn(6, 6, |i, j| if i == j { 2.0 + i as f64 } else { 0.1 }))
        } else {
            DampingLaw::Spatial(d)
        };
        let ctl = ImpedanceController::new(arm.clone(), c, law, gamma).unwrap();
        let mut ws = ctl.workspace();
        let virt = MovingFrame::new(h_v, Twist::new(Vector3::new(0.1, 0.0, -0.2), Vector3::new(0.0, 0.3, 0.0), Point3::origin()));
        let input = ControlInput {
            q: &q, qdot: &qdot, virtual_frame: virt, sensed_wrench: w,
            gravity_compensation: Some(&grav), friction_compensation: Some(&fric),
        };
        let mut tau = vec![0.0; 6];
        let report = ctl.torque_into(&input, &mut ws, &mut tau).unwrap();
        let (mut comp, mut damp, mut ff) = (vec![0.0; 6], vec![0.0; 6], vec![0.0; 6]);
        let w_comp = ctl.compliance_torque_into(&q, &h_v, &mut ws, &mut comp).unwrap();
        ctl.damping_torque_into(&q, &qdot, &virt, &mut ws, &mut damp).unwrap();
        ctl.force_feedback_torque_into(&q, &w, &mut ws, &mut ff).unwrap();
        for i in 0..6 {
            let expected = grav[i] + fric[i] - comp[i] - damp[i] + ff[i];
            prop_assert!((tau[i] - expected).abs() < 1e-9 * (1.0 + expected.abs()));
        }
        prop_assert_eq!(report.compliance_wrench, w_comp);
        prop_assert_eq!(report.world_from_tool, arm.base_from_tip(&q).unwrap());
        let alloc = ctl.torque(&input).unwrap();
        prop_assert!(alloc.iter().zip(&tau).all(|(a, b)| a == b));
    }
}

/// A chain with a prismatic joint, built explicitly (the random chains contain prismatic joints with
/// probability 0.2 each; this one always does).
#[test]
fn compliance_torque_with_prismatic_joints() {
    let opts = DhOptions {
        joint_kinds: Some(vec![
            JointKind::Revolute,
            JointKind::Prismatic,
            JointKind::Revolute,
            JointKind::Prismatic,
        ]),
        ..Default::default()
    };
    let arm = SerialChain::from_dh_with(
        &[0.1, 0.2, 0.0, 0.3],
        &[0.3, 0.0, 0.25, 0.1],
        &[0.5, -1.2, 0.7, 0.0],
        &opts,
    )
    .unwrap();
    let c = SpatialCompliance::new(
        Rotation3::from_euler_angles(0.3, -0.2, 0.9),
        Vector3::new(300.0, 100.0, 50.0),
        Vector3::new(4.0, 2.5, 1.0),
    )
    .unwrap();
    let ctl = ImpedanceController::new(arm.clone(), c, DampingLaw::None, 1.0).unwrap();
    let q = [0.4, 0.15, -0.8, 0.05];
    let h_v = Isometry3::new(Vector3::new(0.2, 0.1, 0.4), Vector3::new(0.5, 0.2, -0.3));
    let mut ws = ctl.workspace();
    let mut tau = [0.0; 4];
    ctl.compliance_torque_into(&q, &h_v, &mut ws, &mut tau)
        .unwrap();
    for i in 0..4 {
        let h = 1e-6;
        let mut qp = q;
        let mut qm = q;
        qp[i] += h;
        qm[i] -= h;
        let fd = (c.potential(&arm.base_from_tip(&qp).unwrap(), &h_v).unwrap()
            - c.potential(&arm.base_from_tip(&qm).unwrap(), &h_v).unwrap())
            / (2.0 * h);
        assert!(
            (tau[i] - fd).abs() < 1e-6 * (1.0 + fd.abs()),
            "joint {i}: {} vs {fd}",
            tau[i]
        );
    }
    // A prismatic joint's torque is the force along its axis only: J_ω column zero.
    assert!(ws.jacobian().fixed_view::<3, 1>(3, 1).norm() == 0.0);
}

#[test]
fn joint_damping_is_b_j_qdot() {
    let arm = SerialChain::from_dh(&[0.0; 3], &[0.4, 0.3, 0.2], &[0.0; 3]).unwrap();
    let c = SpatialCompliance::new(
        Rotation3::identity(),
        Vector3::repeat(10.0),
        Vector3::new(1.0, 2.0, 3.0),
    )
    .unwrap();
    let b = DMatrix::from_row_slice(3, 3, &[3.0, 0.5, 0.0, 0.5, 2.0, 0.1, 0.0, 0.1, 1.0]);
    let ctl = ImpedanceController::new(arm, c, DampingLaw::Joint(b.clone()), 1.0).unwrap();
    let qdot = [0.3, -0.2, 0.7];
    let mut ws = ctl.workspace();
    let mut tau = [0.0; 3];
    ctl.damping_torque_into(
        &[0.1, 0.2, 0.3],
        &qdot,
        &MovingFrame::at_rest(Isometry3::identity()),
        &mut ws,
        &mut tau,
    )
    .unwrap();
    let expected = &b * nalgebra::DVector::from_column_slice(&qdot);
    for i in 0..3 {
        assert!((tau[i] - expected[i]).abs() < 1e-15);
    }
}

/// At the virtual frame, at rest, with no contact, the law outputs exactly the compensation torques.
#[test]
fn at_equilibrium_only_compensation_remains() {
    let arm = SerialChain::from_dh(
        &[0.3, 0.0, 0.0],
        &[0.0, 0.4, 0.3],
        &[std::f64::consts::FRAC_PI_2, 0.0, 0.0],
    )
    .unwrap();
    let c = SpatialCompliance::new(
        Rotation3::identity(),
        Vector3::repeat(100.0),
        Vector3::new(3.0, 2.0, 1.0),
    )
    .unwrap();
    let d = SpatialDamping::new(
        Rotation3::identity(),
        Vector3::repeat(10.0),
        Vector3::repeat(1.0),
    )
    .unwrap();
    let ctl = ImpedanceController::new(arm.clone(), c, DampingLaw::Spatial(d), 1.5).unwrap();
    let q = [0.2, 0.5, -0.4];
    let grav = [1.0, -2.0, 0.5];
    let input = ControlInput {
        q: &q,
        qdot: &[0.0; 3],
        virtual_frame: MovingFrame::at_rest(arm.base_from_tip(&q).unwrap()),
        sensed_wrench: zero_wrench(),
        gravity_compensation: Some(&grav),
        friction_compensation: None,
    };
    let tau = ctl.torque(&input).unwrap();
    for i in 0..3 {
        assert!((tau[i] - grav[i]).abs() < 1e-12);
    }
}

#[test]
fn invalid_inputs_are_typed_errors() {
    let arm = SerialChain::from_dh(&[0.0; 2], &[0.4, 0.3], &[0.0; 2]).unwrap();
    let c = SpatialCompliance::new(
        Rotation3::identity(),
        Vector3::repeat(10.0),
        Vector3::new(1.0, 2.0, 3.0),
    )
    .unwrap();
    assert_eq!(
        ImpedanceController::new(arm.clone(), c, DampingLaw::None, 0.0),
        Err(ImpedanceError::NonPositive {
            what: "gamma",
            index: 0,
            value: 0.0
        })
    );
    assert_eq!(
        ImpedanceController::new(arm.clone(), c, DampingLaw::None, f64::NAN),
        Err(ImpedanceError::NonFinite { what: "gamma" })
    );
    assert!(matches!(
        ImpedanceController::new(
            arm.clone(),
            c,
            DampingLaw::Joint(DMatrix::identity(3, 3)),
            1.0
        ),
        Err(ImpedanceError::DimensionMismatch {
            what: "B_j rows",
            expected: 2,
            found: 3
        })
    ));
    assert!(matches!(
        ImpedanceController::new(
            arm.clone(),
            c,
            DampingLaw::Joint(DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 0.0, 1.0])),
            1.0
        ),
        Err(ImpedanceError::NotSymmetric { what: "B_j", .. })
    ));
    assert!(matches!(
        ImpedanceController::new(
            arm.clone(),
            c,
            DampingLaw::Joint(DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0])),
            1.0
        ),
        Err(ImpedanceError::NotPositiveDefinite { what: "B_j", .. })
    ));
    let ctl = ImpedanceController::new(arm, c, DampingLaw::None, 1.0).unwrap();
    let mut ws = ctl.workspace();
    let mut tau = [0.0; 2];
    let h_v = Isometry3::identity();
    assert_eq!(
        ctl.compliance_torque_into(&[0.0; 3], &h_v, &mut ws, &mut tau),
        Err(ImpedanceError::Kinematics(ScrewError::DimensionMismatch {
            what: "q",
            expected: 2,
            found: 3
        }))
    );
    assert_eq!(
        ctl.compliance_torque_into(&[0.0, f64::NAN], &h_v, &mut ws, &mut tau),
        Err(ImpedanceError::Kinematics(ScrewError::NonFinite {
            what: "q"
        }))
    );
    assert!(matches!(
        ctl.compliance_torque_into(&[0.0; 2], &h_v, &mut ws, &mut [0.0; 3]),
        Err(ImpedanceError::DimensionMismatch {
            what: "torque output",
            ..
        })
    ));
    let mut input = ControlInput {
        q: &[0.1, 0.2],
        qdot: &[0.0, f64::INFINITY],
        virtual_frame: MovingFrame::at_rest(h_v),
        sensed_wrench: zero_wrench(),
        gravity_compensation: None,
        friction_compensation: None,
    };
    assert_eq!(
        ctl.torque_into(&input, &mut ws, &mut tau),
        Err(ImpedanceError::NonFinite { what: "qdot" })
    );
    input.qdot = &[0.0, 0.0];
    input.gravity_compensation = Some(&[1.0]);
    assert!(matches!(
        ctl.torque_into(&input, &mut ws, &mut tau),
        Err(ImpedanceError::DimensionMismatch {
            what: "gravity compensation",
            ..
        })
    ));
    input.gravity_compensation = None;
    input.sensed_wrench = Wrench::new(
        Vector3::new(f64::NAN, 0.0, 0.0),
        Vector3::zeros(),
        Point3::origin(),
    );
    assert_eq!(
        ctl.torque_into(&input, &mut ws, &mut tau),
        Err(ImpedanceError::NonFinite {
            what: "sensed wrench"
        })
    );
    // A workspace for a different arm is rejected, not written out of bounds.
    let mut wrong = isocomp::impedance::ControlWorkspace::new(3);
    assert!(matches!(
        ctl.compliance_torque_into(&[0.0; 2], &h_v, &mut wrong, &mut tau),
        Err(ImpedanceError::Kinematics(
            ScrewError::DimensionMismatch { .. }
        ))
    ));
}
