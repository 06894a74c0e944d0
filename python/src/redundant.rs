//! Redundant (7-DoF) arms for `kinestat`: the synthesis with a chosen self-motion stiffness
//! (`isocomp::synthesis::SynthesisParams::nullspace_stiffness`), the front door
//! `isocomp::synthesis::Synthesizer` for 7 joints (its fixed-size engine) and its batch (rayon, GIL released)
//! as the private `_Synthesizer7` until `ks.Synthesizer` serves every joint count, the null-space basis and the
//! self-motion drift under a tool wrench.
use crate::convert::{dmatrix, matrix_to_py, rows, vector, vector_to_py};
use crate::errors::{catch_panic, internal, invalid_input, OrRaise};
use crate::isocomp::{synthesis_dict, Request};
use crate::screw::PySerialChain;
use isocomp::synthesis::{
    null_basis, self_motion_drift, self_motion_stiffness, BatchOutputs, BatchStatus,
    NullspaceStiffness, Synthesis, Synthesizer,
};
use nalgebra::{DVector, Matrix6xX};
use numpy::ndarray::{Array1, Array3};
use numpy::{PyArray1, PyArray3};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// `nullspace_stiffness`: a positive float (`k_n I`) or an `(n−6, n−6)` symmetric positive definite array.
fn nullspace_arg(obj: &Bound<'_, PyAny>) -> PyResult<NullspaceStiffness> {
    if let Ok(x) = obj.extract::<f64>() {
        return Ok(NullspaceStiffness::Scalar(x));
    }
    Ok(NullspaceStiffness::Matrix(dmatrix(
        obj,
        "nullspace_stiffness",
        None,
        None,
    )?))
}

/// `synthesize` with the self-motion stiffness `N^T k N` of a redundant arm set to `nullspace_stiffness`
/// (same arguments and result dict as `_synthesize`; the report's `self_motion_stiffness` is the result).
#[pyfunction]
#[pyo3(signature = (arm, q, kp, cd, cr, nullspace_stiffness, kind="local", arrangement="parallel",
                    wrench=None, twist_axis_offset=None, wrench_point=None, tool_point=None, max_cond=1e4,
                    project_offset=false))]
#[allow(clippy::too_many_arguments)]
pub fn _synthesize_nullspace<'py>(
    py: Python<'py>,
    arm: &Bound<'py, PySerialChain>,
    q: &Bound<'py, PyAny>,
    kp: &Bound<'py, PyAny>,
    cd: f64,
    cr: f64,
    nullspace_stiffness: &Bound<'py, PyAny>,
    kind: &str,
    arrangement: &str,
    wrench: Option<&Bound<'py, PyAny>>,
    twist_axis_offset: Option<&Bound<'py, PyAny>>,
    wrench_point: Option<&Bound<'py, PyAny>>,
    tool_point: Option<&Bound<'py, PyAny>>,
    max_cond: f64,
    project_offset: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let chain = &arm.get().chain;
    let q = vector(q, "q", Some(chain.dof()))?;
    let kn = nullspace_arg(nullspace_stiffness)?;
    let mut req = Request::parse(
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
    req.params.nullspace_stiffness = Some(kn);
    let full = py
        .detach(|| catch_panic(|| req.run_full(chain, &q)))
        .map_err(internal)?
        .or_raise()?;
    synthesis_dict(py, &full)
}

/// The front door `isocomp::synthesis::Synthesizer` for a 7-DoF arm (its fixed-size 7-joint engine): inputs
/// validated once, then `synthesize(q)` per posture or `synthesize_batch(Q)` over `(N, 7)` postures.
#[pyclass(frozen, name = "_Synthesizer7", module = "kinestat._native")]
pub struct PySynthesizer7 {
    inner: Synthesizer,
    text: String,
}

fn synthesis7_dict<'py>(py: Python<'py>, s: &Synthesis) -> PyResult<Bound<'py, PyDict>> {
    let r = s.realise().or_raise()?;
    let smf = self_motion_stiffness(&null_basis(&s.j), &r.total_joint)[(0, 0)];
    let d = PyDict::new(py);
    d.set_item("J", matrix_to_py(py, &s.j))?;
    d.set_item("point", vector_to_py(py, s.point.coords.as_slice()))?;
    d.set_item("Cp", matrix_to_py(py, &s.c_p.matrix))?;
    d.set_item("Kp", matrix_to_py(py, &s.k_p.matrix))?;
    d.set_item("Kc", matrix_to_py(py, &s.k_c.matrix))?;
    d.set_item("Cc", s.c_c.as_ref().map(|c| matrix_to_py(py, &c.matrix)))?;
    d.set_item("kc", matrix_to_py(py, &s.kc_joint))?;
    d.set_item("cc", r.cc_joint.as_ref().map(|c| matrix_to_py(py, c)))?;
    d.set_item("self_motion_stiffness", smf)?;
    d.set_item("cond", s.cond)?;
    Ok(d)
}

fn array3<'py>(
    py: Python<'py>,
    data: Vec<f64>,
    shape: (usize, usize, usize),
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    let a = Array3::from_shape_vec(shape, data)
        .map_err(|e| internal(format!("batch array shape: {e}")))?;
    Ok(PyArray3::from_owned_array(py, a))
}

#[pymethods]
impl PySynthesizer7 {
    #[new]
    #[pyo3(signature = (arm, kp, cd, cr, kind="local", arrangement="parallel", wrench=None,
                        twist_axis_offset=None, wrench_point=None, tool_point=None, max_cond=1e4,
                        project_offset=false, nullspace_stiffness=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        arm: &Bound<'_, PySerialChain>,
        kp: &Bound<'_, PyAny>,
        cd: f64,
        cr: f64,
        kind: &str,
        arrangement: &str,
        wrench: Option<&Bound<'_, PyAny>>,
        twist_axis_offset: Option<&Bound<'_, PyAny>>,
        wrench_point: Option<&Bound<'_, PyAny>>,
        tool_point: Option<&Bound<'_, PyAny>>,
        max_cond: f64,
        project_offset: bool,
        nullspace_stiffness: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let chain = &arm.get().chain;
        if chain.dof() != 7 {
            return Err(crate::errors::dimension(
                "arm joints",
                &[Some(7)],
                &[chain.dof()],
            ));
        }
        if wrench.is_some() && wrench_point.is_none() {
            return Err(invalid_input(
                "wrench_point",
                "_Synthesizer7 is built once for every posture: give the task wrench's point wrench_point \
                 (base coordinates)",
            ));
        }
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
        let kn = nullspace_stiffness.map(nullspace_arg).transpose()?;
        // With wrench_point given, the target does not depend on the posture.
        let target = req.target(chain, &[0.0; 7]).or_raise()?;
        let params = isocomp::synthesis::SynthesisParams {
            nullspace_stiffness: kn.clone(),
            ..req.params.clone()
        };
        let inner =
            Synthesizer::new(chain, &req.kp, &target, req.arrangement, &params).or_raise()?;
        let text = format!(
            "_Synthesizer7(kind={kind:?}, arrangement={arrangement:?}, cd={cd}, cr={cr}, nullspace_stiffness={})",
            match &kn {
                None => "None".to_string(),
                Some(NullspaceStiffness::Scalar(x)) => format!("{x}"),
                Some(NullspaceStiffness::Matrix(m)) => format!("{}", m[(0, 0)]),
            }
        );
        Ok(Self { inner, text })
    }

    /// Synthesise at posture `q` (7,): a dict `J (6,7), point, Cp, Kp, Kc, Cc (serial) (6,6), kc (7,7),
    /// cc (serial) (7,7), self_motion_stiffness, cond`.
    fn synthesize<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let q = vector(q, "q", Some(7))?;
        let s = py
            .detach(|| catch_panic(|| self.inner.synthesize(&q)))
            .map_err(internal)?
            .or_raise()?;
        synthesis7_dict(py, &s)
    }

    /// Synthesise over `Q` (N, 7) on every core with the GIL released: a dict `J (N,6,7)`, `Cp, Kp, Kc
    /// (N,6,6)`, `kc (N,7,7)`, `cond (N,)`, `ok (N,)` and `errors` (a list, `None` where `ok`; refused rows
    /// are NaN).
    fn synthesize_batch<'py>(
        &self,
        py: Python<'py>,
        qs: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (count, flat) = rows(qs, "Q", 7)?;
        let mut j = vec![0.0; 42 * count];
        let mut cp = vec![0.0; 36 * count];
        let mut kp = vec![0.0; 36 * count];
        let mut kc = vec![0.0; 36 * count];
        let mut kcj = vec![0.0; 49 * count];
        let (mut ok, mut cond) = (vec![false; count], vec![0.0; count]);
        let refusals = py
            .detach(|| {
                catch_panic(|| {
                    self.inner.synthesize_batch_into(
                        &flat,
                        BatchOutputs {
                            jacobian: &mut j,
                            c_p: &mut cp,
                            k_p: &mut kp,
                            k_c: &mut kc,
                            kc_joint: &mut kcj,
                        },
                        BatchStatus {
                            ok: &mut ok,
                            cond: &mut cond,
                        },
                    )
                })
            })
            .map_err(internal)?
            .or_raise()?;
        let d = PyDict::new(py);
        d.set_item("J", array3(py, j, (count, 6, 7))?)?;
        d.set_item("Cp", array3(py, cp, (count, 6, 6))?)?;
        d.set_item("Kp", array3(py, kp, (count, 6, 6))?)?;
        d.set_item("Kc", array3(py, kc, (count, 6, 6))?)?;
        d.set_item("kc", array3(py, kcj, (count, 7, 7))?)?;
        d.set_item("cond", PyArray1::from_owned_array(py, Array1::from(cond)))?;
        d.set_item("ok", PyArray1::from_owned_array(py, Array1::from(ok)))?;
        let mut messages: Vec<Option<String>> = vec![None; count];
        for (i, e) in &refusals {
            messages[*i] = Some(e.to_string());
        }
        let errors = PyList::empty(py);
        for m in messages {
            errors.append(m)?;
        }
        d.set_item("errors", errors)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        self.text.clone()
    }
}

/// An orthonormal basis `(n, n−6)` of the null space of a rank-6 Jacobian `(6, n)`.
#[pyfunction]
pub fn _null_basis<'py>(
    py: Python<'py>,
    j: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    let j = dmatrix(j, "J", Some(6), None)?;
    if j.ncols() < 6 {
        return Err(crate::errors::dimension(
            "J columns (n >= 6)",
            &[Some(6)],
            &[j.ncols()],
        ));
    }
    let j: Matrix6xX<f64> = j.fixed_rows::<6>(0).into_owned();
    Ok(matrix_to_py(py, &null_basis(&j)))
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
    let j = dmatrix(j, "J", Some(6), None)?;
    let n = j.ncols();
    let j: Matrix6xX<f64> = j.fixed_rows::<6>(0).into_owned();
    let basis = dmatrix(basis, "basis", Some(n), None)?;
    let k = dmatrix(k, "k", Some(n), Some(n))?;
    let w = DVector::from_vec(vector(w, "w", Some(6))?);
    let d = self_motion_drift(&j, &basis, &k, &w).or_raise()?;
    Ok(vector_to_py(py, d.as_slice()))
}

/// Register the redundant-arm classes and functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySynthesizer7>()?;
    m.add_function(wrap_pyfunction!(_synthesize_nullspace, m)?)?;
    m.add_function(wrap_pyfunction!(_null_basis, m)?)?;
    m.add_function(wrap_pyfunction!(_self_motion_drift, m)?)?;
    Ok(())
}
