//! The controller's one forward-kinematics pass (screw-core's `jacobian_and_pose_into`, the pose as a matrix):
//! its Jacobian and tip pose must equal screw-core's `jacobian` and `base_from_tip` exactly, for DH chains
//! (standard and modified, prismatic joints, offsets), URDF-like chains with arbitrary axes, and tool frames.

use isocomp::impedance::{
    ControlInput, DampingLaw, ImpedanceController, ImpedanceError, MovingFrame, SpatialCompliance,
};
use nalgebra::{Isometry3, Point3, Rotation3, Vector3};
use proptest::prelude::*;
use screw_core::{strategies, ScrewError, SerialChain, Wrench};

fn compliance() -> SpatialCompliance {
    SpatialCompliance::new(
        Rotation3::from_euler_angles(0.1, -0.4, 0.7),
        Vector3::new(300.0, 200.0, 100.0),
        Vector3::new(3.0, 2.0, 1.0),
    )
    .expect("valid")
}

fn any_chain() -> impl Strategy<Value = SerialChain> {
    (1usize..=7, any::<bool>(), strategies::pose(), any::<bool>()).prop_flat_map(
        |(n, dh, tool, with_tool)| {
            let base = if dh {
                strategies::dh_chain(n).boxed()
            } else {
                strategies::joint_chain(n).boxed()
            };
            base.prop_map(move |arm| if with_tool { arm.with_tool(tool) } else { arm })
        },
    )
}

fn chain_and_posture() -> impl Strategy<Value = (SerialChain, Vec<f64>)> {
    any_chain().prop_flat_map(|arm| {
        let n = arm.dof();
        (Just(arm), prop::collection::vec(-10.0..10.0f64, n))
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn tick_kinematics_equal_screw_core((arm, q) in chain_and_posture()) {
        let ctl = ImpedanceController::new(arm.clone(), compliance(), DampingLaw::None, 1.0).unwrap();
        let mut ws = ctl.workspace();
        let qdot = vec![0.0; q.len()];
        let input = ControlInput {
            q: &q,
            qdot: &qdot,
            virtual_frame: MovingFrame::at_rest(Isometry3::translation(0.3, 0.1, 0.2)),
            sensed_wrench: Wrench::zero(Point3::origin()),
            gravity_compensation: None,
            friction_compensation: None,
        };
        let mut tau = vec![0.0; q.len()];
        let report = ctl.torque_into(&input, &mut ws, &mut tau).unwrap();
        prop_assert_eq!(report.world_from_tool, arm.base_from_tip(&q).unwrap());
        prop_assert_eq!(ws.jacobian(), &arm.jacobian(&q, &Point3::origin()).unwrap());
        prop_assert_eq!(report.tool_velocity.point, Point3::from(report.world_from_tool.translation.vector));
    }
}

/// Overflowing link lengths are refused with screw-core's errors, in its order.
#[test]
fn overflowing_chains_are_screw_core_errors() {
    let arm = SerialChain::from_dh(&[0.0, 0.0], &[1e308, 1e308], &[0.0, 0.0]).unwrap();
    let ctl = ImpedanceController::new(arm.clone(), compliance(), DampingLaw::None, 1.0).unwrap();
    let mut ws = ctl.workspace();
    let mut tau = [0.0; 2];
    let h_v = Isometry3::identity();
    let ours = ctl.compliance_torque_into(&[0.0, 0.0], &h_v, &mut ws, &mut tau);
    let theirs = arm.jacobian(&[0.0, 0.0], &Point3::origin()).unwrap_err();
    assert_eq!(ours, Err(ImpedanceError::Kinematics(theirs.clone())));
    assert_eq!(
        theirs,
        ScrewError::NonFinite {
            what: "forward kinematics (overflow)"
        }
    );
}

/// The finiteness checks add the values up and test the sum: finite inputs whose sum overflows (reference
/// points near ±f64::MAX of a zero twist / wrench) must still be accepted, with the same torque.
#[test]
fn finite_inputs_with_an_overflowing_sum_are_accepted() {
    use nalgebra::Vector3 as V;
    use screw_core::Twist;
    let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
    let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
    let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
    let arm = SerialChain::from_dh(&d, &a, &alpha).unwrap();
    let ctl = ImpedanceController::new(arm, compliance(), DampingLaw::None, 1.5).unwrap();
    let q = [0.1, 0.3, -0.7, 0.5, 0.8, 1.1];
    let far = Point3::new(f64::MAX, f64::MAX, f64::MAX);
    let pose = Isometry3::translation(0.4, 0.1, 0.3);
    let input = |point: Point3<f64>| ControlInput {
        q: &q,
        qdot: &[0.0; 6],
        virtual_frame: MovingFrame::new(pose, Twist::new(V::zeros(), V::zeros(), point)),
        sensed_wrench: Wrench::new(V::zeros(), V::zeros(), point),
        gravity_compensation: None,
        friction_compensation: None,
    };
    let near = ctl.torque(&input(Point3::origin())).unwrap();
    assert_eq!(ctl.torque(&input(far)).unwrap(), near);
}
