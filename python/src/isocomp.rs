//! Bindings of `isocomp`: control-stiffness synthesis for isotropic compliance (Verotti et al. 2016 §9–10), its batch
//! form over postures (rayon, GIL released) and the classification of a compliance for a wrench.
//!
//! The pure-Python layer (`kinestat/synthesis.py`) wraps the dicts returned here into result classes.

use crate::convert::{
    as_f64_array, dmatrix, matrix6, matrix_to_py, point3, rows, vector, vector3, vector6,
    vector_to_py, with_rows,
};
use crate::errors::{
    catch_panic, core_dimension_mismatch, core_non_finite, dimension, guard, internal,
    invalid_input, raise, screw_error, ErrorClass, OrRaise,
};
use crate::screw::PySerialChain;
use isocomp::classify::{classify as classify_rs, Classification, ClassifyParams};
use isocomp::mapping::JointStiffness;
use isocomp::synthesis::{
    synthesize as synthesize_rs, Arrangement, IsotropyKind, Realisation, Report, SymSkew,
    Synthesis, SynthesisParams, Target,
};
use isocomp::IsotropyError;
use nalgebra::{Point3, Vector3};
use numpy::ndarray::{Array1, Array2, Array3, ArrayView2, ShapeBuilder};
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rayon::prelude::*;
use screw_core::{Compliance, SerialChain, Wrench};

/// The conversion of `isocomp::IsotropyError`.
pub fn isotropy_error(e: IsotropyError) -> PyErr {
    let msg = e.to_string();
    match e {
        IsotropyError::DimensionMismatch {
            what,
            expected,
            found,
        } => core_dimension_mismatch(msg, what, expected, found),
        IsotropyError::NonFinite { what } => core_non_finite(msg, what),
        IsotropyError::NonPositive { what, value } => raise(
            ErrorClass::InvalidInput,
            "NonPositive",
            msg,
            &[("what", what.into()), ("value", value.into())],
        ),
        IsotropyError::NotPositiveDefinite { what } => raise(
            ErrorClass::InvalidInput,
            "NotPositiveDefinite",
            msg,
            &[("what", what.into())],
        ),
        IsotropyError::TooFewJoints { n } => raise(
            ErrorClass::InvalidInput,
            "TooFewJoints",
            msg,
            &[("n", n.into())],
        ),
        IsotropyError::SingularPosture { cond, max_cond } => raise(
            ErrorClass::SingularPosture,
            "SingularPosture",
            msg,
            &[("cond", cond.into()), ("max_cond", max_cond.into())],
        ),
        IsotropyError::Singular { what, cond } => raise(
            ErrorClass::SingularMatrix,
            "Singular",
            msg,
            &[("what", what.into()), ("cond", cond.into())],
        ),
        IsotropyError::MissingTaskWrench { kind } => raise(
            ErrorClass::InvalidInput,
            "MissingTaskWrench",
            msg,
            &[
                ("what", "wrench".into()),
                ("isotropy_kind", kind_name(kind).into()),
            ],
        ),
        IsotropyError::ZeroWrench => raise(ErrorClass::DegenerateGeometry, "ZeroWrench", msg, &[]),
        IsotropyError::PureCouple => raise(ErrorClass::DegenerateGeometry, "PureCouple", msg, &[]),
        IsotropyError::ZeroPitch { pitch, tol } => raise(
            ErrorClass::DegenerateGeometry,
            "ZeroPitch",
            msg,
            &[("pitch", pitch.into()), ("tol", tol.into())],
        ),
        IsotropyError::OffsetNotPerpendicular { along } => raise(
            ErrorClass::DegenerateGeometry,
            "OffsetNotPerpendicular",
            msg,
            &[("along", along.into())],
        ),
        IsotropyError::AxisNotThroughPoint { distance } => raise(
            ErrorClass::DegenerateGeometry,
            "AxisNotThroughPoint",
            msg,
            &[("distance", distance.into())],
        ),
        IsotropyError::Kinematics(inner) => screw_error(inner),
        // `IsotropyError` is non-exhaustive: later variants still reach Python as a KinestatError.
        #[allow(unreachable_patterns)]
        _ => raise(ErrorClass::Kinestat, "IsotropyError", msg, &[]),
    }
}

impl<T> OrRaise<T> for Result<T, IsotropyError> {
    fn or_raise(self) -> PyResult<T> {
        self.map_err(isotropy_error)
    }
}

fn kind_name(k: IsotropyKind) -> &'static str {
    match k {
        IsotropyKind::Local => "local",
        IsotropyKind::Screw => "screw",
        IsotropyKind::ScrewA => "screw-a",
        IsotropyKind::ScrewB => "screw-b",
    }
}

fn arrangement_name(a: Arrangement) -> &'static str {
    match a {
        Arrangement::Parallel => "parallel",
        Arrangement::Serial => "serial",
    }
}

pub(crate) fn parse_kind(s: &str) -> PyResult<IsotropyKind> {
    match s.to_ascii_lowercase().replace('_', "-").as_str() {
        "local" => Ok(IsotropyKind::Local),
        "screw" => Ok(IsotropyKind::Screw),
        "screw-a" | "screwa" => Ok(IsotropyKind::ScrewA),
        "screw-b" | "screwb" => Ok(IsotropyKind::ScrewB),
        _ => Err(invalid_input(
            "kind",
            format!("kind {s:?}: expected one of 'local', 'screw', 'screw-a', 'screw-b'"),
        )),
    }
}

pub(crate) fn parse_arrangement(s: &str) -> PyResult<Arrangement> {
    match s.to_ascii_lowercase().as_str() {
        "parallel" => Ok(Arrangement::Parallel),
        "serial" | "series" => Ok(Arrangement::Serial),
        _ => Err(invalid_input(
            "arrangement",
            format!("arrangement {s:?}: expected 'parallel' or 'serial'"),
        )),
    }
}

/// `kp` as a joint stiffness: `(n,)` → `diag(kp)`, `(n, n)` → a full (symmetric positive-definite) matrix.
pub(crate) fn joint_stiffness(obj: &Bound<'_, PyAny>, n: usize) -> PyResult<JointStiffness> {
    let ndim = as_f64_array(obj, "kp")?.ndim();
    if ndim == 2 {
        JointStiffness::full(dmatrix(obj, "kp", Some(n), Some(n))?).or_raise()
    } else {
        JointStiffness::diagonal(&vector(obj, "kp", Some(n))?).or_raise()
    }
}

/// Everything the synthesis needs except the posture; the task wrench may be given at the tool point, which
/// moves with the posture, so the target is built per posture by [`Request::target`].
pub(crate) struct Request {
    pub(crate) kp: JointStiffness,
    kind: IsotropyKind,
    pub(crate) arrangement: Arrangement,
    c_d: f64,
    c_r: f64,
    /// `[f; m]` and, if given, the base-frame point it is referred to (else the tool point `P`).
    wrench: Option<(nalgebra::Vector6<f64>, Option<Point3<f64>>)>,
    twist_axis_offset: Vector3<f64>,
    pub(crate) tool_point: Point3<f64>,
    pub(crate) params: SynthesisParams,
}

impl Request {
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn parse(
        arm: &SerialChain,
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
        let kp = joint_stiffness(kp, arm.dof())?;
        let wrench = match wrench {
            Some(w) => Some((
                vector6(w, "wrench")?,
                wrench_point
                    .map(|p| point3(p, "wrench_point"))
                    .transpose()?,
            )),
            None => None,
        };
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
            kp,
            kind,
            arrangement,
            c_d: cd,
            c_r: cr,
            wrench,
            twist_axis_offset,
            tool_point,
            params,
        })
    }

    /// The target at posture `q` (the task wrench defaults to being referred to the tool point there).
    pub(crate) fn target(&self, arm: &SerialChain, q: &[f64]) -> Result<Target, IsotropyError> {
        let wrench = match &self.wrench {
            None => None,
            Some((v, Some(p))) => Some(Wrench::from_vector(v, *p)),
            Some((v, None)) => {
                let p = arm.base_from_tip(q)? * self.tool_point;
                Some(Wrench::from_vector(v, p))
            }
        };
        Ok(Target {
            kind: self.kind,
            c_d: self.c_d,
            c_r: self.c_r,
            wrench,
            twist_axis_offset: self.twist_axis_offset,
            tool_point: self.tool_point,
        })
    }

    fn run(&self, arm: &SerialChain, q: &[f64]) -> Result<Synthesis, IsotropyError> {
        let target = self.target(arm, q)?;
        synthesize_rs(arm, q, &self.kp, &target, self.arrangement, &self.params)
    }

    /// [`Request::run`] with the realisation and the report (computed on demand in Rust).
    pub(crate) fn run_full(&self, arm: &SerialChain, q: &[f64]) -> Result<Full, IsotropyError> {
        let s = self.run(arm, q)?;
        let realised = s.realise()?;
        let report = s.report(&ClassifyParams::default())?;
        Ok((s, realised, report))
    }
}

/// A synthesis with its realisation and report.
pub(crate) type Full = (Synthesis, Realisation, Report);

fn sym_skew_dict<'py>(py: Python<'py>, s: &SymSkew) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("norm", s.norm)?;
    d.set_item("sym_norm", s.sym_norm)?;
    d.set_item("skew_norm", s.skew_norm)?;
    d.set_item("relative_skew", s.relative_skew())?;
    Ok(d)
}

fn opt_vec3<'py>(py: Python<'py>, v: Option<Vector3<f64>>) -> Option<Bound<'py, PyArray1<f64>>> {
    v.map(|v| vector_to_py(py, v.as_slice()))
}

/// A classification as a dict (the Python layer wraps it in `kinestat.Classification`).
fn classification_dict<'py>(py: Python<'py>, c: &Classification) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("wrench", vector_to_py(py, c.wrench.to_vector().as_slice()))?;
    d.set_item("twist", vector_to_py(py, c.twist.to_vector().as_slice()))?;
    d.set_item("point", vector_to_py(py, c.wrench.point.coords.as_slice()))?;
    d.set_item("e3", c.e3)?;
    d.set_item("local", c.local)?;
    d.set_item("screw", c.screw)?;
    d.set_item("screw_a", c.screw_a)?;
    d.set_item("screw_b", c.screw_b)?;
    d.set_item("force_displacement_deg", c.force_displacement_deg)?;
    d.set_item("moment_rotation_deg", c.moment_rotation_deg)?;
    d.set_item("axes_deg", c.axes_deg)?;
    d.set_item("axes_distance", c.axes_distance)?;
    d.set_item("wrench_axis_distance", c.wrench_axis_distance)?;
    d.set_item("twist_axis_distance", c.twist_axis_distance)?;
    d.set_item("wrench_pitch", c.wrench_pitch)?;
    d.set_item("twist_pitch", c.twist_pitch)?;
    Ok(d)
}

fn report_dict<'py>(py: Python<'py>, s: &Synthesis, r: &Report) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("kind", kind_name(r.kind))?;
    d.set_item("arrangement", arrangement_name(r.arrangement))?;
    d.set_item("dof", r.dof)?;
    d.set_item("jacobian_cond", r.jacobian_cond)?;
    d.set_item("target_residual", r.target_residual)?;
    d.set_item("all_checks_hold", r.all_checks_hold)?;
    let checks = PyList::empty(py);
    for c in &r.checks {
        let cd = PyDict::new(py);
        cd.set_item("label", c.label)?;
        cd.set_item("holds", c.holds)?;
        cd.set_item("angle_deg", c.angle_deg)?;
        cd.set_item("distance", c.distance)?;
        cd.set_item(
            "classification",
            classification_dict(py, &c.classification)?,
        )?;
        checks.append(cd)?;
    }
    d.set_item("checks", checks)?;
    d.set_item(
        "joint_sym_eigenvalues",
        vector_to_py(py, r.joint_sym_eigenvalues.as_slice()),
    )?;
    d.set_item("min_joint_eigenvalue", r.min_joint_eigenvalue)?;
    d.set_item("stable", r.stable)?;
    d.set_item("kc_cartesian", sym_skew_dict(py, &r.kc_cartesian)?)?;
    d.set_item("kc_joint", sym_skew_dict(py, &r.kc_joint)?)?;
    d.set_item("non_conservative", r.non_conservative)?;
    d.set_item(
        "self_motion_stiffness",
        r.self_motion_stiffness
            .as_ref()
            .map(|m| matrix_to_py(py, m)),
    )?;
    d.set_item("wrench_pitch", s.target.wrench_pitch)?;
    d.set_item("twist_pitch", s.target.twist_pitch)?;
    d.set_item(
        "wrench_axis_offset",
        opt_vec3(py, s.target.wrench_axis_offset),
    )?;
    d.set_item(
        "twist_axis_offset",
        opt_vec3(py, s.target.twist_axis_offset),
    )?;
    Ok(d)
}

pub(crate) fn synthesis_dict<'py>(py: Python<'py>, full: &Full) -> PyResult<Bound<'py, PyDict>> {
    let (s, realised, report) = full;
    let d = PyDict::new(py);
    d.set_item("J", matrix_to_py(py, &s.j))?;
    d.set_item("point", vector_to_py(py, s.point.coords.as_slice()))?;
    d.set_item("Cp", matrix_to_py(py, &s.c_p.matrix))?;
    d.set_item("Kp", matrix_to_py(py, &s.k_p.matrix))?;
    d.set_item("Kc", matrix_to_py(py, &s.k_c.matrix))?;
    d.set_item("Cc", s.c_c.as_ref().map(|c| matrix_to_py(py, &c.matrix)))?;
    d.set_item("K", matrix_to_py(py, &realised.k.matrix))?;
    d.set_item("C", matrix_to_py(py, &realised.c.matrix))?;
    d.set_item("K_target", matrix_to_py(py, &s.target.stiffness.matrix))?;
    d.set_item("C_target", matrix_to_py(py, &s.target.compliance.matrix))?;
    d.set_item("kp", matrix_to_py(py, &s.kp_joint))?;
    d.set_item("kc", matrix_to_py(py, &s.kc_joint))?;
    d.set_item(
        "cc",
        realised.cc_joint.as_ref().map(|c| matrix_to_py(py, c)),
    )?;
    d.set_item("total", matrix_to_py(py, &realised.total_joint))?;
    d.set_item("report", report_dict(py, s, report)?)?;
    Ok(d)
}

/// Synthesise the control stiffness of `arm` at `q` for the target compliance; returns a dict of arrays and the
/// report (wrapped by `kinestat.synthesize`). The GIL is released during the computation.
#[pyfunction]
#[pyo3(signature = (arm, q, kp, cd, cr, kind="local", arrangement="parallel", wrench=None,
                    twist_axis_offset=None, wrench_point=None, tool_point=None, max_cond=1e4,
                    project_offset=false))]
#[allow(clippy::too_many_arguments)]
pub fn _synthesize<'py>(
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
    let s = py
        .detach(|| catch_panic(|| req.run_full(chain, &q)))
        .map_err(internal)?
        .or_raise()?;
    synthesis_dict(py, &s)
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

/// Copy a column-major nalgebra matrix into a row-major (C-order) slot of a batch buffer.
fn put<R: nalgebra::Dim, C: nalgebra::Dim, S: nalgebra::RawStorage<f64, R, C>>(
    slot: &mut [f64],
    m: &nalgebra::Matrix<f64, R, C, S>,
) {
    let cols = m.ncols();
    for i in 0..m.nrows() {
        for j in 0..cols {
            slot[i * cols + j] = m[(i, j)];
        }
    }
}

/// `synthesize` over `N` postures (`Q` of shape `(N, n)`), in parallel (rayon) with the GIL released.
///
/// Returns a dict of stacked arrays: `J (N,6,n)`, `Cp, Kp, Kc, K, C (N,6,6)`, `kc, total (N,n,n)`, `point (N,3)`,
/// per-posture report scalars `jacobian_cond, target_residual, min_joint_eigenvalue (N,)`,
/// `stable, all_checks_hold, non_conservative, ok (N,)` and `errors` (a list, `None` where `ok`).
/// `on_error="raise"` raises the first failing posture's exception (with its `index`); `"mask"` fills the
/// failed rows with NaN and reports them in `ok` / `errors`.
#[pyfunction]
#[pyo3(signature = (arm, qs, kp, cd, cr, kind="local", arrangement="parallel", wrench=None,
                    twist_axis_offset=None, wrench_point=None, tool_point=None, max_cond=1e4,
                    project_offset=false, on_error="raise"))]
#[allow(clippy::too_many_arguments)]
pub fn _synthesize_batch<'py>(
    py: Python<'py>,
    arm: &Bound<'py, PySerialChain>,
    qs: &Bound<'py, PyAny>,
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
) -> PyResult<Bound<'py, PyDict>> {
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
    let chain = &arm.get().chain;
    let n = chain.dof();
    let (count, flat) = rows(qs, "Q", n)?;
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
    // The heavy part: one synthesis per posture on the rayon pool, without the GIL (other Python threads run).
    // A panic in a worker is re-raised on this thread by rayon, and caught here.
    let results: Vec<Result<Full, IsotropyError>> = py
        .detach(|| {
            catch_panic(|| {
                flat.par_chunks(n.max(1))
                    .map(|q| req.run_full(chain, q))
                    .collect()
            })
        })
        .map_err(internal)?;
    if results.len() != count {
        return Err(internal("batch: result count differs from posture count"));
    }
    if raise_on_error {
        if let Some((index, e)) = results
            .iter()
            .enumerate()
            .find_map(|(i, r)| r.as_ref().err().map(|e| (i, e.clone())))
        {
            let err = isotropy_error(e);
            let value = err.value(py);
            value.setattr("index", index)?;
            if let Ok(details) = value.getattr("details") {
                details.set_item("index", index)?;
            }
            return Err(err);
        }
    }
    let nan = f64::NAN;
    let mut j = vec![nan; count * 6 * n];
    let mut six: [Vec<f64>; 5] = std::array::from_fn(|_| vec![nan; count * 36]);
    let mut kc = vec![nan; count * n * n];
    let mut total = vec![nan; count * n * n];
    let mut point = vec![nan; count * 3];
    let mut scalars: [Vec<f64>; 3] = std::array::from_fn(|_| vec![nan; count]);
    let mut flags: [Vec<bool>; 4] = std::array::from_fn(|_| vec![false; count]);
    let errors = PyList::empty(py);
    for (i, r) in results.iter().enumerate() {
        match r {
            Ok((s, realised, report)) => {
                put(&mut j[i * 6 * n..(i + 1) * 6 * n], &s.j);
                for (buf, m) in six.iter_mut().zip([
                    &s.c_p.matrix,
                    &s.k_p.matrix,
                    &s.k_c.matrix,
                    &realised.k.matrix,
                    &realised.c.matrix,
                ]) {
                    put(&mut buf[i * 36..(i + 1) * 36], m);
                }
                put(&mut kc[i * n * n..(i + 1) * n * n], &s.kc_joint);
                put(
                    &mut total[i * n * n..(i + 1) * n * n],
                    &realised.total_joint,
                );
                point[i * 3..(i + 1) * 3].copy_from_slice(s.point.coords.as_slice());
                scalars[0][i] = report.jacobian_cond;
                scalars[1][i] = report.target_residual;
                scalars[2][i] = report.min_joint_eigenvalue;
                flags[0][i] = report.stable;
                flags[1][i] = report.all_checks_hold;
                flags[2][i] = report.non_conservative;
                flags[3][i] = true;
                errors.append(py.None())?;
            }
            Err(e) => errors.append(e.to_string())?,
        }
    }
    let d = PyDict::new(py);
    d.set_item("J", array3(py, j, (count, 6, n))?)?;
    let [cp, kp_c, kc_c, k, c] = six;
    for (name, buf) in [("Cp", cp), ("Kp", kp_c), ("Kc", kc_c), ("K", k), ("C", c)] {
        d.set_item(name, array3(py, buf, (count, 6, 6))?)?;
    }
    d.set_item("kc", array3(py, kc, (count, n, n))?)?;
    d.set_item("total", array3(py, total, (count, n, n))?)?;
    let point = Array2::from_shape_vec((count, 3), point)
        .map_err(|e| internal(format!("batch array shape: {e}")))?;
    d.set_item("point", PyArray2::from_owned_array(py, point))?;
    let [cond, residual, min_eig] = scalars;
    for (name, buf) in [
        ("jacobian_cond", cond),
        ("target_residual", residual),
        ("min_joint_eigenvalue", min_eig),
    ] {
        d.set_item(name, PyArray1::from_owned_array(py, Array1::from(buf)))?;
    }
    let [stable, all_hold, non_cons, ok] = flags;
    for (name, buf) in [
        ("stable", stable),
        ("all_checks_hold", all_hold),
        ("non_conservative", non_cons),
        ("ok", ok),
    ] {
        d.set_item(name, PyArray1::from_owned_array(py, Array1::from(buf)))?;
    }
    d.set_item("errors", errors)?;
    d.set_item("kind", kind_name(req.kind))?;
    d.set_item("arrangement", arrangement_name(req.arrangement))?;
    Ok(d)
}

/// Classify the compliance `c` `(6, 6)` (referred to `point`, default the origin) for the wrench `w` `(6,)`
/// (referred to `wrench_point`, default `point`): which kinds of isotropy hold, with the angles and distances.
#[pyfunction]
#[pyo3(signature = (c, w, point=None, wrench_point=None, angle_tol_deg=None, distance_tol=None))]
pub fn _classify<'py>(
    py: Python<'py>,
    c: &Bound<'py, PyAny>,
    w: &Bound<'py, PyAny>,
    point: Option<&Bound<'py, PyAny>>,
    wrench_point: Option<&Bound<'py, PyAny>>,
    angle_tol_deg: Option<f64>,
    distance_tol: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let p = point
        .map(|p| point3(p, "point"))
        .transpose()?
        .unwrap_or_else(Point3::origin);
    let wp = wrench_point
        .map(|p| point3(p, "wrench_point"))
        .transpose()?
        .unwrap_or(p);
    let compliance = Compliance::new(matrix6(c, "C")?, p);
    let wrench = Wrench::from_vector(&vector6(w, "w")?, wp);
    let defaults = ClassifyParams::default();
    let params = ClassifyParams {
        angle_tol_deg: angle_tol_deg.unwrap_or(defaults.angle_tol_deg),
        distance_tol: distance_tol.unwrap_or(defaults.distance_tol),
        ..defaults
    };
    let v = guard(|| classify_rs(&compliance, &wrench, &params).or_raise())?;
    let d = classification_dict(py, &v)?;
    d.set_item("angle_tol_deg", params.angle_tol_deg)?;
    d.set_item("distance_tol", params.distance_tol)?;
    Ok(d)
}

/// For the test suite only: panic deliberately (`where_` = `"gil"`: while holding the GIL; `"pool"`: in a
/// rayon worker with the GIL released), to check that a panic surfaces as `kinestat.InternalError`.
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

/// The fixed-size fast path (`isocomp::synthesis::Synthesizer`, 6-DoF arms, local isotropy) for `_synthesize_fast`
/// and `_synthesize_fast_batch`.
fn fast_synthesizer(
    chain: &SerialChain,
    kp: &Bound<'_, PyAny>,
    cd: f64,
    cr: f64,
    arrangement: &str,
    tool_point: Option<&Bound<'_, PyAny>>,
    max_cond: f64,
) -> PyResult<isocomp::synthesis::Synthesizer> {
    let arrangement = parse_arrangement(arrangement)?;
    // FastSynthesizer keeps its 6-DoF contract (isocomp's Synthesizer also takes other joint counts).
    if chain.dof() != 6 {
        return Err(dimension("arm joints", &[Some(6)], &[chain.dof()]));
    }
    let kp = joint_stiffness(kp, chain.dof())?;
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
        ..SynthesisParams::default()
    };
    let target = Target::local(cd, cr).with_tool_point(tool_point);
    isocomp::synthesis::Synthesizer::new(chain, &kp, &target, arrangement, &params).or_raise()
}

/// The fast synthesizer (`isocomp::synthesis::Synthesizer`, 6-DoF arm, local isotropy), validated once: then
/// `synthesize(q)` per posture (no re-validation, no chain copy) or `synthesize_batch(Q, outputs)`. The
/// `_synthesize_fast*` functions build one per call.
#[pyclass(name = "FastSynthesizer", module = "kinestat._native", frozen)]
pub struct PyFastSynthesizer {
    inner: isocomp::synthesis::Synthesizer,
    /// `(cd, cr, arrangement, max_cond)` for the repr.
    summary: (f64, f64, &'static str, f64),
}

#[pymethods]
impl PyFastSynthesizer {
    #[new]
    #[pyo3(signature = (arm, kp, cd, cr, arrangement="parallel", tool_point=None, max_cond=1e4))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        arm: &Bound<'_, PySerialChain>,
        kp: &Bound<'_, PyAny>,
        cd: f64,
        cr: f64,
        arrangement: &str,
        tool_point: Option<&Bound<'_, PyAny>>,
        max_cond: f64,
    ) -> PyResult<Self> {
        let inner = fast_synthesizer(
            &arm.get().chain,
            kp,
            cd,
            cr,
            arrangement,
            tool_point,
            max_cond,
        )?;
        let arrangement = match inner.arrangement() {
            Arrangement::Parallel => "parallel",
            Arrangement::Serial => "serial",
        };
        Ok(Self {
            inner,
            summary: (cd, cr, arrangement, max_cond),
        })
    }

    /// One posture: a dict of the `outputs` among `J, Cp, Kp, Kc, kc (6, 6)` (all by default; each array
    /// costs a numpy allocation, about 0.2 µs) and `cond_frobenius`
    /// (`‖J‖_F ‖J⁻¹‖_F ≥ cond₂(J)`).
    #[pyo3(signature = (q, outputs=None))]
    fn synthesize<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        outputs: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let wanted = match outputs {
            Some(o) => wanted_outputs_of(o)?,
            None => [true; 5],
        };
        fast_single(py, &self.inner, q, wanted)
    }

    /// `N` postures (`Q (N, 6)`), rayon with the GIL released: see `_synthesize_fast_batch`. `out` may map
    /// output names to the caller's float64 C-contiguous `(N, 6, 6)` arrays, written in place and returned.
    #[pyo3(signature = (qs, outputs=vec!["kc".to_string()], out=None))]
    fn synthesize_batch<'py>(
        &self,
        py: Python<'py>,
        qs: &Bound<'py, PyAny>,
        outputs: Vec<String>,
        out: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        fast_batch(py, &self.inner, qs, outputs, out)
    }

    fn __repr__(&self) -> String {
        let (cd, cr, arrangement, max_cond) = self.summary;
        format!(
            "FastSynthesizer(cd={cd:?}, cr={cr:?}, arrangement='{arrangement}', max_cond={max_cond:?})"
        )
    }
}

/// `synthesize` of a built synthesizer, as the dict of `_synthesize_fast`.
fn fast_single<'py>(
    py: Python<'py>,
    fast: &isocomp::synthesis::Synthesizer,
    q: &Bound<'py, PyAny>,
    wanted: [bool; 5],
) -> PyResult<Bound<'py, PyDict>> {
    let q = vector(q, "q", Some(6))?;
    let s = catch_panic(|| fast.synthesize(&q))
        .map_err(internal)?
        .or_raise()?;
    // The call is a few microseconds of Python objects around a sub-microsecond synthesis: interned keys
    // (no new string per call) and numpy-owned arrays filled by one copy (no Rust-owned base object).
    let keys = [
        pyo3::intern!(py, "J"),
        pyo3::intern!(py, "Cp"),
        pyo3::intern!(py, "Kp"),
        pyo3::intern!(py, "Kc"),
        pyo3::intern!(py, "kc"),
    ];
    let d = PyDict::new(py);
    let matrices = [
        s.j.as_slice(),
        s.c_p.matrix.as_slice(),
        s.k_p.matrix.as_slice(),
        s.k_c.matrix.as_slice(),
        s.kc_joint.as_slice(),
    ];
    for ((key, m), w) in keys.iter().zip(matrices).zip(wanted) {
        if w {
            // Column-major storage seen with Fortran strides, copied into a C-order numpy array.
            let view =
                ArrayView2::from_shape((6, 6).f(), m).map_err(|e| internal(e.to_string()))?;
            d.set_item(key, PyArray2::from_array(py, &view))?;
        }
    }
    d.set_item(pyo3::intern!(py, "cond_frobenius"), s.cond)?;
    Ok(d)
}

/// `out[name]`, a caller's array for a batch output: float64, shape `(count, 6, 6)` (checked here; writeable and
/// C-contiguous when it is borrowed).
fn out_array<'py>(
    a: &Bound<'py, PyAny>,
    name: &str,
    count: usize,
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    let arr = a.cast::<PyArray3<f64>>().map_err(|_| {
        invalid_input(
            "out",
            format!("out[{name:?}] must be a float64 numpy array of shape (N, 6, 6)"),
        )
    })?;
    if arr.shape() != [count, 6, 6] {
        return Err(dimension(
            "out",
            &[Some(count), Some(6), Some(6)],
            arr.shape(),
        ));
    }
    Ok(arr.clone())
}

/// A new `(count, 6, 6)` float64 array from `numpy.empty`: the batch writes every entry (NaN for a refused
/// posture), so zeroing it first (`zeros`: a memset of 288 bytes per posture and output, 12 % of a four-output
/// call, measured with `perf`) would be wasted.
fn empty_batch_output(py: Python<'_>, count: usize) -> PyResult<Bound<'_, PyArray3<f64>>> {
    let a = py
        .import(pyo3::intern!(py, "numpy"))?
        .getattr(pyo3::intern!(py, "empty"))?
        .call1(((count, 6, 6),))?;
    Ok(a.cast_into::<PyArray3<f64>>()?)
}

/// The names of the fast path's matrices, in the order of `isocomp::synthesis::BatchOutputs`.
const FAST_OUTPUTS: [&str; 5] = ["J", "Cp", "Kp", "Kc", "kc"];

/// [`wanted_outputs`] of a Python sequence of names, read in place (no list or strings built per call: a
/// control loop's call is otherwise dominated by them). `InvalidInputError` for a string, a non-iterable, or a
/// name not in [`FAST_OUTPUTS`].
fn wanted_outputs_of(outputs: &Bound<'_, PyAny>) -> PyResult<[bool; 5]> {
    let bad = || {
        invalid_input(
            "outputs",
            format!("outputs: expected a sequence of names from {FAST_OUTPUTS:?}"),
        )
    };
    if outputs.cast::<pyo3::types::PyString>().is_ok() {
        return Err(bad());
    }
    let mut wanted = [false; 5];
    for item in outputs.try_iter().map_err(|_| bad())? {
        let item = item?;
        let name = item
            .cast::<pyo3::types::PyString>()
            .map_err(|_| bad())?
            .to_cow()?;
        wanted[output_index(&name)?] = true;
    }
    Ok(wanted)
}

/// Which of [`FAST_OUTPUTS`] are named in `outputs` (`InvalidInputError` for any other name).
fn wanted_outputs(outputs: &[String]) -> PyResult<[bool; 5]> {
    let mut wanted = [false; 5];
    for o in outputs {
        wanted[output_index(o)?] = true;
    }
    Ok(wanted)
}

/// The position of `name` in [`FAST_OUTPUTS`] (`InvalidInputError` for any other name).
fn output_index(name: &str) -> PyResult<usize> {
    FAST_OUTPUTS.iter().position(|n| *n == name).ok_or_else(|| {
        invalid_input(
            "outputs",
            format!("output {name:?}: expected any of {FAST_OUTPUTS:?}"),
        )
    })
}

/// Fast path, one posture (6-DoF arm, local isotropy): a dict of `J, Cp, Kp, Kc, kc (6, 6)` and
/// `cond_frobenius` (`‖J‖_F ‖J⁻¹‖_F ≥ cond₂(J)`). Errors as `_synthesize`.
#[pyfunction]
#[pyo3(signature = (arm, q, kp, cd, cr, arrangement="parallel", tool_point=None, max_cond=1e4))]
#[allow(clippy::too_many_arguments)]
pub fn _synthesize_fast<'py>(
    py: Python<'py>,
    arm: &Bound<'py, PySerialChain>,
    q: &Bound<'py, PyAny>,
    kp: &Bound<'py, PyAny>,
    cd: f64,
    cr: f64,
    arrangement: &str,
    tool_point: Option<&Bound<'py, PyAny>>,
    max_cond: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let chain = &arm.get().chain;
    let fast = fast_synthesizer(chain, kp, cd, cr, arrangement, tool_point, max_cond)?;
    fast_single(py, &fast, q, [true; 5])
}

/// Fast path over `N` postures (`Q (N, 6)`), rayon with the GIL released, structure-of-arrays: only the
/// arrays named in `outputs` (any of `"J", "Cp", "Kp", "Kc", "kc"`) are computed and returned, `(N, 6, 6)`
/// each, NaN rows for refused postures; plus `ok (N,)`, `cond_frobenius (N,)` (NaN where refused) and
/// `errors`, a list of `(index, message)` for the refused postures only.
#[pyfunction]
#[pyo3(signature = (arm, qs, kp, cd, cr, arrangement="parallel", tool_point=None, max_cond=1e4,
                    outputs=vec!["kc".to_string()]))]
#[allow(clippy::too_many_arguments)]
pub fn _synthesize_fast_batch<'py>(
    py: Python<'py>,
    arm: &Bound<'py, PySerialChain>,
    qs: &Bound<'py, PyAny>,
    kp: &Bound<'py, PyAny>,
    cd: f64,
    cr: f64,
    arrangement: &str,
    tool_point: Option<&Bound<'py, PyAny>>,
    max_cond: f64,
    outputs: Vec<String>,
) -> PyResult<Bound<'py, PyDict>> {
    let chain = &arm.get().chain;
    let fast = fast_synthesizer(chain, kp, cd, cr, arrangement, tool_point, max_cond)?;
    fast_batch(py, &fast, qs, outputs, None)
}

/// `synthesize_batch_into` of a built synthesizer, as the dict of `_synthesize_fast_batch`.
fn fast_batch<'py>(
    py: Python<'py>,
    fast: &isocomp::synthesis::Synthesizer,
    qs: &Bound<'py, PyAny>,
    outputs: Vec<String>,
    out: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let wanted = wanted_outputs(&outputs)?;
    // The postures are read in place when `Q` is C-contiguous (no copy of the batch).
    with_rows(qs, "Q", 6, |count, flat| {
        fast_batch_on(py, fast, count, flat, wanted, out)
    })?
}

/// [`fast_batch`] on `count` checked postures (`flat`, row-major).
fn fast_batch_on<'py>(
    py: Python<'py>,
    fast: &isocomp::synthesis::Synthesizer,
    count: usize,
    flat: &[f64],
    wanted: [bool; 5],
    out: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    // The outputs are numpy arrays written in place with the GIL released: the caller's (`out`, reused from
    // call to call, so no fresh pages to fault in) or new ones from `numpy.empty`.
    let mut arrays: Vec<Option<Bound<'py, PyArray3<f64>>>> = Vec::with_capacity(5);
    for (name, w) in FAST_OUTPUTS.iter().zip(wanted) {
        let given = match out {
            Some(d) if w => d.get_item(*name)?,
            _ => None,
        };
        arrays.push(match given {
            _ if !w => None,
            Some(a) => Some(out_array(&a, name, count)?),
            None => Some(empty_batch_output(py, count)?),
        });
    }
    let mut guards = Vec::with_capacity(5);
    for (a, name) in arrays.iter().zip(FAST_OUTPUTS) {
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
    for (g, name) in guards.iter_mut().zip(FAST_OUTPUTS) {
        slices.push(match g {
            Some(g) => g
                .as_slice_mut()
                .map_err(|_| invalid_input("out", format!("out[{name:?}] must be C-contiguous")))?,
            None => &mut [],
        });
    }
    let [j, cp, kpc, kc, kcj]: [&mut [f64]; 5] = slices
        .try_into()
        .map_err(|_| internal("five batch outputs"))?;
    let out = isocomp::synthesis::BatchOutputs {
        jacobian: j,
        c_p: cp,
        k_p: kpc,
        k_c: kc,
        kc_joint: kcj,
    };
    let (mut ok, mut cond) = (vec![false; count], vec![0.0; count]);
    let status = isocomp::synthesis::BatchStatus {
        ok: &mut ok,
        cond: &mut cond,
    };
    let refused = py
        .detach(|| catch_panic(|| fast.synthesize_batch_into(flat, out, status)))
        .map_err(internal)?
        .or_raise()?;
    // NaN where refused (the refusal's condition number is in its error).
    for (c, accepted) in cond.iter_mut().zip(&ok) {
        if !accepted {
            *c = f64::NAN;
        }
    }
    drop(guards);
    let d = PyDict::new(py);
    for (name, a) in FAST_OUTPUTS.iter().zip(arrays) {
        if let Some(a) = a {
            d.set_item(*name, a)?;
        }
    }
    let errors = PyList::empty(py);
    for (i, e) in &refused {
        errors.append((*i, e.to_string()))?;
    }
    d.set_item("ok", PyArray1::from_owned_array(py, Array1::from(ok)))?;
    d.set_item(
        "cond_frobenius",
        PyArray1::from_owned_array(py, Array1::from(cond)),
    )?;
    d.set_item("errors", errors)?;
    Ok(d)
}

/// Add the isocomp functions to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_synthesize, m)?)?;
    m.add_function(wrap_pyfunction!(_synthesize_batch, m)?)?;
    m.add_function(wrap_pyfunction!(_synthesize_fast, m)?)?;
    m.add_function(wrap_pyfunction!(_synthesize_fast_batch, m)?)?;
    m.add_class::<PyFastSynthesizer>()?;
    m.add_function(wrap_pyfunction!(_classify, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_for_tests, m)?)?;
    Ok(())
}
