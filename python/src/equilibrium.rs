//! Bindings of `isocomp::equilibrium`: the quasi-static nonlinear equilibrium `k (q − q_e) = J(q)ᵀ w` of an
//! arm with joint springs under a dead tip load (Verotti et al. 2016 §11.2). Used by `kinestat.sim`.
use crate::convert::{dmatrix, point3, vector, vector3, vector_to_py};
use crate::errors::{core_dimension_mismatch, core_non_finite, raise, screw_error, ErrorClass};
use crate::screw::PySerialChain;
use isocomp::equilibrium::{linear_response, solve, EquilibriumError, EquilibriumParams};
use nalgebra::Point3;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use screw_core::Wrench;

/// `EquilibriumError` → the matching `kinestat.errors` class, fields as attributes.
pub(crate) fn equilibrium_error(e: EquilibriumError) -> PyErr {
    let msg = e.to_string();
    match e {
        EquilibriumError::DimensionMismatch {
            what,
            expected,
            found,
        } => core_dimension_mismatch(msg, what, expected, found),
        EquilibriumError::NonFinite { what } => core_non_finite(msg, what),
        EquilibriumError::InvalidParameter { what, reason } => raise(
            ErrorClass::InvalidInput,
            "InvalidParameter",
            msg,
            &[("what", what.into()), ("reason", reason.into())],
        ),
        EquilibriumError::SingularTangent { iteration, cond } => raise(
            ErrorClass::SingularMatrix,
            "SingularTangent",
            msg,
            &[("iteration", iteration.into()), ("cond", cond.into())],
        ),
        EquilibriumError::NoConvergence {
            iterations,
            residual,
            tolerance,
        } => raise(
            ErrorClass::Convergence,
            "NoConvergence",
            msg,
            &[
                ("iterations", iterations.into()),
                ("residual", residual.into()),
                ("tolerance", tolerance.into()),
            ],
        ),
        EquilibriumError::Chain(e) => screw_error(e),
        // Non-exhaustive: a later variant still reaches Python as a KinestatError.
        _ => raise(ErrorClass::Kinestat, "EquilibriumError", msg, &[]),
    }
}

struct Inputs {
    q_e: Vec<f64>,
    k: nalgebra::DMatrix<f64>,
    wrench: Wrench,
    params: EquilibriumParams,
}

#[allow(clippy::too_many_arguments)]
fn inputs(
    chain: &PySerialChain,
    q_e: &Bound<'_, PyAny>,
    k: &Bound<'_, PyAny>,
    force: &Bound<'_, PyAny>,
    moment: &Bound<'_, PyAny>,
    tool_point: Option<&Bound<'_, PyAny>>,
    abs_tolerance: f64,
    rel_tolerance: f64,
    max_iterations: usize,
    load_steps: usize,
) -> PyResult<Inputs> {
    let n = chain.chain.dof();
    let q_e = vector(q_e, "q_e", Some(n))?;
    let k = dmatrix(k, "k", Some(n), Some(n))?;
    let f = vector3(force, "force")?;
    let m = vector3(moment, "moment")?;
    let tool = tool_point.map_or(Ok(Point3::origin()), |p| point3(p, "tool_point"))?;
    // The load is referred to the undeformed tool point, where the Rust solver applies it.
    let p_e = chain.chain.base_from_tip(&q_e).map_err(screw_error)? * tool;
    Ok(Inputs {
        q_e,
        k,
        wrench: Wrench::new(f, m, p_e),
        params: EquilibriumParams {
            tool_point: tool,
            abs_tolerance,
            rel_tolerance,
            max_iterations,
            load_steps,
        },
    })
}

/// Quasi-static equilibrium of `chain` with joint stiffness `k` `(n, n)` (e.g. `k_p + k_c`, any, not
/// necessarily symmetric) about `q_e`, under a dead load: `force` `(3,)` applied at the tool point (which
/// moves with the tool) and a constant couple `moment` `(3,)`, base axes. `tool_point` is in tip-frame
/// coordinates (default the tip origin). Solves `k (q − q_e) = J(q)ᵀ w` by Newton with the exact tangent.
///
/// Returns a dict: `q` `(n,)`, `displacement` `(3,)` = `P(q) − P(q_e)`, `rotation` `(3,)` = rotation vector
/// of `R(q) R(q_e)ᵀ`, `reference_point`, `tool_point` `(3,)`, `iterations`, `residual`.
/// Raises `ConvergenceError`, `SingularMatrixError`, `DimensionError`, `NonFiniteError`.
#[pyfunction]
#[pyo3(signature = (chain, q_e, k, force, moment, tool_point=None, *, abs_tolerance=1e-12,
    rel_tolerance=1e-10, max_iterations=50, load_steps=1))]
#[allow(clippy::too_many_arguments)]
pub fn equilibrium_solve<'py>(
    py: Python<'py>,
    chain: PyRef<'py, PySerialChain>,
    q_e: &Bound<'py, PyAny>,
    k: &Bound<'py, PyAny>,
    force: &Bound<'py, PyAny>,
    moment: &Bound<'py, PyAny>,
    tool_point: Option<&Bound<'py, PyAny>>,
    abs_tolerance: f64,
    rel_tolerance: f64,
    max_iterations: usize,
    load_steps: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let inp = inputs(
        &chain,
        q_e,
        k,
        force,
        moment,
        tool_point,
        abs_tolerance,
        rel_tolerance,
        max_iterations,
        load_steps,
    )?;
    let eq = solve(&chain.chain, &inp.q_e, &inp.k, &inp.wrench, &inp.params)
        .map_err(equilibrium_error)?;
    let out = PyDict::new(py);
    out.set_item("q", vector_to_py(py, &eq.q))?;
    out.set_item("displacement", vector_to_py(py, eq.displacement.as_slice()))?;
    out.set_item("rotation", vector_to_py(py, eq.rotation.as_slice()))?;
    out.set_item(
        "reference_point",
        vector_to_py(py, eq.reference_point.coords.as_slice()),
    )?;
    out.set_item(
        "tool_point",
        vector_to_py(py, eq.tool_point.coords.as_slice()),
    )?;
    out.set_item("iterations", eq.iterations)?;
    out.set_item("residual", eq.residual)?;
    Ok(out)
}

/// The linear prediction `t = C w` `(6,)` = `[δp; δθ]` of the same load (`C = J k⁻¹ Jᵀ` at `q_e`, referred to
/// the undeformed tool point). Raises `SingularMatrixError` for a singular `k`.
#[pyfunction]
#[pyo3(signature = (chain, q_e, k, force, moment, tool_point=None))]
pub fn equilibrium_linear_response<'py>(
    py: Python<'py>,
    chain: PyRef<'py, PySerialChain>,
    q_e: &Bound<'py, PyAny>,
    k: &Bound<'py, PyAny>,
    force: &Bound<'py, PyAny>,
    moment: &Bound<'py, PyAny>,
    tool_point: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
    let d = EquilibriumParams::default();
    let inp = inputs(
        &chain,
        q_e,
        k,
        force,
        moment,
        tool_point,
        d.abs_tolerance,
        d.rel_tolerance,
        d.max_iterations,
        d.load_steps,
    )?;
    let t = linear_response(&chain.chain, &inp.q_e, &inp.k, &inp.wrench, &inp.params)
        .map_err(equilibrium_error)?;
    Ok(vector_to_py(py, t.to_vector().as_slice()))
}

/// Add the equilibrium functions to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(equilibrium_solve, m)?)?;
    m.add_function(wrap_pyfunction!(equilibrium_linear_response, m)?)?;
    Ok(())
}
