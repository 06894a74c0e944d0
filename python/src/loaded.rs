//! Bindings of stiffness under load: the kinematic Hessian (`SerialChain.hessian`, `hessian_batch`), the loaded
//! tangent compliance and stiffness of `isocomp::loaded`, and the load-aware synthesis.
//!
//! The pure-Python layer (`kinestat/loaded.py`) wraps the dicts returned here.

use crate::convert::{
    as_f64_array, dmatrix, matrix_to_py, point3, vector, vector6, vector_to_py, with_rows,
};
use crate::errors::{
    catch_panic, core_dimension_mismatch, core_non_finite, internal, invalid_input, raise,
    screw_error, ErrorClass, OrRaise,
};
use crate::isocomp::{isotropy_error, Request};
use crate::screw::PySerialChain;
use isocomp::loaded::{
    loaded_compliance, loaded_compliance_batch, synthesize_preloaded, LoadedError, LoadedParams,
    LoadedStiffness,
};
use nalgebra::{DMatrix, DVector, Matrix6xX, Point3};
use numpy::ndarray::{Array3, Array4};
use numpy::{PyArray3, PyArray4, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use screw_core::{SerialChain, Wrench};

/// `LoadedError` → the matching `kinestat.errors` class, fields as attributes.
fn loaded_error(e: LoadedError) -> PyErr {
    let msg = e.to_string();
    match e {
        LoadedError::DimensionMismatch {
            what,
            expected,
            found,
        } => core_dimension_mismatch(msg, what, expected, found),
        LoadedError::NonFinite { what } => core_non_finite(msg, what),
        LoadedError::NonPositive { what, value } => raise(
            ErrorClass::InvalidInput,
            "NonPositive",
            msg,
            &[("what", what.into()), ("value", value.into())],
        ),
        LoadedError::Buckling {
            cond,
            min_singular_value,
        } => raise(
            ErrorClass::SingularMatrix,
            "Buckling",
            msg,
            &[
                ("cond", cond.into()),
                ("min_singular_value", min_singular_value.into()),
            ],
        ),
        LoadedError::NoCartesianStiffness { rank } => raise(
            ErrorClass::SingularMatrix,
            "NoCartesianStiffness",
            msg,
            &[("rank", rank.into())],
        ),
        LoadedError::Synthesis(e) => isotropy_error(e),
        LoadedError::Chain(e) => screw_error(e),
        // Non-exhaustive: a later variant still reaches Python as a KinestatError.
        #[allow(unreachable_patterns)]
        _ => raise(ErrorClass::Kinestat, "LoadedError", msg, &[]),
    }
}

impl<T> OrRaise<T> for Result<T, LoadedError> {
    fn or_raise(self) -> PyResult<T> {
        self.map_err(loaded_error)
    }
}

fn tool_point_or_origin(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Point3<f64>> {
    obj.map(|p| point3(p, "tool_point"))
        .transpose()
        .map(|p| p.unwrap_or_else(Point3::origin))
}

/// `(6, n, n)` C-order data of the Hessian `H[k, i, j] = ∂J[k, i]/∂q_j` from `h[j][(k, i)]`.
fn hessian_flat(h: &[Matrix6xX<f64>], out: &mut [f64]) {
    let n = h.len();
    for k in 0..6 {
        for i in 0..n {
            for (j, hj) in h.iter().enumerate() {
                out[(k * n + i) * n + j] = hj[(k, i)];
            }
        }
    }
}

/// `SerialChain.hessian`: `(6, n, n)`.
pub fn hessian<'py>(
    py: Python<'py>,
    chain: &SerialChain,
    q: &Bound<'py, PyAny>,
    tool_point: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    let n = chain.dof();
    let q = vector(q, "q", Some(n))?;
    let p = tool_point_or_origin(tool_point)?;
    let h = chain.jacobian_hessian(&q, &p).or_raise()?;
    let mut flat = vec![0.0; 6 * n * n];
    hessian_flat(&h, &mut flat);
    let a = Array3::from_shape_vec((6, n, n), flat).map_err(|e| internal(e.to_string()))?;
    Ok(PyArray3::from_owned_array(py, a))
}

/// `SerialChain.hessian_batch`: `(N, 6, n, n)`, in parallel, GIL released, one Jacobian and Hessian buffer
/// per rayon task (no allocation per posture beyond them).
pub fn hessian_batch<'py>(
    py: Python<'py>,
    chain: &SerialChain,
    qs: &Bound<'py, PyAny>,
    tool_point: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray4<f64>>> {
    let n = chain.dof();
    let p = tool_point_or_origin(tool_point)?;
    let (count, flat) = with_rows(qs, "qs", n, |count, rows| {
        let mut out = vec![0.0; count * 6 * n * n];
        let r = py.detach(|| {
            catch_panic(|| {
                out.par_chunks_mut((6 * n * n).max(1))
                    .zip(rows.par_chunks(n.max(1)))
                    .try_for_each_init(
                        || (Matrix6xX::zeros(n), vec![Matrix6xX::zeros(n); n]),
                        |(j, h), (slot, q)| {
                            chain.jacobian_hessian_into(q, &p, j, h)?;
                            hessian_flat(h, slot);
                            Ok::<(), screw_core::ScrewError>(())
                        },
                    )
            })
        });
        (count, r.map(|r| r.map(|()| out)))
    })?;
    let flat = flat.map_err(internal)?.or_raise()?;
    let a = Array4::from_shape_vec((count, 6, n, n), flat).map_err(|e| internal(e.to_string()))?;
    Ok(PyArray4::from_owned_array(py, a))
}

/// A joint stiffness `(n,)` (diagonal) or `(n, n)` (any: the total of passive and control).
fn joint_matrix(obj: &Bound<'_, PyAny>, what: &str, n: usize) -> PyResult<DMatrix<f64>> {
    if as_f64_array(obj, what)?.ndim() == 2 {
        dmatrix(obj, what, Some(n), Some(n))
    } else {
        Ok(DMatrix::from_diagonal(&DVector::from_vec(vector(
            obj,
            what,
            Some(n),
        )?)))
    }
}

fn params(tool_point: Option<&Bound<'_, PyAny>>, max_cond: f64) -> PyResult<LoadedParams> {
    if !max_cond.is_finite() || max_cond <= 0.0 {
        return Err(invalid_input(
            "max_cond",
            format!("max_cond must be a positive finite number, got {max_cond}"),
        ));
    }
    Ok(LoadedParams {
        tool_point: tool_point_or_origin(tool_point)?,
        max_cond,
    })
}

/// The wrench `[f; m]` referred to `wrench_point` (base coordinates), or to the tool point `P(q)` when `None`.
fn load(
    chain: &SerialChain,
    q: &[f64],
    w: &Bound<'_, PyAny>,
    what: &str,
    wrench_point: Option<&Bound<'_, PyAny>>,
    tool_point: &Point3<f64>,
) -> PyResult<Wrench> {
    let v = vector6(w, what)?;
    let p = match wrench_point {
        Some(p) => point3(p, "wrench_point")?,
        None => chain.base_from_tip(q).or_raise()? * tool_point,
    };
    Ok(Wrench::from_vector(&v, p))
}

fn loaded_dict<'py>(py: Python<'py>, l: &LoadedStiffness) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("C", matrix_to_py(py, &l.compliance.matrix))?;
    d.set_item(
        "K",
        l.stiffness.as_ref().map(|k| matrix_to_py(py, &k.matrix)),
    )?;
    d.set_item("G", matrix_to_py(py, &l.geometric))?;
    d.set_item("tangent", matrix_to_py(py, &l.tangent))?;
    d.set_item("J", matrix_to_py(py, &l.j))?;
    d.set_item("point", vector_to_py(py, l.point.coords.as_slice()))?;
    d.set_item("wrench", vector_to_py(py, l.wrench.to_vector().as_slice()))?;
    Ok(d)
}

/// The loaded tangent compliance (and stiffness, when it exists) of `arm` at `q` with total joint stiffness
/// `k` under the dead load `wrench`; a dict wrapped by `kinestat.loaded_compliance` / `loaded_stiffness`.
#[pyfunction]
#[pyo3(signature = (arm, q, k, wrench, tool_point=None, wrench_point=None, max_cond=1e12))]
#[allow(clippy::too_many_arguments)]
pub fn _loaded_compliance<'py>(
    py: Python<'py>,
    arm: &Bound<'py, PySerialChain>,
    q: &Bound<'py, PyAny>,
    k: &Bound<'py, PyAny>,
    wrench: &Bound<'py, PyAny>,
    tool_point: Option<&Bound<'py, PyAny>>,
    wrench_point: Option<&Bound<'py, PyAny>>,
    max_cond: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let chain = &arm.get().chain;
    let n = chain.dof();
    let q = vector(q, "q", Some(n))?;
    let k = joint_matrix(k, "k", n)?;
    let params = params(tool_point, max_cond)?;
    let w = load(
        chain,
        &q,
        wrench,
        "wrench",
        wrench_point,
        &params.tool_point,
    )?;
    let l = py
        .detach(|| catch_panic(|| loaded_compliance(chain, &q, &k, &w, &params)))
        .map_err(internal)?
        .or_raise()?;
    loaded_dict(py, &l)
}

/// `_loaded_compliance` over the rows of `qs` `(N, n)`, in parallel with the GIL released; the wrench
/// `[f; m]` is referred to each posture's tool point. Returns `(C, K)` stacked `(N, 6, 6)` (`K` is `None`
/// when some posture has no Cartesian stiffness). The first failing posture raises its error.
#[pyfunction]
#[pyo3(signature = (arm, qs, k, wrench, tool_point=None, max_cond=1e12))]
#[allow(clippy::type_complexity)]
pub fn _loaded_compliance_batch<'py>(
    py: Python<'py>,
    arm: &Bound<'py, PySerialChain>,
    qs: &Bound<'py, PyAny>,
    k: &Bound<'py, PyAny>,
    wrench: &Bound<'py, PyAny>,
    tool_point: Option<&Bound<'py, PyAny>>,
    max_cond: f64,
) -> PyResult<(Bound<'py, PyArray3<f64>>, Option<Bound<'py, PyArray3<f64>>>)> {
    let chain = &arm.get().chain;
    let n = chain.dof();
    let k = joint_matrix(k, "k", n)?;
    let params = params(tool_point, max_cond)?;
    let w = vector6(wrench, "wrench")?;
    let (count, results) = with_rows(qs, "qs", n, |count, rows| {
        let r = py.detach(|| catch_panic(|| loaded_compliance_batch(chain, rows, &k, &w, &params)));
        (count, r)
    })?;
    let results = results.map_err(internal)?.or_raise()?;
    let mut c = vec![0.0; count * 36];
    let mut kk = vec![0.0; count * 36];
    let mut all_k = true;
    for (idx, r) in results.into_iter().enumerate() {
        let l = r.or_raise()?;
        for row in 0..6 {
            for col in 0..6 {
                c[idx * 36 + row * 6 + col] = l.compliance.matrix[(row, col)];
                if let Some(s) = &l.stiffness {
                    kk[idx * 36 + row * 6 + col] = s.matrix[(row, col)];
                }
            }
        }
        all_k &= l.stiffness.is_some();
    }
    let c = Array3::from_shape_vec((count, 6, 6), c).map_err(|e| internal(e.to_string()))?;
    let kk = Array3::from_shape_vec((count, 6, 6), kk).map_err(|e| internal(e.to_string()))?;
    Ok((
        PyArray3::from_owned_array(py, c),
        all_k.then(|| PyArray3::from_owned_array(py, kk)),
    ))
}

/// The load-aware synthesis: the arguments of `_synthesize` and the `preload` `[f; m]` (referred to the tool
/// point, or to `preload_point` in base coordinates); returns a dict wrapped by
/// `kinestat.synthesize_preloaded`.
#[pyfunction]
#[pyo3(signature = (arm, q, kp, cd, cr, preload, kind="local", arrangement="parallel", wrench=None,
                    twist_axis_offset=None, wrench_point=None, tool_point=None, max_cond=1e4,
                    project_offset=false, preload_point=None))]
#[allow(clippy::too_many_arguments)]
pub fn _synthesize_preloaded<'py>(
    py: Python<'py>,
    arm: &Bound<'py, PySerialChain>,
    q: &Bound<'py, PyAny>,
    kp: &Bound<'py, PyAny>,
    cd: f64,
    cr: f64,
    preload: &Bound<'py, PyAny>,
    kind: &str,
    arrangement: &str,
    wrench: Option<&Bound<'py, PyAny>>,
    twist_axis_offset: Option<&Bound<'py, PyAny>>,
    wrench_point: Option<&Bound<'py, PyAny>>,
    tool_point: Option<&Bound<'py, PyAny>>,
    max_cond: f64,
    project_offset: bool,
    preload_point: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let chain = &arm.get().chain;
    let q = vector(q, "q", Some(chain.dof()))?;
    let req = Request::parse(
        chain,
        kp,
        cd,
        cr,
        kind,
        arrangement,
        wrench,
        twist_axis_offset,
        wrench_point,
        tool_point,
        max_cond,
        project_offset,
    )?;
    let lp = LoadedParams {
        tool_point: req.tool_point,
        ..LoadedParams::default()
    };
    let w0 = load(chain, &q, preload, "preload", preload_point, &lp.tool_point)?;
    let s = py
        .detach(|| {
            catch_panic(|| {
                let target = req.target(chain, &q).map_err(LoadedError::from)?;
                synthesize_preloaded(
                    chain,
                    &q,
                    &req.kp,
                    &target,
                    req.arrangement,
                    &w0,
                    &req.params,
                    &lp,
                )
            })
        })
        .map_err(internal)?
        .or_raise()?;
    let d = PyDict::new(py);
    d.set_item("q", vector_to_py(py, &q))?;
    d.set_item("q_e", vector_to_py(py, &s.q_e))?;
    d.set_item(
        "preload",
        vector_to_py(py, s.preload.to_vector().as_slice()),
    )?;
    d.set_item("point", vector_to_py(py, s.preload.point.coords.as_slice()))?;
    d.set_item("G", matrix_to_py(py, &s.geometric))?;
    d.set_item("kc", matrix_to_py(py, &s.kc_joint))?;
    d.set_item("cc", s.cc_joint.as_ref().map(|c| matrix_to_py(py, c)))?;
    d.set_item("total", matrix_to_py(py, &s.total_joint))?;
    d.set_item("tangent", matrix_to_py(py, &s.tangent))?;
    d.set_item("Kc", s.k_c.as_ref().map(|k| matrix_to_py(py, &k.matrix)))?;
    d.set_item("C", matrix_to_py(py, &s.c.matrix))?;
    d.set_item(
        "C_target",
        matrix_to_py(py, &s.unloaded.target.compliance.matrix),
    )?;
    d.set_item("kc_unloaded", matrix_to_py(py, &s.unloaded.kc_joint))?;
    let unloaded = s.unloaded.realise().or_raise()?;
    d.set_item("total_unloaded", matrix_to_py(py, &unloaded.total_joint))?;
    d.set_item("target_residual", s.target_residual)?;
    d.set_item("conservative", s.conservative)?;
    d.set_item("kc_skew_norm", s.kc_parts.skew_norm)?;
    d.set_item("kc_norm", s.kc_parts.norm)?;
    d.set_item(
        "tangent_sym_eigenvalues",
        vector_to_py(py, s.tangent_sym_eigenvalues.as_slice()),
    )?;
    d.set_item("min_tangent_eigenvalue", s.min_tangent_eigenvalue)?;
    d.set_item("stable", s.stable)?;
    Ok(d)
}

/// Add the functions of stiffness under load to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_loaded_compliance, m)?)?;
    m.add_function(wrap_pyfunction!(_loaded_compliance_batch, m)?)?;
    m.add_function(wrap_pyfunction!(_synthesize_preloaded, m)?)?;
    Ok(())
}
