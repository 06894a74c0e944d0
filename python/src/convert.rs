//! numpy ⇄ nalgebra conversions shared by every binding module.
//!
//! Inputs:
//! - a numpy array must have a float64 dtype (any byte order); other dtypes raise `InvalidInputError`
//!   rather than being cast silently (an int array of joint angles in degrees is a classic bug);
//! - Python sequences and scalars (`[0.1, 0.2]`, `(1, 2, 3)`) are converted with `numpy.asarray(x, float64)`;
//! - any memory layout is accepted (C, Fortran, strided views): elements are read through an `ndarray` view;
//! - the shape is checked exactly and reported as `DimensionError(what, expected, found)`;
//! - NaN and ±inf raise `NonFiniteError(what)` in the readers that say `finite`.
//!
//! Outputs are fresh C-contiguous float64 arrays.

use crate::errors::{dimension, invalid_input, non_finite};
use nalgebra::{
    DMatrix, Dim, Isometry3, Matrix, Matrix3, Matrix4, Matrix6, Point3, RawStorage, Rotation3,
    Translation3, UnitQuaternion, Vector3, Vector6,
};
use numpy::ndarray::{Array1, Array2, ArrayViewD};
use numpy::{
    PyArray1, PyArray2, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;

/// Tolerance on `RᵀR = I`, `det R = 1` and the bottom row of a homogeneous matrix.
pub const RIGID_TOL: f64 = 1e-9;

/// `obj` as a float64 numpy array (no copy for a native float64 array).
///
/// # Errors
/// `InvalidInputError` for a non-float64 array or an object numpy cannot turn into a float array.
pub fn as_f64_array<'py>(
    obj: &Bound<'py, PyAny>,
    what: &str,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if let Ok(arr) = obj.cast::<PyArrayDyn<f64>>() {
        return Ok(arr.clone());
    }
    let py = obj.py();
    if obj.is_none() {
        return Err(invalid_input(
            what,
            format!("{what}: expected a float64 array, got None"),
        ));
    }
    if let Ok(untyped) = obj.cast::<PyUntypedArray>() {
        let dt = untyped.dtype();
        // A float64 array in non-native byte order is still float64: convert it. Anything else is rejected.
        if !(dt.kind() == b'f' && dt.itemsize() == 8) {
            let name = dt
                .str()
                .map(|s| s.to_string())
                .unwrap_or_else(|_| "?".to_owned());
            return Err(invalid_input(
                what,
                format!("{what}: expected a float64 array, got dtype {name}"),
            ));
        }
    }
    let np = py.import("numpy")?;
    let converted = np.call_method1("asarray", (obj, "float64")).map_err(|e| {
        invalid_input(
            what,
            format!("{what}: cannot convert to a float64 array ({e})"),
        )
    })?;
    converted
        .cast_into::<PyArrayDyn<f64>>()
        .map_err(|_| invalid_input(what, format!("{what}: cannot convert to a float64 array")))
}

/// Check the shape of `view` against `expected` (`None` = any length).
fn check_shape(view: &ArrayViewD<'_, f64>, what: &str, expected: &[Option<usize>]) -> PyResult<()> {
    let shape = view.shape();
    let ok = shape.len() == expected.len()
        && shape
            .iter()
            .zip(expected)
            .all(|(s, e)| e.is_none_or(|e| e == *s));
    if ok {
        Ok(())
    } else {
        Err(dimension(what, expected, shape))
    }
}

fn check_finite(view: &ArrayViewD<'_, f64>, what: &str) -> PyResult<()> {
    if view.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(non_finite(what))
    }
}

/// Run `f` on a checked read-only view of `obj` with the given shape.
pub fn with_view<R>(
    obj: &Bound<'_, PyAny>,
    what: &str,
    expected: &[Option<usize>],
    finite: bool,
    f: impl FnOnce(ArrayViewD<'_, f64>) -> R,
) -> PyResult<R> {
    let arr = as_f64_array(obj, what)?;
    let ro = arr
        .try_readonly()
        .map_err(|e| invalid_input(what, format!("{what}: cannot borrow array ({e})")))?;
    let view = ro.as_array();
    check_shape(&view, what, expected)?;
    if finite {
        check_finite(&view, what)?;
    }
    Ok(f(view))
}

/// A 1-D array of length `n` (any length for `None`), finite.
pub fn vector(obj: &Bound<'_, PyAny>, what: &str, n: Option<usize>) -> PyResult<Vec<f64>> {
    // A contiguous native float64 vector (a posture in a control loop) is copied out directly: the copy is
    // made with the GIL held, so it needs no entry in numpy's borrow registry (whose lock and lookup cost
    // more than the copy).
    if let Ok(arr) = obj.cast::<PyArray1<f64>>() {
        if let Ok(v) = arr.to_vec() {
            if n.is_some_and(|n| n != v.len()) {
                return Err(dimension(what, &[n], &[v.len()]));
            }
            if !v.iter().all(|x| x.is_finite()) {
                return Err(non_finite(what));
            }
            return Ok(v);
        }
    }
    with_view(obj, what, &[n], true, |v| v.iter().copied().collect())
}

/// A finite 3-vector.
pub fn vector3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vector3<f64>> {
    let v = vector(obj, what, Some(3))?;
    Ok(Vector3::new(v[0], v[1], v[2]))
}

/// A finite point, shape (3,).
pub fn point3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Point3<f64>> {
    vector3(obj, what).map(Point3::from)
}

/// A finite 6-vector (linear-first by the workspace convention).
pub fn vector6(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vector6<f64>> {
    let v = vector(obj, what, Some(6))?;
    Ok(Vector6::from_column_slice(&v))
}

/// A finite `(rows, cols)` matrix (`None` = any size).
pub fn dmatrix(
    obj: &Bound<'_, PyAny>,
    what: &str,
    rows: Option<usize>,
    cols: Option<usize>,
) -> PyResult<DMatrix<f64>> {
    with_view(obj, what, &[rows, cols], true, |v| {
        let s = v.shape();
        DMatrix::from_fn(s[0], s[1], |i, j| v[[i, j]])
    })
}

/// A finite 3×3 matrix.
pub fn matrix3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Matrix3<f64>> {
    with_view(obj, what, &[Some(3), Some(3)], true, |v| {
        Matrix3::from_fn(|i, j| v[[i, j]])
    })
}

/// A finite 4×4 matrix.
pub fn matrix4(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Matrix4<f64>> {
    with_view(obj, what, &[Some(4), Some(4)], true, |v| {
        Matrix4::from_fn(|i, j| v[[i, j]])
    })
}

/// A finite 6×6 matrix.
pub fn matrix6(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Matrix6<f64>> {
    with_view(obj, what, &[Some(6), Some(6)], true, |v| {
        Matrix6::from_fn(|i, j| v[[i, j]])
    })
}

/// A finite rotation matrix (3×3, `RᵀR = I` and `det R = +1` to [`RIGID_TOL`]).
pub fn rotation3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Rotation3<f64>> {
    let r = matrix3(obj, what)?;
    check_rotation(&r, what)?;
    Ok(Rotation3::from_matrix_unchecked(r))
}

fn check_rotation(r: &Matrix3<f64>, what: &str) -> PyResult<()> {
    let orth = (r.transpose() * r - Matrix3::identity()).amax();
    let det = r.determinant();
    if orth > RIGID_TOL || (det - 1.0).abs() > RIGID_TOL {
        return Err(invalid_input(
            what,
            format!(
                "{what}: not a rotation (|RᵀR − I|max = {orth:.3e}, det R = {det:.12}; tolerance {RIGID_TOL:e})"
            ),
        ));
    }
    Ok(())
}

/// A homogeneous 4×4 rigid transform `[[R, p], [0, 1]]` as an isometry.
///
/// # Errors
/// `DimensionError` for a shape other than (4, 4), `NonFiniteError`, `InvalidInputError` when the bottom row is
/// not `[0, 0, 0, 1]` or `R` is not a rotation (to [`RIGID_TOL`]).
pub fn isometry(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Isometry3<f64>> {
    let m = matrix4(obj, what)?;
    let bottom = [m[(3, 0)], m[(3, 1)], m[(3, 2)], m[(3, 3)] - 1.0];
    if bottom.iter().any(|x| x.abs() > RIGID_TOL) {
        return Err(invalid_input(
            what,
            format!("{what}: bottom row of a homogeneous matrix must be [0, 0, 0, 1]"),
        ));
    }
    let r: Matrix3<f64> = m.fixed_view::<3, 3>(0, 0).into();
    check_rotation(&r, what)?;
    let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    Ok(Isometry3::from_parts(
        Translation3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]),
        rot,
    ))
}

/// An `(N, n)` float64 array as `N` row vectors packed row-major (`n` fixed), finite.
pub fn rows(obj: &Bound<'_, PyAny>, what: &str, n: usize) -> PyResult<(usize, Vec<f64>)> {
    with_rows(obj, what, n, |count, flat| (count, flat.to_vec()))
}

/// Run `f(count, rows)` on an `(count, n)` finite array's rows, row-major: the array's own memory when it is
/// C-contiguous (no copy of a large batch), a row-major copy otherwise.
pub fn with_rows<R>(
    obj: &Bound<'_, PyAny>,
    what: &str,
    n: usize,
    f: impl FnOnce(usize, &[f64]) -> R,
) -> PyResult<R> {
    with_view(obj, what, &[None, Some(n)], true, |v| {
        let count = v.shape()[0];
        match v.as_slice() {
            Some(flat) => f(count, flat),
            None => f(count, &v.iter().copied().collect::<Vec<f64>>()),
        }
    })
}

/// Any nalgebra matrix as a new 2-D numpy array.
pub fn matrix_to_py<'py, R: Dim, C: Dim, S: RawStorage<f64, R, C>>(
    py: Python<'py>,
    m: &Matrix<f64, R, C, S>,
) -> Bound<'py, PyArray2<f64>> {
    let a = Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]);
    PyArray2::from_owned_array(py, a)
}

/// Any nalgebra column vector (or slice) as a new 1-D numpy array.
pub fn vector_to_py<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_owned_array(py, Array1::from(v.to_vec()))
}

/// An isometry as its 4×4 homogeneous matrix.
pub fn isometry_to_py<'py>(py: Python<'py>, t: &Isometry3<f64>) -> Bound<'py, PyArray2<f64>> {
    matrix_to_py(py, &t.to_homogeneous())
}

/// A new array, read-only, as the value a frozen result keeps and hands out on every access (so that one
/// caller cannot change what another reads).
pub fn read_only<T: numpy::Element, D: numpy::ndarray::Dimension>(
    a: Bound<'_, numpy::PyArray<T, D>>,
) -> PyResult<Py<PyAny>> {
    a.try_readwrite()
        .map_err(|e| crate::errors::internal(e.to_string()))?
        .make_nonwriteable();
    Ok(a.into_any().unbind())
}

/// `format(x, spec)` as Python writes it (a repr's numbers read as Python's).
pub fn py_format(py: Python<'_>, x: f64, spec: &str) -> String {
    pyo3::types::PyFloat::new(py, x)
        .call_method1(pyo3::intern!(py, "__format__"), (spec,))
        .and_then(|s| s.extract::<String>())
        .unwrap_or_else(|_| x.to_string())
}
