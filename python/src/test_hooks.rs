//! Hooks for the test suite only, behind the cargo feature `test-hooks` (release wheels do not enable it).
use crate::errors::{catch_panic, guard, internal, invalid_input};
use pyo3::prelude::*;
use rayon::prelude::*;

/// For the test suite only (cargo feature `test-hooks`, which release wheels do not enable): panic deliberately
/// (`where_` = `"gil"`: while holding the GIL; `"pool"`: in a rayon worker with the GIL released), to check that
/// a panic surfaces as `kinestat.InternalError`.
#[pyfunction]
pub fn _panic_for_tests(py: Python<'_>, where_: &str) -> PyResult<()> {
    match where_ {
        "gil" => guard(|| -> PyResult<()> { panic!("deliberate panic (GIL held)") }),
        "pool" => py
            .detach(|| {
                catch_panic(|| {
                    (0..64usize).into_par_iter().for_each(|i| {
                        if i == 37 {
                            panic!("deliberate panic in a rayon worker");
                        }
                    })
                })
            })
            .map_err(internal),
        other => Err(invalid_input(
            "where_",
            format!("{other:?}: expected 'gil' or 'pool'"),
        )),
    }
}

/// Register the test hooks.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_panic_for_tests, m)?)?;
    Ok(())
}
