//! The two routes of the synthesis for a 6-joint arm, in one shape so that tests can compare them: the
//! fixed-size 6-joint engine and the general n-joint route.

use isocomp::fast::Synthesizer6;
use isocomp::mapping::JointStiffness;
use isocomp::synthesis::{synthesize, Arrangement, SynthesisParams, Target};
use isocomp::IsotropyError;
use nalgebra::{DMatrix, Matrix6, Matrix6xX};
use screw_core::{Compliance, SerialChain, Stiffness};

/// What both routes compute.
#[derive(Debug, Clone)]
pub struct Parts {
    pub j: Matrix6xX<f64>,
    pub c_p: Compliance,
    pub k_p: Stiffness,
    pub k_c: Stiffness,
    pub c_c: Option<Compliance>,
    pub kc_joint: DMatrix<f64>,
}

/// The fixed-size 6-joint engine.
pub fn six(
    arm: &SerialChain,
    q: &[f64],
    kp: &JointStiffness,
    t: &Target,
    arrangement: Arrangement,
    params: &SynthesisParams,
) -> Result<Parts, IsotropyError> {
    let s = Synthesizer6::new(arm, kp, t, arrangement, params)?.synthesize(q)?;
    let d = |m: &Matrix6<f64>| DMatrix::from_fn(6, 6, |r, c| m[(r, c)]);
    Ok(Parts {
        j: Matrix6xX::from_fn(6, |r, c| s.j[(r, c)]),
        c_p: s.c_p,
        k_p: s.k_p,
        k_c: s.k_c,
        c_c: s.c_c,
        kc_joint: d(&s.kc_joint),
    })
}

/// The general n-joint route.
pub fn n_joint(
    arm: &SerialChain,
    q: &[f64],
    kp: &JointStiffness,
    t: &Target,
    arrangement: Arrangement,
    params: &SynthesisParams,
) -> Result<Parts, IsotropyError> {
    let s = synthesize(arm, q, kp, t, arrangement, params)?;
    Ok(Parts {
        j: s.j,
        c_p: s.c_p,
        k_p: s.k_p,
        k_c: s.k_c,
        c_c: s.c_c,
        kc_joint: s.kc_joint,
    })
}
