//! The `kinestat._native` extension module: pyo3 bindings of `screw-core`, `isocomp` (with
//! `isocomp::impedance`) and `hybrid3rpr`.
//!
//! The public Python API is the pure-Python package `kinestat`, which re-exports these names. Shared pieces:
//! [`convert`] (numpy ⇄ nalgebra, shape/dtype/finiteness checks) and [`errors`] (Rust error enums → the
//! exception classes of `kinestat/errors.py`).
// Binding code neither unwraps nor expects: every failure reaches Python as a typed exception.
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]
use pyo3::prelude::*;

pub mod convert;
pub mod equilibrium;
pub mod errors;
pub mod examples;
pub mod hybrid;
pub mod identify;
pub mod impedance;
pub mod impedance_arms;
pub mod isocomp;
pub mod lie;
pub mod loaded;
pub mod redundant;
pub mod screw;
pub mod sweep;
pub mod synthesis;
#[cfg(feature = "test-hooks")]
pub mod test_hooks;

/// The native module: every area registers its own classes and functions.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    screw::register(m)?;
    isocomp::register(m)?;
    synthesis::register(m)?;
    equilibrium::register(m)?;
    loaded::register(m)?;
    impedance::register(m)?;
    hybrid::register(m)?;
    examples::register(m)?;
    redundant::register(m)?;
    lie::register(m)?;
    sweep::register(m)?;
    identify::register(m)?;
    #[cfg(feature = "test-hooks")]
    test_hooks::register(m)?;
    Ok(())
}
