//! `screw_core::lie` for Python: the exponential and logarithm of SO(3) and SE(3), linear-first twists.
use crate::convert::{
    isometry, isometry_to_py, matrix_to_py, rotation3, vector3, vector6, vector_to_py,
};
use crate::errors::OrRaise;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use screw_core::lie;

/// The 4×4 homogeneous matrix ``exp(ξ)`` of a linear-first twist ``ξ = [v; ω]`` (6,).
///
/// ``H @ se3_exp(ε ξ)`` moves the frame ``H`` along the body twist ``ξ``. ``NonFiniteError`` when ``ξ`` or
/// the result is not finite.
///
/// >>> import numpy as np, kinestat as ks
/// >>> ks.se3_exp([0.0, 0.0, 0.0, 0.0, 0.0, np.pi / 2])[:3, :3].round(12) + 0.0
/// array([[ 0., -1.,  0.],
///        [ 1.,  0.,  0.],
///        [ 0.,  0.,  1.]])
#[pyfunction]
pub fn se3_exp<'py>(
    py: Python<'py>,
    xi: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let h = lie::se3_exp(&vector6(xi, "xi")?).or_raise()?;
    Ok(isometry_to_py(py, &h))
}

/// The linear-first twist ``ξ = [v; ω]`` (6,) with ``exp(ξ) = H``, ``|ω| ≤ π``, of a 4×4 rigid transform.
///
/// >>> import numpy as np, kinestat as ks
/// >>> xi = np.array([0.1, -0.2, 0.3, 0.4, 0.5, -0.6])
/// >>> bool(np.allclose(ks.se3_log(ks.se3_exp(xi)), xi, atol=1e-14))
/// True
#[pyfunction]
pub fn se3_log<'py>(py: Python<'py>, h: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let xi = lie::se3_log(&isometry(h, "H")?);
    Ok(vector_to_py(py, xi.as_slice()))
}

/// The 3×3 rotation ``exp(S(ω))`` of a rotation vector ``ω`` (axis × angle).
///
/// >>> import kinestat as ks
/// >>> ks.so3_exp([0.0, 0.0, 0.3]).round(6)[0]
/// array([ 0.955336, -0.29552 ,  0.      ])
#[pyfunction]
pub fn so3_exp<'py>(
    py: Python<'py>,
    omega: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let r = lie::so3_exp(&vector3(omega, "omega")?).or_raise()?;
    Ok(matrix_to_py(py, r.matrix()))
}

/// The rotation vector ``ω`` (axis × angle, ``|ω| ≤ π``) of a 3×3 rotation matrix: the logarithm of SO(3).
///
/// >>> import numpy as np, kinestat as ks
/// >>> c, s = np.cos(0.3), np.sin(0.3)
/// >>> ks.so3_log([[c, -s, 0], [s, c, 0], [0, 0, 1.0]]).round(12) + 0.0
/// array([0. , 0. , 0.3])
#[pyfunction]
pub fn so3_log<'py>(py: Python<'py>, r: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let w = lie::so3_log(&rotation3(r, "R")?);
    Ok(vector_to_py(py, w.as_slice()))
}

/// Register the exponential and logarithm maps.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(se3_exp, m)?)?;
    m.add_function(wrap_pyfunction!(se3_log, m)?)?;
    m.add_function(wrap_pyfunction!(so3_exp, m)?)?;
    m.add_function(wrap_pyfunction!(so3_log, m)?)?;
    Ok(())
}
