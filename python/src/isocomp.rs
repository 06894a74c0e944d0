//! Bindings of `isocomp`: compliance synthesis (`synthesize`, `synthesize_batch`) and classification.
use pyo3::prelude::*;

/// Add the isocomp functions to the native module.
pub fn register(_m: &Bound<'_, PyModule>) -> PyResult<()> {
    Ok(())
}
