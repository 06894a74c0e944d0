//! Bindings of `isocomp::identify`: stiffness from measurements (a Cartesian SPD fit, joint-stiffness
//! calibration, D-optimal posture design). Used by `kinestat.identify`, which wraps the dicts returned here
//! in frozen result classes.
use crate::convert::{dmatrix, matrix_to_py, point3, vector, vector_to_py};
use crate::equilibrium::equilibrium_error;
use crate::errors::{
    catch_panic, core_dimension_mismatch, core_non_finite, internal, raise, screw_error, ErrorClass,
};
use crate::screw::PySerialChain;
use isocomp::identify::{
    design_postures, fit_stiffness, identify_joint_stiffness, DesignOptions, FitWarning,
    IdentifyError, JointFitOptions,
};
use nalgebra::Point3;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// `IdentifyError` → the matching `kinestat.errors` class, fields as attributes.
fn identify_error(e: IdentifyError) -> PyErr {
    let msg = e.to_string();
    match e {
        IdentifyError::DimensionMismatch {
            what,
            expected,
            found,
        } => core_dimension_mismatch(msg, what, expected, found),
        IdentifyError::NonFinite { what } => core_non_finite(msg, what),
        IdentifyError::InvalidParameter { what, reason } => raise(
            ErrorClass::InvalidInput,
            "InvalidParameter",
            msg,
            &[("what", what.into()), ("reason", reason.into())],
        ),
        IdentifyError::TooFewMeasurements { needed, found } => raise(
            ErrorClass::InvalidInput,
            "TooFewMeasurements",
            msg,
            &[("needed", needed.into()), ("found", found.into())],
        ),
        IdentifyError::NotIdentifiable { rank, needed, cond } => raise(
            ErrorClass::SingularMatrix,
            "NotIdentifiable",
            msg,
            &[
                ("rank", rank.into()),
                ("needed", needed.into()),
                ("cond", cond.into()),
            ],
        ),
        IdentifyError::NonPositiveCompliance { joint, compliance } => raise(
            ErrorClass::InvalidInput,
            "NonPositiveCompliance",
            msg,
            &[("joint", joint.into()), ("compliance", compliance.into())],
        ),
        IdentifyError::NoConvergence { iterations, step } => raise(
            ErrorClass::Convergence,
            "NoConvergence",
            msg,
            &[("iterations", iterations.into()), ("step", step.into())],
        ),
        // The equilibrium failure keeps its own class and fields.
        IdentifyError::Equilibrium { source, .. } => equilibrium_error(source),
        IdentifyError::Chain(e) => screw_error(e),
        _ => raise(ErrorClass::Kinestat, "IdentifyError", msg, &[]),
    }
}

fn run<T: Send>(
    py: Python<'_>,
    f: impl FnOnce() -> Result<T, IdentifyError> + Send,
) -> PyResult<T> {
    py.detach(|| catch_panic(f))
        .map_err(internal)?
        .map_err(identify_error)
}

/// Fit the symmetric positive-definite Cartesian stiffness `K` `(6, 6)` to `m` measurements `W ≈ D Kᵀ`:
/// `D` `(m, 6)` small twists `[δp; δθ]`, `W` `(m, 6)` wrenches `[f; m]`, both about `point` `(3,)`.
///
/// Returns a dict: `K`, `stderr` `(6, 6)`, `residual_rms` `(2,)` `[N, N m]`, `excitation` `(6,)`,
/// `warning` (None or `"weak_excitation"`), `rank`, `directions` `(r, 6)`, `constrained`, `iterations`, `point`.
#[pyfunction]
#[pyo3(signature = (d, w, point=None))]
pub fn identify_fit_stiffness<'py>(
    py: Python<'py>,
    d: &Bound<'py, PyAny>,
    w: &Bound<'py, PyAny>,
    point: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = dmatrix(d, "D", None, Some(6))?;
    let w = dmatrix(w, "W", None, Some(6))?;
    let p = point.map_or(Ok(Point3::origin()), |p| point3(p, "point"))?;
    let fit = run(py, || fit_stiffness(&d, &w, p))?;
    let out = PyDict::new(py);
    out.set_item("K", matrix_to_py(py, &fit.stiffness.matrix))?;
    out.set_item("stderr", matrix_to_py(py, &fit.stderr))?;
    out.set_item("residual_rms", vector_to_py(py, &fit.residual_rms))?;
    out.set_item("excitation", vector_to_py(py, fit.excitation.as_slice()))?;
    out.set_item(
        "point",
        vector_to_py(py, fit.stiffness.point.coords.as_slice()),
    )?;
    out.set_item("constrained", fit.constrained)?;
    out.set_item("iterations", fit.iterations)?;
    match &fit.warning {
        Some(FitWarning::WeakExcitation { rank, directions }) => {
            out.set_item("warning", "weak_excitation")?;
            out.set_item("rank", *rank)?;
            let dirs = nalgebra::DMatrix::from_fn(directions.len(), 6, |i, j| directions[i][j]);
            out.set_item("directions", matrix_to_py(py, &dirs))?;
        }
        _ => {
            out.set_item("warning", py.None())?;
            out.set_item("rank", 6)?;
            out.set_item(
                "directions",
                matrix_to_py(py, &nalgebra::DMatrix::<f64>::zeros(0, 6)),
            )?;
        }
    }
    Ok(out)
}

/// Identify the joint stiffnesses of `chain` from measurements at postures `q` `(m, n)`: wrenches `w`
/// `(m, 6)` `[f; m]` (base axes, about the undeformed tool point) and tool deflections `d` `(m, 6)`
/// `[δp; δθ]`. Returns a dict: `k`, `stderr` `(n,)`, `residual_rms` `(2,)` `[m, rad]`, `cond`, `weights`
/// `(m,)`, `iterations`.
#[pyfunction]
#[pyo3(signature = (chain, q, w, d, tool_point=None, loaded=false, robust=false, *,
    huber_threshold=None, max_iterations=100))]
#[allow(clippy::too_many_arguments)]
pub fn identify_joint_stiffness_native<'py>(
    py: Python<'py>,
    chain: PyRef<'py, PySerialChain>,
    q: &Bound<'py, PyAny>,
    w: &Bound<'py, PyAny>,
    d: &Bound<'py, PyAny>,
    tool_point: Option<&Bound<'py, PyAny>>,
    loaded: bool,
    robust: bool,
    huber_threshold: Option<f64>,
    max_iterations: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let n = chain.chain.dof();
    let q = dmatrix(q, "Q", None, Some(n))?;
    let w = dmatrix(w, "W", None, Some(6))?;
    let d = dmatrix(d, "D", None, Some(6))?;
    let tool = tool_point.map_or(Ok(Point3::origin()), |p| point3(p, "tool_point"))?;
    let defaults = JointFitOptions::default();
    let options = JointFitOptions {
        tool_point: tool,
        loaded,
        robust,
        huber_threshold: huber_threshold.unwrap_or(defaults.huber_threshold),
        max_iterations,
    };
    let arm = chain.chain.clone();
    let fit = run(py, || identify_joint_stiffness(&arm, &q, &w, &d, &options))?;
    let out = PyDict::new(py);
    out.set_item("k", vector_to_py(py, fit.k.as_slice()))?;
    out.set_item("stderr", vector_to_py(py, fit.stderr.as_slice()))?;
    out.set_item("residual_rms", vector_to_py(py, &fit.residual_rms))?;
    out.set_item("cond", fit.cond)?;
    out.set_item("weights", vector_to_py(py, fit.weights.as_slice()))?;
    out.set_item("iterations", fit.iterations)?;
    Ok(out)
}

/// Greedy D-optimal choice of `count` postures among `candidates` `(N, n)`. `loads` `(L, 6)` (default unit
/// forces along x, y, z), `tool_point` `(3,)`, `angular_weight` m/rad, `k` `(n,)` nominal stiffnesses. Returns a dict: `indices` (list of
/// int), `log_det` `(count,)`, `information` `(n, n)`.
#[pyfunction]
#[pyo3(signature = (chain, candidates, count, loads=None, tool_point=None, angular_weight=1.0, k=None))]
#[allow(clippy::too_many_arguments)]
pub fn identify_design_postures<'py>(
    py: Python<'py>,
    chain: PyRef<'py, PySerialChain>,
    candidates: &Bound<'py, PyAny>,
    count: usize,
    loads: Option<&Bound<'py, PyAny>>,
    tool_point: Option<&Bound<'py, PyAny>>,
    angular_weight: f64,
    k: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let n = chain.chain.dof();
    let cands = dmatrix(candidates, "candidates", None, Some(n))?;
    let nominal_k = k.map(|k| vector(k, "k", Some(n))).transpose()?;
    let mut options = DesignOptions {
        angular_weight,
        nominal_k,
        ..Default::default()
    };
    if let Some(t) = tool_point {
        options.tool_point = point3(t, "tool_point")?;
    }
    if let Some(l) = loads {
        let m = dmatrix(l, "loads", None, Some(6))?;
        options.loads = m
            .row_iter()
            .map(|r| nalgebra::Vector6::from_iterator(r.iter().copied()))
            .collect();
    }
    let arm = chain.chain.clone();
    let design = run(py, || design_postures(&arm, &cands, count, &options))?;
    let out = PyDict::new(py);
    out.set_item("indices", PyList::new(py, design.indices.iter().copied())?)?;
    out.set_item("log_det", vector_to_py(py, &design.log_det))?;
    out.set_item("information", matrix_to_py(py, &design.information))?;
    Ok(out)
}

/// Register the functions of this module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(identify_fit_stiffness, m)?)?;
    m.add_function(wrap_pyfunction!(identify_joint_stiffness_native, m)?)?;
    m.add_function(wrap_pyfunction!(identify_design_postures, m)?)?;
    Ok(())
}
