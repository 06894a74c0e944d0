//! The n-joint route of the synthesis (any `n ≥ 6`; the front door uses it for `n ≠ 6`): dynamic matrices,
//! `K_p` through the Cholesky factor of `C_p`.

use super::{
    nullspace, resolve_target, synthesizer::Core, Arrangement, Synthesis, SynthesisParams, Target,
};
use crate::mapping::{
    cartesian_compliance, cond6, jacobian_cond, joint_stiffness, symmetrize, JointStiffness,
};
use crate::IsotropyError;
use nalgebra::{Matrix6, Matrix6xX, Point3};
use screw_core::{Compliance, SerialChain, Stiffness};

/// The n-joint route from the Jacobian `j` at `point`, on inputs validated by [`Core::new`]. See the module
/// docs of [`crate::synthesis`] for the formulas.
pub(super) fn from_jacobian(
    j: Matrix6xX<f64>,
    point: Point3<f64>,
    core: &Core,
) -> Result<Synthesis, IsotropyError> {
    let Core {
        kp,
        kp_joint,
        target,
        arrangement,
        params,
        ..
    } = core;
    let n = j.ncols();
    // Step 1: the target (validates c_d, c_r, the wrench and r before any heavy work).
    let resolved = resolve_target(target, point, params)?;
    // Step 2: the passive compliance and the conditioning of J.
    let c_p = cartesian_compliance(&j, kp, point)?;
    let cond = jacobian_cond(&j);
    if cond.is_nan() || cond > params.max_cond {
        return Err(IsotropyError::SingularPosture {
            cond,
            max_cond: params.max_cond,
        });
    }
    // Steps 3–5: K_p = C_p⁻¹ (eq. 51) and the control in Cartesian space. The blocks E, G, H of eq. 52–54 are
    // the blocks of this inverse (`mapping::stiffness_blocks` computes them by the Schur complements); the
    // inverse itself is taken through the Cholesky factor of C_p, which is backward stable
    // (‖K_p C_p − I‖ ≈ ε·cond(C_p)) where the block formulas also amplify by the conditioning of A and B.
    // C_p is symmetric positive definite: k_p was validated and rank(J) = 6 checked above.
    let chol = c_p
        .matrix
        .cholesky()
        .ok_or(IsotropyError::SingularPosture {
            cond,
            max_cond: params.max_cond,
        })?;
    let k_p = Stiffness::new(symmetrize(&chol.inverse()), point);
    let (k_c, c_c) = match arrangement {
        Arrangement::Parallel => (resolved.stiffness.matrix - k_p.matrix, None),
        Arrangement::Serial => {
            let c_c: Matrix6<f64> = resolved.compliance.matrix - c_p.matrix;
            let cc_cond = cond6(&c_c);
            let k_c = (cc_cond <= params.max_cc_cond)
                .then(|| c_c.try_inverse())
                .flatten()
                .ok_or(IsotropyError::Singular {
                    what: "C_c = C_target - C_p",
                    cond: cc_cond,
                })?;
            (k_c, Some(Compliance::new(c_c, point)))
        }
    };
    // Step 6: joint space (eq. 70).
    let kc_joint = if *arrangement == Arrangement::Parallel && n == 6 {
        // For n = 6, Jᵀ K_p J = k_p exactly, so eq. 70 is k_c = Jᵀ K_target J − k_p: this never forms the
        // cancelling difference K_target − K_p (K_p grows like cond(J)² near a singularity).
        joint_stiffness(&j, &resolved.stiffness.matrix) - kp_joint
    } else {
        joint_stiffness(&j, &k_c)
    };
    // A requested self-motion stiffness: in the parallel arrangement its terms go into k_c (the serial one
    // adds them to the joint control compliance, see `Synthesis::realise`).
    let kc_joint = match (&core.nullspace, arrangement) {
        (Some(kn), Arrangement::Parallel) => {
            nullspace::parallel_control(&kc_joint, kp_joint, &nullspace::null_basis(&j), kn)?
        }
        _ => kc_joint,
    };
    // Finite inputs near the ends of the f64 range can still overflow in any of the products above (found by
    // fuzzing: K_p from a C_p near f64::MIN_POSITIVE): no infinite or NaN matrix is ever returned.
    let all_finite = [
        c_p.matrix.as_slice(),
        k_p.matrix.as_slice(),
        k_c.as_slice(),
        kc_joint.as_slice(),
    ]
    .iter()
    .all(|m| m.iter().all(|x| x.is_finite()))
        && c_c
            .as_ref()
            .is_none_or(|m| m.matrix.iter().all(|x| x.is_finite()));
    if !all_finite {
        return Err(IsotropyError::NonFinite {
            what: "synthesis (overflow)",
        });
    }
    Ok(Synthesis {
        j,
        point,
        target: resolved,
        c_p,
        k_p,
        k_c: Stiffness::new(k_c, point),
        c_c,
        kp_joint: kp_joint.clone(),
        kc_joint,
        cond,
        kind: target.kind,
        arrangement: *arrangement,
        nullspace_stiffness: core.nullspace.clone(),
    })
}

/// The n-joint route for any `n ≥ 6`, six joints included, with the parameter checks of [`super::synthesize`].
/// Not the front door: the tests compare the six-joint kernels against it.
///
/// # Errors
/// As [`super::synthesize`].
///
/// ```
/// use isocomp::mapping::JointStiffness;
/// use isocomp::synthesis::{synthesize, synthesize_n_joint_route, Arrangement, SynthesisParams, Target};
/// let arm = screw_core::SerialChain::from_dh(&[0.0; 6], &[0.3, 0.2, 0.1, 0.05, 0.0, 0.1],
///     &[1.0, 1.2, -0.7, 1.5, -1.5, 0.0]).unwrap();
/// let kp = JointStiffness::diagonal(&[100.0; 6]).unwrap();
/// let q = [0.3, 0.5, 0.7, 0.2, 0.9, 0.4];
/// let (t, p) = (Target::local(1e-2, 1e-2), SynthesisParams { max_cond: 1e9, ..Default::default() });
/// let a = synthesize(&arm, &q, &kp, &t, Arrangement::Serial, &p).unwrap();
/// let b = synthesize_n_joint_route(&arm, &q, &kp, &t, Arrangement::Serial, &p).unwrap();
/// assert!((&a.kc_joint - &b.kc_joint).amax() < 1e-9 * b.kc_joint.amax());
/// ```
pub fn synthesize_n_joint_route(
    arm: &SerialChain,
    q: &[f64],
    kp: &JointStiffness,
    target: &Target,
    arrangement: Arrangement,
    params: &SynthesisParams,
) -> Result<Synthesis, IsotropyError> {
    let core = Core::new_n_joint(arm.dof(), kp, target, arrangement, params)?;
    let mut j = Matrix6xX::zeros(arm.dof());
    let tip = arm.jacobian_into(q, &target.tool_point, &mut j)?;
    from_jacobian(j, tip * target.tool_point, &core)
}
