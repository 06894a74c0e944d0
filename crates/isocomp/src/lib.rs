//! # isocomp
//!
//! Isotropic compliance in SE(3) (Verotti, Masarati, Morandini, Belfiore 2016) and spatial impedance control
//! (Fasse & Broenink 1997), on top of [`screw_core`]. Linear-first throughout: twists `[δp; δθ]`, wrenches `[f; m]`.
// Library code neither unwraps nor expects: a failure is a typed error, and an invariant that cannot fail says
// why in an `allow` with its reason. Tests may unwrap.
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

pub mod classify;
pub mod equilibrium;
mod error;
pub mod examples;
mod fast;
pub mod identify;
pub mod impedance;
pub mod loaded;
pub mod mapping;
mod names;
pub mod sweep;
pub mod synthesis;

pub use error::IsotropyError;
