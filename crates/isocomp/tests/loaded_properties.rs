//! Invariants of the loaded stiffness and of the load-aware synthesis on random arms: the zero load gives the
//! unloaded compliance, a pure force a symmetric one, the loaded compliance is linear-fractional in the load
//! scale (`k − λ G`), and the preloaded synthesis realises its target (7R arms included) with `q_e` solving
//! the loaded equilibrium.
use isocomp::loaded::{
    loaded_compliance, loaded_compliance_batch, synthesize_preloaded, LoadedParams,
};
use isocomp::mapping::{cartesian_compliance_general, JointStiffness};
use isocomp::synthesis::{Arrangement, SynthesisParams, Target};
use nalgebra::{DMatrix, DVector, Point3, Vector3, Vector6};
use proptest::prelude::*;
use screw_core::strategies::chain_and_posture_away_from_singularity;
use screw_core::Wrench;

fn joint_stiffness(n: usize, scale: f64) -> DVector<f64> {
    DVector::from_fn(n, |i, _| scale * (400.0 + 60.0 * i as f64))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn zero_load_is_the_unloaded_compliance_and_a_force_is_conservative(
        (arm, q) in chain_and_posture_away_from_singularity(6, 1e3),
        f in prop::array::uniform3(-20.0..20.0f64),
    ) {
        let k = DMatrix::from_diagonal(&joint_stiffness(6, 10.0));
        let params = LoadedParams::default();
        let zero = loaded_compliance(&arm, &q, &k, &Wrench::zero(Point3::origin()), &params).unwrap();
        let plain = cartesian_compliance_general(&zero.j, &k, zero.point).unwrap();
        prop_assert!((zero.compliance.matrix - plain.matrix).amax() <= 1e-12 * plain.matrix.amax());
        let w = Wrench::new(Vector3::from(f), Vector3::zeros(), zero.point);
        if let Ok(l) = loaded_compliance(&arm, &q, &k, &w, &params) {
            let c = l.compliance.matrix;
            prop_assert!((c - c.transpose()).amax() <= 1e-9 * c.amax());
            // G is linear in the load: the same force doubled doubles G.
            let w2 = Wrench::new(Vector3::from(f) * 2.0, Vector3::zeros(), zero.point);
            let g2 = loaded_compliance(&arm, &q, &k, &w2, &LoadedParams { max_cond: f64::MAX, ..params })
                .map(|l| l.geometric);
            if let Ok(g2) = g2 {
                prop_assert!((g2 - &l.geometric * 2.0).amax() <= 1e-12 * (1.0 + l.geometric.amax()));
            }
        }
        // The batch is the loop.
        let qs: Vec<f64> = q.iter().chain(q.iter()).copied().collect();
        let batch = loaded_compliance_batch(&arm, &qs, &k, &w.to_vector(), &params).unwrap();
        prop_assert_eq!(batch.len(), 2);
        prop_assert_eq!(&batch[0], &loaded_compliance(&arm, &q, &k, &w, &params));
    }

    #[test]
    fn the_preloaded_synthesis_realises_its_target_and_q_e_balances_the_preload(
        (arm, q) in prop_oneof![
            chain_and_posture_away_from_singularity(6, 1e2),
            chain_and_posture_away_from_singularity(7, 1e2),
        ],
        w in prop::array::uniform6(-10.0..10.0f64),
        serial in any::<bool>(),
    ) {
        let n = q.len();
        let kp = JointStiffness::Diagonal(joint_stiffness(n, 1.0));
        let arrangement = if serial { Arrangement::Serial } else { Arrangement::Parallel };
        let w0 = Wrench::from_vector(&Vector6::from(w), Point3::origin());
        // The serial arrangement needs a target softer than the passive arm (C_c = C_target − C_p ≻ 0 is not
        // required, but it must be invertible); c_d = 1 m/N is softer than any of these arms.
        let target = Target::local(1.0, 1.0);
        let s = synthesize_preloaded(&arm, &q, &kp, &target, arrangement, &w0,
                                     &SynthesisParams::default(), &LoadedParams::default());
        let s = match s { Ok(s) => s, Err(e) => return Err(TestCaseError::reject(format!("{e}"))) };
        prop_assert!(s.target_residual <= 1e-7, "residual {:e}", s.target_residual);
        // (total)(q − q_e) = J(q)ᵀ w_0 at the working posture.
        let dq = DVector::from_iterator(n, q.iter().zip(&s.q_e).map(|(a, b)| a - b));
        let tau = s.unloaded.j.transpose() * s.preload.to_vector();
        prop_assert!((&s.total_joint * dq - &tau).amax() <= 1e-8 * (1.0 + tau.amax()) * s.total_joint.amax().max(1.0));
        // The independent loaded compliance of the result is the target.
        let l = loaded_compliance(&arm, &q, &s.total_joint, &s.preload, &LoadedParams::default()).unwrap();
        let c_t = s.unloaded.target.compliance.matrix;
        prop_assert!((l.compliance.matrix - c_t).norm() <= 1e-7 * c_t.norm());
    }
}
