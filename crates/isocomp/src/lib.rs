//! # isocomp
//!
//! Isotropic compliance in SE(3) (Verotti, Masarati, Morandini, Belfiore 2016) and spatial impedance control
//! (Fasse & Broenink 1997), on top of [`screw_core`]. Linear-first throughout: twists `[δp; δθ]`, wrenches `[f; m]`.

pub mod classify;
pub mod equilibrium;
mod error;
pub mod examples;
pub mod fast;
pub mod identify;
pub mod impedance;
pub mod mapping;
pub mod synthesis;

pub use error::IsotropyError;
