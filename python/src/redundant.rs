//! Redundant arms (n > 6): the orthonormal null-space basis of `J` in which `nullspace_stiffness` and
//! `self_motion_stiffness` are written, and the self-motion (elbow) drift under a tool wrench
//! (`isocomp::synthesis::{null_basis, self_motion_drift}`). The synthesis itself is the front door
//! (`synthesis.rs`).
use crate::convert::{dmatrix, matrix_to_py, vector, vector_to_py};
use crate::errors::OrRaise;
use isocomp::synthesis::{null_basis, self_motion_drift};
use nalgebra::{DVector, Matrix6xX};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

/// `J (6, n)`, `n ≥ 6`, finite.
fn jacobian(j: &Bound<'_, PyAny>) -> PyResult<Matrix6xX<f64>> {
    let j = dmatrix(j, "J", Some(6), None)?;
    if j.ncols() < 6 {
        return Err(crate::errors::dimension(
            "J columns (n >= 6)",
            &[Some(6), Some(6)],
            &[6, j.ncols()],
        ));
    }
    Ok(j.fixed_rows::<6>(0).into_owned())
}

/// An orthonormal basis `(n, n−6)` of the null space of a rank-6 Jacobian `(6, n)`.
#[pyfunction]
pub fn _null_basis<'py>(
    py: Python<'py>,
    j: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    Ok(matrix_to_py(py, &null_basis(&jacobian(j)?)))
}

/// The self-motion coordinates `N^T k^-1 J^T w` of the joint displacement under the tool wrench `w` (6,).
#[pyfunction]
pub fn _self_motion_drift<'py>(
    py: Python<'py>,
    j: &Bound<'py, PyAny>,
    basis: &Bound<'py, PyAny>,
    k: &Bound<'py, PyAny>,
    w: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let j = jacobian(j)?;
    let n = j.ncols();
    let basis = dmatrix(basis, "basis", Some(n), None)?;
    let k = dmatrix(k, "k", Some(n), Some(n))?;
    let w = DVector::from_vec(vector(w, "w", Some(6))?);
    let d = self_motion_drift(&j, &basis, &k, &w).or_raise()?;
    Ok(vector_to_py(py, d.as_slice()))
}

/// Register the redundant-arm functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_null_basis, m)?)?;
    m.add_function(wrap_pyfunction!(_self_motion_drift, m)?)?;
    Ok(())
}
