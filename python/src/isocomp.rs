//! Bindings of `isocomp`: the conversion of its errors, the names of its kinds and arrangements, the report of a
//! synthesis as a dict, and the classification of a compliance for a wrench (Verotti et al. 2016 Table 1). The
//! synthesis itself is in [`crate::synthesis`].

use crate::convert::{as_f64_array, dmatrix, matrix6, point3, vector, vector6};
use crate::errors::{
    core_dimension_mismatch, core_non_finite, guard, invalid_input, raise, screw_error, ErrorClass,
    OrRaise,
};
use isocomp::classify::{classify as classify_rs, Classification, ClassifyParams};
use isocomp::mapping::JointStiffness;
use isocomp::synthesis::{Arrangement, IsotropyKind, Report, SymSkew, Synthesis};
use isocomp::IsotropyError;
use nalgebra::{Point3, Vector3};
use numpy::{PyArray1, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use screw_core::names::UnknownName;
use screw_core::{Compliance, Wrench};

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
                ("isotropy_kind", kind.name().into()),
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

/// `kind` as an [`IsotropyKind`] (its `FromStr`: any ASCII case, `_` for `-`); `InvalidInputError` otherwise.
pub(crate) fn parse_kind(s: &str) -> PyResult<IsotropyKind> {
    s.parse()
        .map_err(|e: UnknownName| invalid_input("kind", e.to_string()))
}

/// `arrangement` as an [`Arrangement`] (its `FromStr`); `InvalidInputError` otherwise.
pub(crate) fn parse_arrangement(s: &str) -> PyResult<Arrangement> {
    s.parse()
        .map_err(|e: UnknownName| invalid_input("arrangement", e.to_string()))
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

fn sym_skew_dict<'py>(py: Python<'py>, s: &SymSkew) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item(pyo3::intern!(py, "norm"), s.norm)?;
    d.set_item(pyo3::intern!(py, "sym_norm"), s.sym_norm)?;
    d.set_item(pyo3::intern!(py, "skew_norm"), s.skew_norm)?;
    d.set_item(pyo3::intern!(py, "relative_skew"), s.relative_skew())?;
    Ok(d)
}

fn opt_vec3<'py>(py: Python<'py>, v: Option<Vector3<f64>>) -> Option<Bound<'py, PyArray1<f64>>> {
    v.map(|v| PyArray1::from_slice(py, v.as_slice()))
}

/// A classification as a dict (the Python layer wraps it in `kinestat.Classification`). The report builds eight
/// of these dicts per access: interned keys and numpy-owned arrays keep that to a few microseconds.
fn classification_dict<'py>(py: Python<'py>, c: &Classification) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item(
        pyo3::intern!(py, "wrench"),
        PyArray1::from_slice(py, c.wrench.to_vector().as_slice()),
    )?;
    d.set_item(
        pyo3::intern!(py, "twist"),
        PyArray1::from_slice(py, c.twist.to_vector().as_slice()),
    )?;
    d.set_item(
        pyo3::intern!(py, "point"),
        PyArray1::from_slice(py, c.wrench.point.coords.as_slice()),
    )?;
    d.set_item(pyo3::intern!(py, "e3"), c.e3)?;
    d.set_item(pyo3::intern!(py, "local"), c.local)?;
    d.set_item(pyo3::intern!(py, "screw"), c.screw)?;
    d.set_item(pyo3::intern!(py, "screw_a"), c.screw_a)?;
    d.set_item(pyo3::intern!(py, "screw_b"), c.screw_b)?;
    d.set_item(
        pyo3::intern!(py, "force_displacement_deg"),
        c.force_displacement_deg,
    )?;
    d.set_item(
        pyo3::intern!(py, "moment_rotation_deg"),
        c.moment_rotation_deg,
    )?;
    d.set_item(pyo3::intern!(py, "axes_deg"), c.axes_deg)?;
    d.set_item(pyo3::intern!(py, "axes_distance"), c.axes_distance)?;
    d.set_item(
        pyo3::intern!(py, "wrench_axis_distance"),
        c.wrench_axis_distance,
    )?;
    d.set_item(
        pyo3::intern!(py, "twist_axis_distance"),
        c.twist_axis_distance,
    )?;
    d.set_item(pyo3::intern!(py, "wrench_pitch"), c.wrench_pitch)?;
    d.set_item(pyo3::intern!(py, "twist_pitch"), c.twist_pitch)?;
    Ok(d)
}

/// The report `r` of the synthesis `s` as a dict (the screw data are the resolved target's).
pub(crate) fn report_dict<'py>(
    py: Python<'py>,
    s: &Synthesis,
    r: &Report,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item(pyo3::intern!(py, "kind"), r.kind.name())?;
    d.set_item(pyo3::intern!(py, "arrangement"), r.arrangement.name())?;
    d.set_item(pyo3::intern!(py, "dof"), r.dof)?;
    d.set_item(pyo3::intern!(py, "jacobian_cond"), r.jacobian_cond)?;
    d.set_item(pyo3::intern!(py, "target_residual"), r.target_residual)?;
    d.set_item(pyo3::intern!(py, "all_checks_hold"), r.all_checks_hold)?;
    let checks = PyList::empty(py);
    for c in &r.checks {
        let cd = PyDict::new(py);
        cd.set_item(pyo3::intern!(py, "label"), c.label)?;
        cd.set_item(pyo3::intern!(py, "holds"), c.holds)?;
        cd.set_item(pyo3::intern!(py, "angle_deg"), c.angle_deg)?;
        cd.set_item(pyo3::intern!(py, "distance"), c.distance)?;
        cd.set_item(
            pyo3::intern!(py, "classification"),
            classification_dict(py, &c.classification)?,
        )?;
        checks.append(cd)?;
    }
    d.set_item(pyo3::intern!(py, "checks"), checks)?;
    d.set_item(
        pyo3::intern!(py, "joint_sym_eigenvalues"),
        PyArray1::from_slice(py, r.joint_sym_eigenvalues.as_slice()),
    )?;
    d.set_item(
        pyo3::intern!(py, "min_joint_eigenvalue"),
        r.min_joint_eigenvalue,
    )?;
    d.set_item(pyo3::intern!(py, "stable"), r.stable)?;
    d.set_item(
        pyo3::intern!(py, "kc_cartesian"),
        sym_skew_dict(py, &r.kc_cartesian)?,
    )?;
    d.set_item(
        pyo3::intern!(py, "kc_joint"),
        sym_skew_dict(py, &r.kc_joint)?,
    )?;
    d.set_item(pyo3::intern!(py, "non_conservative"), r.non_conservative)?;
    d.set_item(
        pyo3::intern!(py, "self_motion_stiffness"),
        r.self_motion_stiffness
            .as_ref()
            .map(|m| crate::convert::matrix_to_py(py, m)),
    )?;
    d.set_item(pyo3::intern!(py, "wrench_pitch"), s.target.wrench_pitch)?;
    d.set_item(pyo3::intern!(py, "twist_pitch"), s.target.twist_pitch)?;
    d.set_item(
        pyo3::intern!(py, "wrench_axis_offset"),
        opt_vec3(py, s.target.wrench_axis_offset),
    )?;
    d.set_item(
        pyo3::intern!(py, "twist_axis_offset"),
        opt_vec3(py, s.target.twist_axis_offset),
    )?;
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

/// Add the isocomp functions to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_classify, m)?)?;
    Ok(())
}
