//! The robots of `isocomp::examples` for `kinestat.examples`: one table of numbers, in Rust.
use crate::errors::invalid_input;
use crate::screw::PySerialChain;
use pyo3::prelude::*;

/// `(arm, kp, q, cd, cr)`: an example's arm, passive joint stiffness, posture and target coefficients.
pub type ExampleParts = (PySerialChain, Vec<f64>, Vec<f64>, f64, f64);

/// `(arm, kp, q, cd, cr)` of the example called `name` (`"puma"`, `"panda"`, `"xarm7"`).
#[pyfunction]
pub fn _example(name: &str) -> PyResult<ExampleParts> {
    let ex = isocomp::examples::by_name(name).ok_or_else(|| {
        invalid_input(
            "name",
            format!("unknown example {name:?}; expected one of \"puma\", \"panda\", \"xarm7\""),
        )
    })?;
    Ok((PySerialChain { chain: ex.arm }, ex.kp, ex.q, ex.cd, ex.cr))
}

/// Register the examples' constructor.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_example, m)?)?;
    Ok(())
}
