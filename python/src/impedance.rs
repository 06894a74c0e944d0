//! Bindings of `isocomp::impedance` (owned by the impedance engineer; this stub only keeps the crate building).
use pyo3::prelude::*;

/// Add the impedance classes and functions to the native module.
pub fn register(_m: &Bound<'_, PyModule>) -> PyResult<()> {
    Ok(())
}
