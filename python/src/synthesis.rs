//! The synthesis front door: `synthesize`, `synthesize_batch`, `Synthesizer` and their frozen result classes
//! `SynthesisResult` and `BatchResult` (Verotti et al. 2016 §9–10).
//!
//! Every posture runs `isocomp::synthesis` (the fixed-size kernels for 6 joints, the fixed-size 7-joint engine
//! for 7, the n-joint route otherwise: the Rust type picks). A result holds the Rust `Synthesis`; the realised compliance, the total joint stiffness
//! and the report are `Synthesis::realise` / `Synthesis::report` on first access, cached. Matrices cross to
//! Python as read-only numpy arrays made on first access (a result that is never read costs no array).

use crate::convert::{dmatrix, point3, py_format, vector, vector3, vector6, with_rows};
use crate::errors::{catch_panic, dimension, internal, invalid_input, OrRaise};
use crate::isocomp::{isotropy_error, joint_stiffness, parse_arrangement, parse_kind, report_dict};
use crate::screw::PySerialChain;
use isocomp::classify::ClassifyParams;
use isocomp::mapping::JointStiffness;
use isocomp::synthesis::{
    null_basis, resolve_target, self_motion_stiffness, synthesize as synthesize_rs,
    synthesize_from_jacobian, Arrangement, BatchOutputs, BatchStatus, IsotropyKind,
    NullspaceStiffness, Realisation, Report, Synthesis, SynthesisParams, Synthesizer, Target,
};
use isocomp::IsotropyError;
use nalgebra::{DMatrix, Matrix6xX, Point3, Vector3, Vector6};
use numpy::ndarray::{Array1, ArrayView2, ShapeBuilder};
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyAttributeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};
use rayon::prelude::*;
use screw_core::Wrench;
use std::sync::{Arc, OnceLock};

// ------------------------------------------------------------------------------------------------ the request

/// Everything a synthesis needs except the posture. The task wrench of the screw kinds is referred to
/// `wrench_point` (base coordinates) or, when that is not given, to the tool point `P` of each posture.
pub(crate) struct Spec {
    arm: Py<PySerialChain>,
    pub(crate) kp: JointStiffness,
    pub(crate) kind: IsotropyKind,
    pub(crate) arrangement: Arrangement,
    c_d: f64,
    c_r: f64,
    wrench: Option<Vector6<f64>>,
    wrench_point: Option<Point3<f64>>,
    twist_axis_offset: Vector3<f64>,
    pub(crate) tool_point: Point3<f64>,
    pub(crate) params: SynthesisParams,
}

impl Spec {
    /// The arguments of `synthesize` (all but the posture), converted and checked.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn parse(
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
    ) -> PyResult<Self> {
        let kind = parse_kind(kind)?;
        let arrangement = parse_arrangement(arrangement)?;
        let kp = joint_stiffness(kp, arm.get().chain.dof())?;
        let wrench = wrench.map(|w| vector6(w, "wrench")).transpose()?;
        let wrench_point = wrench_point
            .map(|p| point3(p, "wrench_point"))
            .transpose()?;
        let twist_axis_offset = twist_axis_offset
            .map(|r| vector3(r, "twist_axis_offset"))
            .transpose()?
            .unwrap_or_else(Vector3::zeros);
        let tool_point = tool_point
            .map(|p| point3(p, "tool_point"))
            .transpose()?
            .unwrap_or_else(Point3::origin);
        if !max_cond.is_finite() || max_cond <= 0.0 {
            return Err(invalid_input(
                "max_cond",
                format!("max_cond must be a positive finite number, got {max_cond}"),
            ));
        }
        let params = SynthesisParams {
            max_cond,
            project_offset,
            ..SynthesisParams::default()
        };
        Ok(Self {
            arm: arm.clone().unbind(),
            kp,
            kind,
            arrangement,
            c_d: cd,
            c_r: cr,
            wrench,
            wrench_point,
            twist_axis_offset,
            tool_point,
            params,
        })
    }

    pub(crate) fn chain(&self) -> &screw_core::SerialChain {
        &self.arm.get().chain
    }

    /// Whether `other` is the same request: the same arm object (a frozen chain) and bit-identical numbers.
    fn same_request(&self, other: &Spec) -> bool {
        let bits = |a: &[f64], b: &[f64]| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
        };
        let same_kp = match (&self.kp, &other.kp) {
            (JointStiffness::Diagonal(a), JointStiffness::Diagonal(b)) => {
                bits(a.as_slice(), b.as_slice())
            }
            (JointStiffness::Full(a), JointStiffness::Full(b)) => bits(a.as_slice(), b.as_slice()),
            _ => false,
        };
        let opt = |a: Option<&[f64]>, b: Option<&[f64]>| match (a, b) {
            (Some(a), Some(b)) => bits(a, b),
            (None, None) => true,
            _ => false,
        };
        self.arm.as_ptr() == other.arm.as_ptr()
            && same_kp
            && self.kind == other.kind
            && self.arrangement == other.arrangement
            && bits(&[self.c_d, self.c_r], &[other.c_d, other.c_r])
            && opt(
                self.wrench.as_ref().map(|w| w.as_slice()),
                other.wrench.as_ref().map(|w| w.as_slice()),
            )
            && opt(
                self.wrench_point.as_ref().map(|p| p.coords.as_slice()),
                other.wrench_point.as_ref().map(|p| p.coords.as_slice()),
            )
            && bits(
                self.twist_axis_offset.as_slice(),
                other.twist_axis_offset.as_slice(),
            )
            && bits(
                self.tool_point.coords.as_slice(),
                other.tool_point.coords.as_slice(),
            )
            && self.params == other.params
    }

    fn dof(&self) -> usize {
        self.chain().dof()
    }

    /// The target with the task wrench referred to `p` when it was given at the tool point.
    pub(crate) fn target_at(&self, p: Point3<f64>) -> Target {
        Target {
            kind: self.kind,
            c_d: self.c_d,
            c_r: self.c_r,
            wrench: self
                .wrench
                .map(|v| Wrench::from_vector(&v, self.wrench_point.unwrap_or(p))),
            twist_axis_offset: self.twist_axis_offset,
            tool_point: self.tool_point,
        }
    }

    /// Whether the target moves with the posture: a screw kind's wrench given at the tool point.
    fn moving_target(&self) -> bool {
        self.kind.needs_wrench() && self.wrench.is_some() && self.wrench_point.is_none()
    }

    /// The target at posture `q`: the task wrench at the tool point `P` there when it was given at the tool point.
    pub(crate) fn target(&self, q: &[f64]) -> Result<Target, IsotropyError> {
        let p = if self.moving_target() {
            self.chain().base_from_tip(q)? * self.tool_point
        } else {
            Point3::origin()
        };
        Ok(self.target_at(p))
    }

    /// The synthesizer of a target that does not move with the posture, validated once (`None` for a moving
    /// one, after the checks that do not depend on `P`: `k_p`, the thresholds, the tool point and the wrench
    /// itself, whose pitch and axis relative to `P` do not depend on where `P` is when it is given at `P`).
    fn synthesizer(&self) -> Result<Option<Synthesizer>, IsotropyError> {
        let target = self.target_at(Point3::origin());
        let s = Synthesizer::new(
            self.chain(),
            &self.kp,
            &target,
            self.arrangement,
            &self.params,
        )?;
        if self.moving_target() {
            resolve_target(&target, Point3::origin(), &self.params)?;
            return Ok(None);
        }
        Ok(Some(s))
    }

    /// One posture, by `fixed` (this spec's synthesizer) when the target does not move. A moving target is
    /// resolved at this posture's `P`: `isocomp`'s target holds a wrench at a fixed base point, so each posture
    /// builds its own (one FK pass: `J` and `P` together, then the synthesis from that `J`; no copy of the arm).
    fn run(&self, fixed: Option<&Synthesizer>, q: &[f64]) -> Result<Synthesis, IsotropyError> {
        let chain = self.chain();
        if self.moving_target() {
            let mut j = Matrix6xX::zeros(chain.dof());
            let tip = chain.jacobian_into(q, &self.tool_point, &mut j)?;
            let p = tip * self.tool_point;
            return synthesize_from_jacobian(
                j,
                p,
                &self.kp,
                &self.target_at(p),
                self.arrangement,
                &self.params,
            );
        }
        match fixed {
            Some(s) => s.synthesize(q),
            None => synthesize_rs(
                chain,
                q,
                &self.kp,
                &self.target_at(Point3::origin()),
                self.arrangement,
                &self.params,
            ),
        }
    }

    /// The positional and keyword arguments of `synthesize` that rebuild this request at `q` (for pickling).
    fn arguments<'py>(
        &self,
        py: Python<'py>,
        q: &[f64],
    ) -> PyResult<(Bound<'py, PyTuple>, Bound<'py, PyDict>)> {
        let vec = |v: &[f64]| PyArray1::from_owned_array(py, Array1::from(v.to_vec())).into_any();
        let kp = match &self.kp {
            JointStiffness::Diagonal(d) => vec(d.as_slice()),
            other => {
                let m = other.to_matrix();
                matrix_py(py, m.as_slice(), m.nrows(), m.ncols()).into_any()
            }
        };
        let args = PyTuple::new(
            py,
            [
                self.arm.clone_ref(py).into_bound(py).into_any(),
                vec(q),
                kp,
                self.c_d.into_pyobject(py)?.into_any(),
                self.c_r.into_pyobject(py)?.into_any(),
                self.kind.name().into_pyobject(py)?.into_any(),
                self.arrangement.name().into_pyobject(py)?.into_any(),
                match &self.wrench {
                    Some(w) => vec(w.as_slice()),
                    None => py.None().into_bound(py),
                },
                vec(self.twist_axis_offset.as_slice()),
            ],
        )?;
        let kwargs = PyDict::new(py);
        kwargs.set_item(
            "wrench_point",
            self.wrench_point.map(|p| vec(p.coords.as_slice())),
        )?;
        kwargs.set_item("tool_point", vec(self.tool_point.coords.as_slice()))?;
        kwargs.set_item("max_cond", self.params.max_cond)?;
        kwargs.set_item("project_offset", self.params.project_offset)?;
        match &self.params.nullspace_stiffness {
            Some(NullspaceStiffness::Scalar(k)) => kwargs.set_item("nullspace_stiffness", *k)?,
            Some(NullspaceStiffness::Matrix(m)) => kwargs.set_item(
                "nullspace_stiffness",
                matrix_py(py, m.as_slice(), m.nrows(), m.ncols()),
            )?,
            None => {}
        }
        Ok((args, kwargs))
    }
}

/// `nullspace_stiffness=`: a float `k_n` (`K_n = k_n I`) or an `(n−6, n−6)` symmetric positive definite array
/// (validated by the synthesis: a 6-joint arm, a size, sign or definiteness that does not fit are refused).
fn nullspace_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<NullspaceStiffness>> {
    let Some(obj) = obj else { return Ok(None) };
    if let Ok(x) = obj.extract::<f64>() {
        return Ok(Some(NullspaceStiffness::Scalar(x)));
    }
    Ok(Some(NullspaceStiffness::Matrix(dmatrix(
        obj,
        "nullspace_stiffness",
        None,
        None,
    )?)))
}

/// `(column-major entries, rows, columns)` of batch output `k` (`J, Cp, Kp, Kc, kc`) of a synthesis.
fn output(s: &Synthesis, k: usize) -> (&[f64], usize, usize) {
    match k {
        0 => (s.j.as_slice(), 6, s.j.ncols()),
        1 => (s.c_p.matrix.as_slice(), 6, 6),
        2 => (s.k_p.matrix.as_slice(), 6, 6),
        3 => (s.k_c.matrix.as_slice(), 6, 6),
        _ => (
            s.kc_joint.as_slice(),
            s.kc_joint.nrows(),
            s.kc_joint.ncols(),
        ),
    }
}

/// Copy column-major `(rows, cols)` entries into a row-major slot.
fn put_row_major(slot: &mut [f64], (m, rows, cols): (&[f64], usize, usize)) {
    for i in 0..rows {
        for j in 0..cols {
            slot[i * cols + j] = m[j * rows + i];
        }
    }
}

/// A new C-order numpy array from column-major entries.
fn matrix_py<'py>(
    py: Python<'py>,
    m: &[f64],
    rows: usize,
    cols: usize,
) -> Bound<'py, PyArray2<f64>> {
    match ArrayView2::from_shape((rows, cols).f(), m) {
        Ok(view) => PyArray2::from_array(py, &view),
        // The shapes come from the matrices themselves: unreachable, but no panic crosses the boundary.
        Err(_) => PyArray2::zeros(py, (rows, cols), false),
    }
}

/// Clear the `WRITEABLE` flag of an array this module just made (no view of it exists yet). The flag directly:
/// `readwrite().make_nonwriteable()` goes through numpy's borrow tracking, which costs more than making the array.
fn freeze<T: numpy::Element, D: numpy::ndarray::Dimension>(a: &Bound<'_, numpy::PyArray<T, D>>) {
    // SAFETY: the GIL is held (a `Bound`), the pointer is a live array; clearing the flag only forbids writes.
    unsafe {
        (*numpy::npyffi::objects::_PyArray_GET_ITEM_DATA(a.as_array_ptr())).flags &=
            !numpy::npyffi::NPY_ARRAY_WRITEABLE;
    }
}

/// `matrix_py`, read-only (a result's arrays are shared by every access).
fn frozen_matrix<'py>(py: Python<'py>, m: &[f64], rows: usize, cols: usize) -> Bound<'py, PyAny> {
    let a = matrix_py(py, m, rows, cols);
    freeze(&a);
    a.into_any()
}

// ------------------------------------------------------------------------------------------------ outputs

/// The matrices `outputs=` can name for one posture.
const OUTPUTS: [&str; 7] = ["J", "Cp", "Kp", "Kc", "kc", "C", "K"];
/// The matrices `outputs=` can name for a batch (the engine's own).
const BATCH_OUTPUTS: [&str; 5] = ["J", "Cp", "Kp", "Kc", "kc"];
/// The batch's outputs when `outputs` is not given.
const DEFAULT_BATCH: [bool; 5] = [true, false, true, true, true];

/// Which of `names` a Python sequence of output names selects, read in place (no list or strings built per call).
/// `InvalidInputError` for a string, a non-iterable, or a name not in `names`.
fn wanted_of<const N: usize>(outputs: &Bound<'_, PyAny>, names: &[&str; N]) -> PyResult<[bool; N]> {
    let bad = |detail: String| {
        invalid_input(
            "outputs",
            format!("outputs: expected a sequence of names from {names:?}{detail}"),
        )
    };
    if outputs.cast::<PyString>().is_ok() {
        return Err(bad(", not a string".into()));
    }
    let mut wanted = [false; N];
    for item in outputs.try_iter().map_err(|_| bad(String::new()))? {
        let item = item?;
        let name = item
            .cast::<PyString>()
            .map_err(|_| bad(String::new()))?
            .to_cow()?;
        let i = names
            .iter()
            .position(|n| *n == name)
            .ok_or_else(|| bad(format!(", got {name:?}")))?;
        wanted[i] = true;
    }
    Ok(wanted)
}

/// The names selected by `wanted`, as a tuple.
fn names_tuple<'py, const N: usize>(
    py: Python<'py>,
    names: &[&str; N],
    wanted: &[bool; N],
) -> PyResult<Bound<'py, PyTuple>> {
    let selected: Vec<&str> = names
        .iter()
        .zip(wanted)
        .filter(|(_, w)| **w)
        .map(|(n, _)| *n)
        .collect();
    PyTuple::new(py, selected)
}

// ------------------------------------------------------------------------------------------------ one posture

/// The fields of a `SynthesisResult` made into Python objects on first access (cache slots).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Field {
    J,
    Cp,
    Kp,
    Kc,
    Kcj,
    C,
    K,
    Point,
    Cc,
    KTarget,
    CTarget,
    KpJoint,
    CcJoint,
    Total,
}

const FIELDS: usize = 14;

impl Field {
    /// Its index in [`OUTPUTS`], for the matrices `outputs=` selects.
    fn output_index(self) -> Option<usize> {
        match self {
            Field::J => Some(0),
            Field::Cp => Some(1),
            Field::Kp => Some(2),
            Field::Kc => Some(3),
            Field::Kcj => Some(4),
            Field::C => Some(5),
            Field::K => Some(6),
            _ => None,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Field::J => "J",
            Field::Cp => "Cp",
            Field::Kp => "Kp",
            Field::Kc => "Kc",
            Field::Kcj => "kc",
            Field::C => "C",
            Field::K => "K",
            Field::Point => "point",
            Field::Cc => "Cc",
            Field::KTarget => "K_target",
            Field::CTarget => "C_target",
            Field::KpJoint => "kp",
            Field::CcJoint => "cc",
            Field::Total => "total",
        }
    }

    const ALL: [Field; FIELDS] = [
        Field::J,
        Field::Point,
        Field::Cp,
        Field::Kp,
        Field::Kc,
        Field::Cc,
        Field::K,
        Field::C,
        Field::KTarget,
        Field::CTarget,
        Field::KpJoint,
        Field::Kcj,
        Field::CcJoint,
        Field::Total,
    ];
}

/// The control-stiffness synthesis at one posture (Verotti et al. 2016 §10), immutable: every Cartesian matrix is
/// linear-first `[f; m]` / `[δp; δθ]`, base axes, referred to the tool point `P` (`point`), every array float64
/// and read-only.
///
/// - `J` (6, n) the Jacobian at P; `Cp`, `Kp` the passive compliance `J k_p⁻¹ Jᵀ` and stiffness `C_p⁻¹`;
///   `Kc` the Cartesian control stiffness; `Cc` the serial arrangement's control compliance `C_target − C_p`
///   (`None` for parallel); `kc` (n, n) the joint control stiffness `Jᵀ K_c J` (eq. 70); `K_target`,
///   `C_target` the target at P; `kp` (n, n) the passive joint stiffness;
/// - `cond` the condition number of `J` of the refusal test: for 6 joints the bound `‖J‖_F ‖J⁻¹‖_F`
///   (`cond₂ ≤ cond ≤ 6 cond₂`), for 7 the bound `sqrt(‖C_p‖_F ‖K_p‖_F cond(k_p))`
///   (`cond₂ ≤ cond ≤ √6 cond₂ cond(k_p)`), for other n `cond₂(J)`; each bound is replaced by the exact value
///   where it cannot decide the refusal; `report["jacobian_cond"]` is always `cond₂(J)`;
/// - computed from this synthesis on first access and cached: `C`, `K` the realised compliance and stiffness
///   (from joint space), `cc` (serial joint control compliance), `total` (joint stiffness) and `report` (a new
///   dict on each access: the parallelism checks, eigenvalues, sym/skew split).
///
/// With `outputs=` only the named matrices are built; the others raise `AttributeError`. Pickles (by the
/// arguments that made it).
///
/// >>> import kinestat as ks
/// >>> ex = ks.examples.puma_verotti2016()
/// >>> res = ks.synthesize(ex.arm, ex.q, ex.kp, ex.cd, ex.cr)
/// >>> res.Kc.shape, res.Kc.flags.writeable, round(float(res.kc[5, 5]), 2)
/// ((6, 6), False, 78.24)
/// >>> res.report["all_checks_hold"], res.report["stable"]
/// (True, True)
/// >>> lean = ks.synthesize(ex.arm, ex.q, ex.kp, ex.cd, ex.cr, outputs=("kc",))
/// >>> lean.outputs, bool((lean.kc == res.kc).all())
/// (('kc',), True)
#[pyclass(name = "SynthesisResult", module = "kinestat._native", frozen)]
pub struct PySynthesisResult {
    spec: Arc<Spec>,
    q: Vec<f64>,
    // Boxed, as are the caches below: Python zero-fills a new object and pyo3 then moves the value in, so the
    // object stays a few hundred bytes rather than several kilobytes (both steps were a third of a call).
    synthesis: Box<Synthesis>,
    /// `None`: every output, made on access; else the outputs named (made at the call).
    wanted: Option<[bool; 7]>,
    /// `Synthesis::realise`, on first access.
    realised: OnceLock<Box<Result<Realisation, IsotropyError>>>,
    /// `Synthesis::report`, on first access.
    report: OnceLock<Box<Result<Report, IsotropyError>>>,
    cache: [OnceLock<Py<PyAny>>; FIELDS],
}

/// The value of `cell`, computed by `f` with the GIL released on first access (another thread may compute it
/// meanwhile: the same value, the first one kept); its error as the Python exception.
fn once<'a, T: Send + Sync>(
    py: Python<'_>,
    cell: &'a OnceLock<Box<Result<T, IsotropyError>>>,
    f: impl FnOnce() -> Result<T, IsotropyError> + Send,
) -> PyResult<&'a T> {
    if cell.get().is_none() {
        let computed = py.detach(|| catch_panic(f)).map_err(internal)?;
        let _ = cell.set(Box::new(computed));
    }
    match cell.get().map(|b| &**b) {
        Some(Ok(v)) => Ok(v),
        Some(Err(e)) => Err(isotropy_error(e.clone())),
        None => Err(internal("result cache")),
    }
}

impl PySynthesisResult {
    fn new(
        spec: Arc<Spec>,
        q: Vec<f64>,
        synthesis: Box<Synthesis>,
        wanted: Option<[bool; 7]>,
    ) -> Self {
        Self {
            spec,
            q,
            synthesis,
            wanted,
            realised: OnceLock::new(),
            report: OnceLock::new(),
            cache: std::array::from_fn(|_| OnceLock::new()),
        }
    }

    /// The realisation in joint space (`Synthesis::realise`), computed once.
    fn realised(&self, py: Python<'_>) -> PyResult<&Realisation> {
        let s = &self.synthesis;
        once(py, &self.realised, || s.realise())
    }

    /// The report (`Synthesis::report` with the default tolerances), computed once.
    fn report_of(&self, py: Python<'_>) -> PyResult<&Report> {
        let s = &self.synthesis;
        once(py, &self.report, || s.report(&ClassifyParams::default()))
    }

    /// The Python value of `f`, made once.
    fn field(&self, py: Python<'_>, f: Field) -> PyResult<Py<PyAny>> {
        if let Some(v) = self.cache[f as usize].get() {
            return Ok(v.clone_ref(py));
        }
        if let (Some(w), Some(i)) = (&self.wanted, f.output_index()) {
            if !w[i] {
                return Err(PyAttributeError::new_err(format!(
                    "{:?} was not built: this result has outputs={:?}",
                    f.name(),
                    OUTPUTS
                        .iter()
                        .zip(w)
                        .filter(|(_, w)| **w)
                        .map(|(n, _)| *n)
                        .collect::<Vec<_>>()
                )));
            }
        }
        let value = self.make(py, f)?.unbind();
        let _ = self.cache[f as usize].set(value);
        Ok(self.cache[f as usize]
            .get()
            .ok_or_else(|| internal("field cache"))?
            .clone_ref(py))
    }

    fn make<'py>(&self, py: Python<'py>, f: Field) -> PyResult<Bound<'py, PyAny>> {
        let s = &self.synthesis;
        let m = |(e, r, c): (&[f64], usize, usize)| frozen_matrix(py, e, r, c);
        let dm = |d: &DMatrix<f64>| frozen_matrix(py, d.as_slice(), d.nrows(), d.ncols());
        let m6 = |d: &nalgebra::Matrix6<f64>| frozen_matrix(py, d.as_slice(), 6, 6);
        Ok(match f {
            Field::J => m(output(s, 0)),
            Field::Cp => m(output(s, 1)),
            Field::Kp => m(output(s, 2)),
            Field::Kc => m(output(s, 3)),
            Field::Kcj => m(output(s, 4)),
            Field::Point => {
                let a = PyArray1::from_owned_array(
                    py,
                    Array1::from(s.point.coords.as_slice().to_vec()),
                );
                freeze(&a);
                a.into_any()
            }
            Field::Cc => match &s.c_c {
                Some(c) => m6(&c.matrix),
                None => py.None().into_bound(py),
            },
            Field::KpJoint => dm(&s.kp_joint),
            Field::KTarget => m6(&s.target.stiffness.matrix),
            Field::CTarget => m6(&s.target.compliance.matrix),
            Field::C => m6(&self.realised(py)?.c.matrix),
            Field::K => m6(&self.realised(py)?.k.matrix),
            Field::CcJoint => match &self.realised(py)?.cc_joint {
                Some(c) => dm(c),
                None => py.None().into_bound(py),
            },
            Field::Total => dm(&self.realised(py)?.total_joint),
        })
    }

    fn is_available(&self, f: Field) -> bool {
        match (&self.wanted, f.output_index()) {
            (Some(w), Some(i)) => w[i],
            _ => true,
        }
    }
}

#[pymethods]
impl PySynthesisResult {
    /// `J` (6, n): the Jacobian at the tool point, `[δp_P; δθ] = J δq`.
    #[getter(J)]
    fn j(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.field(py, Field::J)
    }

    /// `point` (3,): the tool point P in base coordinates.
    #[getter]
    fn point(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.field(py, Field::Point)
    }

    /// `Cp` (6, 6): the passive Cartesian compliance `J k_p⁻¹ Jᵀ` (eq. 5).
    #[getter(Cp)]
    fn cp(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.field(py, Field::Cp)
    }

    /// `Kp` (6, 6): the passive Cartesian stiffness `C_p⁻¹ = J⁻ᵀ k_p J⁻¹` (eq. 51).
    #[getter(Kp)]
    fn kp_cartesian(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.field(py, Field::Kp)
    }

    /// `Kc` (6, 6): the Cartesian control stiffness (parallel `K_target − K_p`, serial `C_c⁻¹`).
    #[getter(Kc)]
    fn kc_cartesian(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.field(py, Field::Kc)
    }

    /// `Cc` (6, 6) or `None`: the serial arrangement's Cartesian control compliance `C_target − C_p` (`None`
    /// for parallel, whose control is the stiffness `Kc`).
    #[getter(Cc)]
    fn cc_cartesian(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.field(py, Field::Cc)
    }

    /// `kc` (n, n): the joint control stiffness `Jᵀ K_c J` (eq. 70).
    #[getter]
    fn kc(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.field(py, Field::Kcj)
    }

    /// `C` (6, 6): the compliance the arm shows with `k_c`, realised from joint space (first access computes it).
    #[getter(C)]
    fn c(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.field(py, Field::C)
    }

    /// `K` (6, 6): the resulting Cartesian stiffness `C⁻¹`.
    #[getter(K)]
    fn k(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.field(py, Field::K)
    }

    /// `K_target` (6, 6): the target stiffness at P.
    #[getter(K_target)]
    fn k_target(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.field(py, Field::KTarget)
    }

    /// `C_target` (6, 6): the target compliance at P (eq. 20, 39–49).
    #[getter(C_target)]
    fn c_target(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.field(py, Field::CTarget)
    }

    /// `kp` (n, n): the passive joint stiffness.
    #[getter]
    fn kp(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.field(py, Field::KpJoint)
    }

    /// `cc` (n, n) or `None`: the serial arrangement's joint control compliance `J_w⁺ C_c J_w⁺ᵀ` (`= k_c⁻¹` for
    /// n = 6).
    #[getter]
    fn cc(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.field(py, Field::CcJoint)
    }

    /// `total` (n, n): the total joint stiffness, parallel `k_p + k_c`, serial `(k_p⁻¹ + c_c)⁻¹`.
    #[getter]
    fn total(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.field(py, Field::Total)
    }

    /// The condition number of `J` of the refusal test: for 6 joints `‖J‖_F ‖J⁻¹‖_F` (`cond₂ ≤ cond ≤ 6 cond₂`),
    /// for 7 joints `sqrt(‖C_p‖_F ‖K_p‖_F cond(k_p))`, each the exact `cond₂(J)` where it cannot decide; else
    /// `cond₂(J)`.
    #[getter]
    fn cond(&self) -> f64 {
        self.synthesis.cond
    }

    /// The kind of isotropy (`"local"`, `"screw"`, `"screw-a"`, `"screw-b"`).
    #[getter]
    fn kind(&self) -> &'static str {
        self.spec.kind.name()
    }

    /// The arrangement (`"parallel"` or `"serial"`).
    #[getter]
    fn arrangement(&self) -> &'static str {
        self.spec.arrangement.name()
    }

    /// The number of joints n.
    #[getter]
    fn dof(&self) -> usize {
        self.spec.dof()
    }

    /// Redundant arms (n > 6): the self-motion stiffness `Nᵀ k N` `(n−6, n−6)` of the total joint stiffness `k`
    /// (`total`), `N` the orthonormal null basis of `J` (`kinestat.redundant.null_basis`): the requested
    /// `nullspace_stiffness`, or what the synthesis leaves without one (parallel: `Nᵀ k_p N`). `None` for 6
    /// joints. A new read-only array on each access; also `report["self_motion_stiffness"]`.
    ///
    /// >>> import kinestat as ks
    /// >>> ex = ks.examples.panda()
    /// >>> res = ks.synthesize(ex.arm, ex.q, ex.kp, ex.cd, ex.cr, nullspace_stiffness=2000.0)
    /// >>> res.self_motion_stiffness.shape, round(float(res.self_motion_stiffness[0, 0]), 6)
    /// ((1, 1), 2000.0)
    #[getter]
    fn self_motion_stiffness(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        if self.synthesis.j.ncols() <= 6 {
            return Ok(py.None());
        }
        let total = &self.realised(py)?.total_joint;
        let m = self_motion_stiffness(&null_basis(&self.synthesis.j), total);
        Ok(frozen_matrix(py, m.as_slice(), m.nrows(), m.ncols()).unbind())
    }

    /// The matrices this result offers, in the order of `kinestat.OUTPUTS`.
    #[getter]
    fn outputs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        names_tuple(py, &OUTPUTS, &self.wanted.unwrap_or([true; 7]))
    }

    /// The report, a new dict on each access (computed on first access, then cached): `kind`, `arrangement`,
    /// `dof`, `jacobian_cond`, `target_residual`, `checks`, `all_checks_hold`, `joint_sym_eigenvalues`,
    /// `min_joint_eigenvalue`, `stable`, `kc_cartesian`, `kc_joint`, `non_conservative`, the screw data.
    #[getter]
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        report_dict(py, &self.synthesis, self.report_of(py)?)
    }

    /// Plain nested lists and floats (JSON-ready): every available field and `report`.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for f in Field::ALL {
            if self.is_available(f) {
                d.set_item(f.name(), jsonable(&self.field(py, f)?.into_bound(py))?)?;
            }
        }
        d.set_item("cond", self.synthesis.cond)?;
        d.set_item("report", jsonable(self.report(py)?.as_any())?)?;
        Ok(d)
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let head = format!(
            "SynthesisResult(kind={:?}, arrangement={:?}, dof={}",
            self.spec.kind.name(),
            self.spec.arrangement.name(),
            self.spec.dof()
        )
        .replace('"', "'");
        match self.report_of(py) {
            Ok(r) => {
                let b = |x: bool| if x { "True" } else { "False" };
                format!(
                    "{head}, cond(J)={}, residual={}, all_checks_hold={}, stable={}, non_conservative={})",
                    py_format(py, r.jacobian_cond, ".4g"),
                    py_format(py, r.target_residual, ".3g"),
                    b(r.all_checks_hold),
                    b(r.stable),
                    b(r.non_conservative)
                )
            }
            Err(e) => format!(
                "{head}, cond={}, report unavailable: {e})",
                py_format(py, self.synthesis.cond, ".4g")
            ),
        }
    }

    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let rebuild = py
            .import(pyo3::intern!(py, "kinestat.synthesis"))?
            .getattr(pyo3::intern!(py, "_result_from_arguments"))?;
        let (args, kwargs) = self.spec.arguments(py, &self.q)?;
        if let Some(w) = &self.wanted {
            kwargs.set_item("outputs", names_tuple(py, &OUTPUTS, w)?)?;
        }
        Ok((
            rebuild,
            PyTuple::new(py, [args.into_any(), kwargs.into_any()])?,
        ))
    }
}

/// `obj` with every numpy array replaced by nested lists (dicts and lists walked).
fn jsonable<'py>(obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let py = obj.py();
    if let Ok(d) = obj.cast::<PyDict>() {
        let out = PyDict::new(py);
        for (k, v) in d.iter() {
            out.set_item(k, jsonable(&v)?)?;
        }
        return Ok(out.into_any());
    }
    if let Ok(l) = obj.cast::<PyList>() {
        let out = PyList::empty(py);
        for v in l.iter() {
            out.append(jsonable(&v)?)?;
        }
        return Ok(out.into_any());
    }
    if obj.hasattr(pyo3::intern!(py, "tolist"))? {
        return obj.call_method0(pyo3::intern!(py, "tolist"));
    }
    Ok(obj.clone())
}

/// Synthesise at one posture (the GIL released in the kernel); `wanted` as parsed from `outputs`.
fn synthesize_one<'py>(
    py: Python<'py>,
    spec: Arc<Spec>,
    fixed: Option<&Synthesizer>,
    q: &Bound<'py, PyAny>,
    outputs: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PySynthesisResult>> {
    let wanted = outputs.map(|o| wanted_of(o, &OUTPUTS)).transpose()?;
    let q = vector(q, "q", Some(spec.dof()))?;
    let synthesis = py
        .detach(|| catch_panic(|| spec.run(fixed, &q).map(Box::new)))
        .map_err(internal)?
        .or_raise()?;
    let r = Bound::new(py, PySynthesisResult::new(spec, q, synthesis, wanted))?;
    if let Some(w) = wanted {
        // Named outputs are built at the call (so their errors are the call's).
        for (name, w) in OUTPUTS.iter().zip(w) {
            if w {
                let f = Field::ALL
                    .into_iter()
                    .find(|f| f.name() == *name)
                    .ok_or_else(|| internal("output field"))?;
                r.get().field(py, f)?;
            }
        }
    }
    Ok(r)
}

/// Synthesise the control stiffness that gives `arm` at posture `q` (rad) an isotropic compliance at its tool
/// point (Verotti et al. 2016 §10): a frozen `SynthesisResult`.
///
/// `kp`: passive joint stiffness, `(n,)` for `diag(kp)` or a symmetric positive-definite `(n, n)`. `cd` m/N,
/// `cr` rad/(N m). `kind` in `"local"` (`C = diag(cd I, cr I)`, eq. 20), `"screw"` (eq. 39–40), `"screw-a"`
/// (eq. 46–47), `"screw-b"` (eq. 48–49); `arrangement` `"parallel"` (`K = K_p + K_c`) or `"serial"`
/// (`C = C_p + C_c`). `wrench`: the task wrench `[f; m]` of the screw kinds, referred to the tool point P (or to
/// `wrench_point`, base coordinates). `twist_axis_offset`: r (3,), base axes, from P, ⊥ f (kind `"screw"`;
/// `project_offset=True` projects it). `tool_point`: P in tip coordinates (default the tip origin). Postures
/// with `cond(J) > max_cond` are refused. `outputs`: the matrices to build, among `J, Cp, Kp, Kc, kc, C, K`
/// (default: all, each made on first access). `nullspace_stiffness` (redundant arms, n > 6): the self-motion
/// stiffness `Nᵀ k N` to realise, a float `k_n` (`k_n I`) or an `(n−6, n−6)` symmetric positive definite
/// array, in the coordinates of `kinestat.redundant.null_basis(J)`; the tool compliance stays the target, in
/// both arrangements (default: the synthesis' own, parallel `Nᵀ k_p N`; `self_motion_stiffness` gives it).
///
/// A 6-joint arm runs the fixed-size engine (one LU of `J`: `K_p` error `O(ε cond J)`), a 7-joint arm the
/// fixed-size 7-joint engine; other arms the general n-joint synthesis. Raises `SingularPostureError` (`e.cond`), `SingularMatrixError` (serial: `C_c` singular),
/// `DimensionError`, `NonFiniteError`, `InvalidInputError` (`kp`, `cd`, `cr` ≤ 0, unknown kind or output,
/// missing wrench), `DegenerateGeometryError` (zero, pure-couple or zero-pitch task wrench, offset not ⊥ f,
/// screw-B axis not through P).
///
/// >>> import numpy as np, kinestat as ks
/// >>> ex = ks.examples.puma_verotti2016()
/// >>> res = ks.synthesize(ex.arm, ex.q, ex.kp, ex.cd, ex.cr)
/// >>> round(float(res.Kp[0, 0]), 2), round(float(res.Kc[0, 0]), 2), round(float(res.kc[3, 3]), 2)
/// (22809.98, -22309.98, -163.36)
/// >>> bool(np.allclose(res.C, np.diag([2e-3] * 3 + [1.7e-3] * 3), atol=1e-12))
/// True
/// >>> ks.synthesize(ex.arm, np.zeros(6), ex.kp, ex.cd, ex.cr)
/// Traceback (most recent call last):
/// ...
/// kinestat.errors.SingularPostureError: posture too close to a singularity: cond(J) = inf > 1.000e4
#[pyfunction]
#[pyo3(signature = (arm, q, kp, cd, cr, kind="local", arrangement="parallel", wrench=None,
                    twist_axis_offset=None, *, wrench_point=None, tool_point=None, max_cond=1e4,
                    project_offset=false, outputs=None, nullspace_stiffness=None))]
#[allow(clippy::too_many_arguments)]
pub fn synthesize<'py>(
    py: Python<'py>,
    arm: &Bound<'py, PySerialChain>,
    q: &Bound<'py, PyAny>,
    kp: &Bound<'py, PyAny>,
    cd: f64,
    cr: f64,
    kind: &str,
    arrangement: &str,
    wrench: Option<&Bound<'py, PyAny>>,
    twist_axis_offset: Option<&Bound<'py, PyAny>>,
    wrench_point: Option<&Bound<'py, PyAny>>,
    tool_point: Option<&Bound<'py, PyAny>>,
    max_cond: f64,
    project_offset: bool,
    outputs: Option<&Bound<'py, PyAny>>,
    nullspace_stiffness: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PySynthesisResult>> {
    let mut spec = Spec::parse(
        arm,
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
    spec.params.nullspace_stiffness = nullspace_arg(nullspace_stiffness)?;
    // A loop that calls `synthesize` with the same request runs, from the second call on, the synthesizer
    // validated once (the same engine: the same bits); a new request runs the free function (its checks, no
    // copy of the arm).
    let last = LAST_REQUEST
        .lock()
        .ok()
        .and_then(|g| g.clone())
        .filter(|c| c.spec.same_request(&spec));
    match last {
        Some(c) => {
            let fixed = c.fixed.get_or_init(|| c.spec.synthesizer().ok().flatten());
            synthesize_one(py, c.spec.clone(), fixed.as_ref(), q, outputs)
        }
        None => {
            let spec = Arc::new(spec);
            if let Ok(mut g) = LAST_REQUEST.lock() {
                *g = Some(Arc::new(LastRequest {
                    spec: spec.clone(),
                    fixed: OnceLock::new(),
                }));
            }
            synthesize_one(py, spec, None, q, outputs)
        }
    }
}

/// The request of the last `synthesize` call and, once it repeats, its synthesizer (`None` inside when the
/// request cannot have one: a moving target, or inputs the synthesizer refuses, whose error the free function
/// raises).
struct LastRequest {
    spec: Arc<Spec>,
    fixed: OnceLock<Option<Synthesizer>>,
}

static LAST_REQUEST: std::sync::Mutex<Option<Arc<LastRequest>>> = std::sync::Mutex::new(None);

// ------------------------------------------------------------------------------------------------ batch

/// The result of `synthesize_batch` over N postures, immutable: the requested matrices as `(N, 6, 6)` float64
/// arrays (`J` is `(N, 6, n)` and `kc` `(N, n, n)` for n joints), NaN where a posture was refused; `ok (N,)`;
/// `cond (N,)` the refusal test's condition number (NaN where refused); `refusals`, the `(index, error)` of
/// each refused posture, the error the single call raises. Arrays the batch allocated are read-only; arrays
/// given by `out=` are the caller's own, written in place.
///
/// >>> import numpy as np, kinestat as ks
/// >>> ex = ks.examples.puma_verotti2016()
/// >>> bat = ks.synthesize_batch(ex.arm, np.stack([ex.q, np.zeros(6)]), ex.kp, ex.cd, ex.cr, on_error="mask")
/// >>> bat
/// BatchResult(N=2, dof=6, kind='local', arrangement='parallel', outputs=('J', 'Kp', 'Kc', 'kc'), refused=1)
/// >>> bat.ok.tolist(), round(float(bat.Kc[0, 0, 0]), 2), [(i, type(e).__name__) for i, e in bat.refusals]
/// ([True, False], -22309.98, [(1, 'SingularPostureError')])
#[pyclass(name = "BatchResult", module = "kinestat._native", frozen)]
pub struct PyBatchResult {
    arrays: [Option<Py<PyAny>>; 5],
    ok: Py<PyAny>,
    cond: Py<PyAny>,
    errors: Vec<(usize, IsotropyError)>,
    refusals: OnceLock<Py<PyList>>,
    kind: &'static str,
    arrangement: &'static str,
    dof: usize,
    count: usize,
}

impl PyBatchResult {
    fn array(&self, py: Python<'_>, k: usize) -> PyResult<Py<PyAny>> {
        match &self.arrays[k] {
            Some(a) => Ok(a.clone_ref(py)),
            None => Err(PyAttributeError::new_err(format!(
                "{:?} was not built: this batch has outputs={:?}",
                BATCH_OUTPUTS[k],
                self.output_names()
            ))),
        }
    }

    fn output_names(&self) -> Vec<&'static str> {
        BATCH_OUTPUTS
            .iter()
            .zip(&self.arrays)
            .filter(|(_, a)| a.is_some())
            .map(|(n, _)| *n)
            .collect()
    }
}

#[pymethods]
impl PyBatchResult {
    /// `J (N, 6, n)`: the Jacobians at the tool point.
    #[getter(J)]
    fn j(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.array(py, 0)
    }

    /// `Cp (N, 6, 6)`: the passive Cartesian compliances.
    #[getter(Cp)]
    fn cp(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.array(py, 1)
    }

    /// `Kp (N, 6, 6)`: the passive Cartesian stiffnesses.
    #[getter(Kp)]
    fn kp(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.array(py, 2)
    }

    /// `Kc (N, 6, 6)`: the Cartesian control stiffnesses.
    #[getter(Kc)]
    fn kc_cartesian(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.array(py, 3)
    }

    /// `kc (N, n, n)`: the joint control stiffnesses (eq. 70).
    #[getter]
    fn kc(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.array(py, 4)
    }

    /// `ok (N,)` bool: the postures synthesised.
    #[getter]
    fn ok(&self, py: Python<'_>) -> Py<PyAny> {
        self.ok.clone_ref(py)
    }

    /// `cond (N,)`: the condition number of the refusal test (see `SynthesisResult.cond`), NaN where refused.
    #[getter]
    fn cond(&self, py: Python<'_>) -> Py<PyAny> {
        self.cond.clone_ref(py)
    }

    /// The refused postures as `(index, error)` pairs, in index order (built on first access).
    #[getter]
    fn refusals(&self, py: Python<'_>) -> PyResult<Py<PyList>> {
        if let Some(r) = self.refusals.get() {
            return Ok(r.clone_ref(py));
        }
        let list = PyList::empty(py);
        for (i, e) in &self.errors {
            list.append((*i, isotropy_error(e.clone()).into_value(py)))?;
        }
        let _ = self.refusals.set(list.unbind());
        Ok(self
            .refusals
            .get()
            .ok_or_else(|| internal("refusals cache"))?
            .clone_ref(py))
    }

    /// The matrices this batch holds.
    #[getter]
    fn outputs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, self.output_names())
    }

    /// The kind of isotropy.
    #[getter]
    fn kind(&self) -> &'static str {
        self.kind
    }

    /// The arrangement.
    #[getter]
    fn arrangement(&self) -> &'static str {
        self.arrangement
    }

    /// The number of joints n.
    #[getter]
    fn dof(&self) -> usize {
        self.dof
    }

    fn __len__(&self) -> usize {
        self.count
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let refused = match self.refusals.get() {
            Some(r) => r.bind(py).len(),
            None => self.errors.len(),
        };
        let names = self.output_names();
        let outputs = match names.len() {
            1 => format!("('{}',)", names[0]),
            _ => format!(
                "({})",
                names
                    .iter()
                    .map(|n| format!("'{n}'"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        };
        Ok(format!(
            "BatchResult(N={}, dof={}, kind='{}', arrangement='{}', outputs={outputs}, refused={refused})",
            self.count, self.dof, self.kind, self.arrangement
        ))
    }

    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let rebuild = py
            .import(pyo3::intern!(py, "kinestat._native"))?
            .getattr(pyo3::intern!(py, "_batch_result_from_state"))?;
        let arrays = PyDict::new(py);
        for (name, a) in BATCH_OUTPUTS.iter().zip(&self.arrays) {
            if let Some(a) = a {
                arrays.set_item(*name, a.clone_ref(py))?;
            }
        }
        let args = PyTuple::new(
            py,
            [
                arrays.into_any(),
                self.ok.clone_ref(py).into_bound(py),
                self.cond.clone_ref(py).into_bound(py),
                self.refusals(py)?.into_bound(py).into_any(),
                self.kind.into_pyobject(py)?.into_any(),
                self.arrangement.into_pyobject(py)?.into_any(),
                self.dof.into_pyobject(py)?.into_any(),
            ],
        )?;
        Ok((rebuild, args))
    }
}

/// Unpickle a `BatchResult`.
#[pyfunction]
pub fn _batch_result_from_state(
    arrays: &Bound<'_, PyDict>,
    ok: &Bound<'_, PyAny>,
    cond: &Bound<'_, PyAny>,
    refusals: &Bound<'_, PyList>,
    kind: &str,
    arrangement: &str,
    dof: usize,
) -> PyResult<PyBatchResult> {
    let mut slots: [Option<Py<PyAny>>; 5] = Default::default();
    for (slot, name) in slots.iter_mut().zip(BATCH_OUTPUTS) {
        *slot = arrays.get_item(name)?.map(|a| a.unbind());
    }
    let count = ok.len()?;
    Ok(PyBatchResult {
        arrays: slots,
        ok: ok.clone().unbind(),
        cond: cond.clone().unbind(),
        errors: Vec::new(),
        refusals: OnceLock::from(refusals.clone().unbind()),
        kind: parse_kind(kind)?.name(),
        arrangement: parse_arrangement(arrangement)?.name(),
        dof,
        count,
    })
}

/// `out[name]`, a caller's array for a batch output: float64 of the given shape (checked here; writeable and
/// C-contiguous when it is borrowed).
fn out_array<'py>(
    a: &Bound<'py, PyAny>,
    name: &str,
    shape: [usize; 3],
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    let arr = a.cast::<PyArray3<f64>>().map_err(|_| {
        invalid_input(
            "out",
            format!(
                "out[{name:?}] must be a float64 numpy array of shape ({}, {}, {})",
                shape[0], shape[1], shape[2]
            ),
        )
    })?;
    if arr.shape() != shape {
        return Err(dimension(
            "out",
            &[Some(shape[0]), Some(shape[1]), Some(shape[2])],
            arr.shape(),
        ));
    }
    Ok(arr.clone())
}

/// A new float64 array from `numpy.empty`: the batch writes every entry (NaN for a refused posture), so zeroing
/// it first (`zeros`: a memset of 288 bytes per posture and output, 12 % of a four-output call, measured with
/// `perf`) would be wasted.
fn empty_batch_output(py: Python<'_>, shape: [usize; 3]) -> PyResult<Bound<'_, PyArray3<f64>>> {
    let a = py
        .import(pyo3::intern!(py, "numpy"))?
        .getattr(pyo3::intern!(py, "empty"))?
        .call1(((shape[0], shape[1], shape[2]),))?;
    Ok(a.cast_into::<PyArray3<f64>>()?)
}

/// Postures per rayon task of a moving target's batch.
const POSTURE_CHUNK: usize = 64;

/// The batch of a moving target (a screw kind's wrench at the tool point), one synthesis per posture on the
/// rayon pool (`Synthesizer::synthesize_batch_into` holds one target for the whole batch).
fn moving_target_batch(
    spec: &Spec,
    n: usize,
    flat: &[f64],
    slices: [&mut [f64]; 5],
    ok: &mut [bool],
    cond: &mut [f64],
) -> Vec<(usize, IsotropyError)> {
    let sizes = [6 * n, 36, 36, 36, n * n];
    let chunks = ok.len().div_ceil(POSTURE_CHUNK);
    let mut per: Vec<[Option<&mut [f64]>; 5]> = (0..chunks).map(|_| Default::default()).collect();
    for (k, o) in slices.into_iter().enumerate() {
        if !o.is_empty() {
            for (c, piece) in o.chunks_mut(POSTURE_CHUNK * sizes[k]).enumerate() {
                per[c][k] = Some(piece);
            }
        }
    }
    let refused: Vec<Vec<(usize, IsotropyError)>> = per
        .into_par_iter()
        .zip(ok.par_chunks_mut(POSTURE_CHUNK))
        .zip(cond.par_chunks_mut(POSTURE_CHUNK))
        .enumerate()
        .map(|(c, ((mut outs, ok), cond))| {
            let mut refused = Vec::new();
            for i in 0..ok.len() {
                let index = c * POSTURE_CHUNK + i;
                let result = spec.run(None, &flat[index * n..(index + 1) * n]);
                ok[i] = result.is_ok();
                cond[i] = result.as_ref().map(|s| s.cond).unwrap_or(f64::NAN);
                for (k, out) in outs.iter_mut().enumerate() {
                    if let Some(out) = out {
                        let slot = &mut out[i * sizes[k]..(i + 1) * sizes[k]];
                        match &result {
                            Ok(s) => put_row_major(slot, output(s, k)),
                            Err(_) => slot.fill(f64::NAN),
                        }
                    }
                }
                if let Err(e) = result {
                    refused.push((index, e));
                }
            }
            refused
        })
        .collect();
    refused.into_iter().flatten().collect()
}

/// `synthesize_batch` of a built request: `fixed` its synthesizer (`None` for a moving target).
fn synthesize_many<'py>(
    py: Python<'py>,
    spec: &Spec,
    fixed: Option<&Synthesizer>,
    qs: &Bound<'py, PyAny>,
    on_error: &str,
    outputs: Option<&Bound<'py, PyAny>>,
    out: Option<&Bound<'py, PyDict>>,
) -> PyResult<PyBatchResult> {
    let raise_on_error = match on_error {
        "raise" => true,
        "mask" => false,
        other => {
            return Err(invalid_input(
                "on_error",
                format!("on_error {other:?}: expected 'raise' or 'mask'"),
            ))
        }
    };
    let wanted = match outputs {
        Some(o) => wanted_of(o, &BATCH_OUTPUTS)?,
        None => DEFAULT_BATCH,
    };
    let n = spec.dof();
    // The postures are read in place when `Q` is C-contiguous (no copy of the batch).
    let (count, arrays, fresh, ok, cond, errors) = with_rows(qs, "Q", n, |count, flat| {
        let shapes = [
            [count, 6, n],
            [count, 6, 6],
            [count, 6, 6],
            [count, 6, 6],
            [count, n, n],
        ];
        // The outputs are numpy arrays written in place with the GIL released: the caller's (`out`, reused from
        // call to call, so no fresh pages to fault in) or new ones from `numpy.empty`.
        let mut arrays: Vec<Option<Bound<'py, PyArray3<f64>>>> = Vec::with_capacity(5);
        let mut fresh = [false; 5];
        for (k, (name, w)) in BATCH_OUTPUTS.iter().zip(wanted).enumerate() {
            let given = match out {
                Some(d) if w => d.get_item(*name)?,
                _ => None,
            };
            arrays.push(match given {
                _ if !w => None,
                Some(a) => Some(out_array(&a, name, shapes[k])?),
                None => {
                    fresh[k] = true;
                    Some(empty_batch_output(py, shapes[k])?)
                }
            });
        }
        let mut guards = Vec::with_capacity(5);
        for (a, name) in arrays.iter().zip(BATCH_OUTPUTS) {
            guards.push(match a {
                Some(a) => Some(a.try_readwrite().map_err(|e| {
                    invalid_input(
                        "out",
                        format!("out[{name:?}] is read-only or given twice: {e}"),
                    )
                })?),
                None => None,
            });
        }
        let mut slices: Vec<&mut [f64]> = Vec::with_capacity(5);
        for (g, name) in guards.iter_mut().zip(BATCH_OUTPUTS) {
            slices.push(match g {
                Some(g) => g.as_slice_mut().map_err(|_| {
                    invalid_input("out", format!("out[{name:?}] must be C-contiguous"))
                })?,
                None => &mut [],
            });
        }
        let slices: [&mut [f64]; 5] = slices
            .try_into()
            .map_err(|_| internal("five batch outputs"))?;
        let mut ok = vec![false; count];
        let mut cond = vec![f64::NAN; count];
        let errors = py
            .detach(|| {
                catch_panic(|| -> Result<isocomp::synthesis::Refusals, IsotropyError> {
                    match fixed {
                        Some(synth) => {
                            let [j, c_p, k_p, k_c, kc_joint] = slices;
                            let out = BatchOutputs {
                                jacobian: j,
                                c_p,
                                k_p,
                                k_c,
                                kc_joint,
                            };
                            let status = BatchStatus {
                                ok: &mut ok,
                                cond: &mut cond,
                            };
                            let refused = synth.synthesize_batch_into(flat, out, status)?;
                            // NaN where refused (a refusal's condition number is in its error).
                            for (c, accepted) in cond.iter_mut().zip(&ok) {
                                if !accepted {
                                    *c = f64::NAN;
                                }
                            }
                            Ok(refused)
                        }
                        None => Ok(moving_target_batch(
                            spec, n, flat, slices, &mut ok, &mut cond,
                        )),
                    }
                })
            })
            .map_err(internal)?
            .or_raise()?;
        drop(guards);
        PyResult::Ok((count, arrays, fresh, ok, cond, errors))
    })??;
    if raise_on_error {
        if let Some((index, e)) = errors.first() {
            let err = isotropy_error(e.clone());
            let value = err.value(py);
            value.setattr("index", *index)?;
            if let Ok(details) = value.getattr("details") {
                details.set_item("index", *index)?;
            }
            return Err(err);
        }
    }
    let mut slots: [Option<Py<PyAny>>; 5] = Default::default();
    for ((slot, a), fresh) in slots.iter_mut().zip(arrays).zip(fresh) {
        if let Some(a) = a {
            if fresh {
                freeze(&a);
            }
            *slot = Some(a.into_any().unbind());
        }
    }
    let ok = PyArray1::from_owned_array(py, Array1::from(ok));
    freeze(&ok);
    let cond = PyArray1::from_owned_array(py, Array1::from(cond));
    freeze(&cond);
    Ok(PyBatchResult {
        arrays: slots,
        ok: ok.into_any().unbind(),
        cond: cond.into_any().unbind(),
        errors,
        refusals: OnceLock::new(),
        kind: spec.kind.name(),
        arrangement: spec.arrangement.name(),
        dof: n,
        count,
    })
}

/// `synthesize` for every row of `Q (N, n)`, in parallel (rayon) with the GIL released: a frozen `BatchResult`.
///
/// The arguments of `synthesize` (a `wrench` without `wrench_point` is referred to each posture's own tool
/// point), plus: `outputs`, the matrices to compute among `J, Cp, Kp, Kc, kc` (default `J, Kp, Kc, kc`; for 6
/// joints and the local kind with a diagonal `kp` the SIMD packs skip the matrices not asked for);
/// `out`, a dict from output names to your own float64 C-contiguous arrays of the output's shape, written in
/// place (a sweep that reuses them skips fresh memory, whose pages the system zeroes on first touch);
/// `on_error="raise"` raises the first refused posture's error with `e.index`, `"mask"` returns NaN rows,
/// `ok == False` and the error in `refusals`.
///
/// >>> import numpy as np, kinestat as ks
/// >>> ex = ks.examples.puma_verotti2016()
/// >>> buf = np.empty((2, 6, 6))
/// >>> bat = ks.synthesize_batch(ex.arm, np.stack([ex.q, ex.q]), ex.kp, ex.cd, ex.cr, outputs=("kc",),
/// ...                           out={"kc": buf})
/// >>> bat.kc is buf, round(float(buf[1, 3, 3]), 2), bat.ok.tolist()
/// (True, -163.36, [True, True])
#[pyfunction]
#[pyo3(signature = (arm, Q, kp, cd, cr, kind="local", arrangement="parallel", wrench=None,
                    twist_axis_offset=None, *, wrench_point=None, tool_point=None, max_cond=1e4,
                    project_offset=false, on_error="raise", outputs=None, out=None,
                    nullspace_stiffness=None))]
#[allow(clippy::too_many_arguments, non_snake_case)]
pub fn synthesize_batch<'py>(
    py: Python<'py>,
    arm: &Bound<'py, PySerialChain>,
    Q: &Bound<'py, PyAny>,
    kp: &Bound<'py, PyAny>,
    cd: f64,
    cr: f64,
    kind: &str,
    arrangement: &str,
    wrench: Option<&Bound<'py, PyAny>>,
    twist_axis_offset: Option<&Bound<'py, PyAny>>,
    wrench_point: Option<&Bound<'py, PyAny>>,
    tool_point: Option<&Bound<'py, PyAny>>,
    max_cond: f64,
    project_offset: bool,
    on_error: &str,
    outputs: Option<&Bound<'py, PyAny>>,
    out: Option<&Bound<'py, PyDict>>,
    nullspace_stiffness: Option<&Bound<'py, PyAny>>,
) -> PyResult<PyBatchResult> {
    let mut spec = Spec::parse(
        arm,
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
    spec.params.nullspace_stiffness = nullspace_arg(nullspace_stiffness)?;
    // One synthesizer for the whole batch (the Rust batch runs the SIMD packs for 6 joints).
    let fixed = spec.synthesizer().or_raise()?;
    synthesize_many(py, &spec, fixed.as_ref(), Q, on_error, outputs, out)
}

// ------------------------------------------------------------------------------------------------ validated once

/// The synthesis with its arm, passive stiffness, target and thresholds validated once, for control loops and
/// repeated sweeps: `synthesize(q)` (the fastest single call) and `synthesize_batch(Q)`, with the arguments and
/// results of `kinestat.synthesize` and `kinestat.synthesize_batch`. Immutable; safe to share between threads.
///
/// >>> import kinestat as ks
/// >>> ex = ks.examples.puma_verotti2016()
/// >>> synth = ks.Synthesizer(ex.arm, ex.kp, ex.cd, ex.cr)
/// >>> synth
/// Synthesizer(kind='local', arrangement='parallel', dof=6, cd=0.002, cr=0.0017, max_cond=10000.0)
/// >>> s = synth.synthesize(ex.q, outputs=("Kp", "kc"))
/// >>> round(float(s.Kp[0, 0]), 2), round(float(s.kc[3, 3]), 2)   # Verotti et al. 2016 eq. 87, 89
/// (22809.98, -163.36)
#[pyclass(name = "Synthesizer", module = "kinestat._native", frozen)]
pub struct PySynthesizer {
    spec: Arc<Spec>,
    /// `isocomp`'s synthesizer; `None` for a moving target (see [`Spec::run`]).
    fixed: Option<Synthesizer>,
}

#[pymethods]
impl PySynthesizer {
    #[new]
    #[pyo3(signature = (arm, kp, cd, cr, kind="local", arrangement="parallel", wrench=None,
                        twist_axis_offset=None, *, wrench_point=None, tool_point=None, max_cond=1e4,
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
        let mut spec = Spec::parse(
            arm,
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
        spec.params.nullspace_stiffness = nullspace_arg(nullspace_stiffness)?;
        if spec.kind.needs_wrench() && spec.wrench.is_none() {
            return Err(isotropy_error(IsotropyError::MissingTaskWrench {
                kind: spec.kind,
            }));
        }
        let fixed = spec.synthesizer().or_raise()?;
        Ok(Self {
            spec: Arc::new(spec),
            fixed,
        })
    }

    /// One posture `q (n,)`: a `SynthesisResult`. `outputs` as for `kinestat.synthesize`.
    #[pyo3(signature = (q, outputs=None))]
    fn synthesize<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        outputs: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PySynthesisResult>> {
        synthesize_one(py, self.spec.clone(), self.fixed.as_ref(), q, outputs)
    }

    /// Every row of `Q (N, n)`: a `BatchResult`. `outputs`, `out`, `on_error` as for `kinestat.synthesize_batch`.
    #[pyo3(signature = (Q, *, outputs=None, out=None, on_error="raise"))]
    #[allow(non_snake_case)]
    fn synthesize_batch<'py>(
        &self,
        py: Python<'py>,
        Q: &Bound<'py, PyAny>,
        outputs: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyDict>>,
        on_error: &str,
    ) -> PyResult<PyBatchResult> {
        synthesize_many(
            py,
            &self.spec,
            self.fixed.as_ref(),
            Q,
            on_error,
            outputs,
            out,
        )
    }

    /// The kind of isotropy.
    #[getter]
    fn kind(&self) -> &'static str {
        self.spec.kind.name()
    }

    /// The arrangement.
    #[getter]
    fn arrangement(&self) -> &'static str {
        self.spec.arrangement.name()
    }

    /// The number of joints n.
    #[getter]
    fn dof(&self) -> usize {
        self.spec.dof()
    }

    fn __repr__(&self) -> String {
        let kn = match &self.spec.params.nullspace_stiffness {
            Some(NullspaceStiffness::Scalar(k)) => format!(", nullspace_stiffness={k:?}"),
            Some(NullspaceStiffness::Matrix(m)) => {
                format!(", nullspace_stiffness=<{}x{} matrix>", m.nrows(), m.ncols())
            }
            None => String::new(),
        };
        format!(
            "Synthesizer(kind='{}', arrangement='{}', dof={}, cd={:?}, cr={:?}, max_cond={:?}{kn})",
            self.spec.kind.name(),
            self.spec.arrangement.name(),
            self.spec.dof(),
            self.spec.c_d,
            self.spec.c_r,
            self.spec.params.max_cond
        )
    }
}

/// Add the synthesis front door to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(synthesize, m)?)?;
    m.add_function(wrap_pyfunction!(synthesize_batch, m)?)?;
    m.add_function(wrap_pyfunction!(_batch_result_from_state, m)?)?;
    m.add_class::<PySynthesisResult>()?;
    m.add_class::<PyBatchResult>()?;
    m.add_class::<PySynthesizer>()?;
    Ok(())
}
