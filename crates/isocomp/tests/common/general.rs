//! The two routes of the synthesis for a 6-joint arm, so that tests can compare them: the front door (the
//! fixed-size six-joint kernels) and the general n-joint route.

use isocomp::mapping::JointStiffness;
use isocomp::synthesis::{
    synthesize, synthesize_n_joint_route, Arrangement, Synthesis, SynthesisParams, Target,
};
use isocomp::IsotropyError;
use screw_core::SerialChain;

/// The front door (six joints: the fixed-size kernels).
pub fn six(
    arm: &SerialChain,
    q: &[f64],
    kp: &JointStiffness,
    t: &Target,
    arrangement: Arrangement,
    params: &SynthesisParams,
) -> Result<Synthesis, IsotropyError> {
    synthesize(arm, q, kp, t, arrangement, params)
}

/// The general n-joint route.
pub fn n_joint(
    arm: &SerialChain,
    q: &[f64],
    kp: &JointStiffness,
    t: &Target,
    arrangement: Arrangement,
    params: &SynthesisParams,
) -> Result<Synthesis, IsotropyError> {
    synthesize_n_joint_route(arm, q, kp, t, arrangement, params)
}
