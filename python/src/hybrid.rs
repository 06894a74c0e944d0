//! Bindings of `hybrid3rpr` (owned by the hybrid engineer; this stub only keeps the crate building).
use pyo3::prelude::*;

/// Add the 3-RPR wrist classes and functions to the native module.
pub fn register(_m: &Bound<'_, PyModule>) -> PyResult<()> {
    Ok(())
}
