//! Bindings of the real-arm parts of `isocomp::impedance`: the controller with null space and inertia-aware
//! damping, task-space inertia and damping design, the orientation laws compared, SPD interpolation and the
//! energy tank. `kinestat/impedance.py` re-exports them as `ks.impedance.*`.
//!
//! Twists and wrenches are linear-first (6,), matrices float64 numpy arrays; `M` is the joint-space inertia
//! from the user's dynamics library (Pinocchio's `crba`, MuJoCo's `mj_fullM`).

use crate::convert::{
    dmatrix, isometry, matrix3, matrix6, matrix_to_py, read_only, rotation3, vector, vector3,
    vector_to_py,
};
use crate::errors::invalid_input;
use crate::impedance::{body_twist, sensed, OrRaiseImpedance, PyImpedanceController};
use isocomp::impedance::{
    damping_constant_ratio, damping_double_diagonalization, null_space_projector, quaternion_error,
    spd_interpolate, task_space_inertia, ArmImpedanceController, ArmWorkspace, ControlInput,
    EnergyTank, MovingFrame, NullSpaceTask, OrientationErrorKind, OrientationLaw, SpdInterpolation,
    TaskDamping,
};
use nalgebra::{DMatrix, Matrix3, Matrix6, Matrix6xX, Quaternion, UnitQuaternion, Vector6};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use std::sync::Mutex;

/// `"log-euclidean"` / `"affine-invariant"` → the Rust enum.
pub(crate) fn spd_method(method: &str) -> PyResult<SpdInterpolation> {
    match method {
        "log-euclidean" => Ok(SpdInterpolation::LogEuclidean),
        "affine-invariant" => Ok(SpdInterpolation::AffineInvariant),
        other => Err(invalid_input(
            "method",
            format!("method must be 'log-euclidean' or 'affine-invariant', got {other:?}"),
        )),
    }
}

fn jacobian(obj: &Bound<'_, PyAny>) -> PyResult<Matrix6xX<f64>> {
    let j = dmatrix(obj, "J", Some(6), None)?;
    Ok(Matrix6xX::from_column_slice(j.as_slice()))
}

fn optional_matrix(
    obj: Option<&Bound<'_, PyAny>>,
    what: &str,
    n: usize,
) -> PyResult<Option<DMatrix<f64>>> {
    match obj {
        Some(o) if !o.is_none() => Ok(Some(dmatrix(o, what, Some(n), Some(n))?)),
        _ => Ok(None),
    }
}

/// The spatial impedance controller for a real arm: eq. 41 of Fasse & Broenink 1997 (an `ImpedanceController`),
/// inertia-aware damping and a null-space task.
///
/// `ArmImpedanceController(controller, null_space_stiffness=None, null_space_damping=None, rest=None,
/// task_damping=None, damping_ratio=1.0, regularisation=1e-4)`: the null-space task
/// `τ_0 = −K_n (q − q_rest) − D_n q̇` (diagonal, (n,) each; `rest` defaults to zeros) projected with
/// `I − Jᵀ J^{#ᵀ}` (kinematic without `M`, dynamically consistent with it); `task_damping` `"double"` (double
/// diagonalisation, `damping_ratio` a float or (6,) per principal direction in ascending frequency) or
/// `"constant"` (`D = 2ζ (K # Λ)`, the matrix geometric mean), which then needs `M` at every call.
#[pyclass(name = "ArmImpedanceController", module = "kinestat._native", frozen)]
pub struct PyArmImpedanceController {
    inner: ArmImpedanceController,
    ws: Mutex<ArmWorkspace>,
}

#[pymethods]
impl PyArmImpedanceController {
    #[new]
    #[pyo3(signature = (controller, null_space_stiffness=None, null_space_damping=None, rest=None, task_damping=None, damping_ratio=None, regularisation=1e-4))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        controller: &PyImpedanceController,
        null_space_stiffness: Option<&Bound<'_, PyAny>>,
        null_space_damping: Option<&Bound<'_, PyAny>>,
        rest: Option<&Bound<'_, PyAny>>,
        task_damping: Option<&str>,
        damping_ratio: Option<&Bound<'_, PyAny>>,
        regularisation: f64,
    ) -> PyResult<Self> {
        let n = controller.inner.chain().dof();
        let (ks, ds, r) = (
            null_space_stiffness.filter(|b| !b.is_none()),
            null_space_damping.filter(|b| !b.is_none()),
            rest.filter(|b| !b.is_none()),
        );
        let ns = if ks.is_some() || ds.is_some() {
            let get = |o: Option<&Bound<'_, PyAny>>, what: &str| -> PyResult<Vec<f64>> {
                match o {
                    Some(o) => vector(o, what, Some(n)),
                    None => Ok(vec![0.0; n]),
                }
            };
            Some(
                NullSpaceTask::new(
                    get(r, "rest")?,
                    get(ks, "null_space_stiffness")?,
                    get(ds, "null_space_damping")?,
                )
                .or_raise()?,
            )
        } else {
            None
        };
        let zeta = |z: Option<&Bound<'_, PyAny>>| -> PyResult<Vector6<f64>> {
            match z.filter(|b| !b.is_none()) {
                None => Ok(Vector6::repeat(1.0)),
                Some(o) => match o.extract::<f64>() {
                    Ok(x) => Ok(Vector6::repeat(x)),
                    Err(_) => crate::convert::vector6(o, "damping_ratio"),
                },
            }
        };
        let td = match task_damping {
            None => None,
            Some("double") => Some(TaskDamping::DoubleDiagonalization(zeta(damping_ratio)?)),
            Some("constant") => {
                let z = match damping_ratio.filter(|b| !b.is_none()) {
                    None => 1.0,
                    Some(o) => o.extract::<f64>().map_err(|_| {
                        invalid_input(
                            "damping_ratio",
                            "task_damping='constant' takes one damping ratio (a float)",
                        )
                    })?,
                };
                Some(TaskDamping::ConstantRatio(z))
            }
            Some(other) => {
                return Err(invalid_input(
                    "task_damping",
                    format!("task_damping must be None, 'double' or 'constant', got {other:?}"),
                ))
            }
        };
        let inner = ArmImpedanceController::new(controller.inner.clone(), ns, td, regularisation)
            .or_raise()?;
        let ws = Mutex::new(inner.workspace());
        Ok(Self { inner, ws })
    }

    /// The number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.controller().chain().dof()
    }

    /// The relative regularisation `ρ_rel` of `J M⁻¹ Jᵀ`.
    #[getter]
    fn regularisation(&self) -> f64 {
        self.inner.regularisation()
    }

    /// One tick: `τ = τ_41 − Jᵀ D(q)(V_r − V_v) + (I − Jᵀ J^{#ᵀ}) τ_0`, shape (n,). `M` (n×n) is the
    /// joint-space inertia `M(q)`; without it the null space uses the kinematic pseudo-inverse.
    #[pyo3(signature = (q, qdot, H_v, v_v=None, M=None, sensed_wrench=None, gravity=None, friction=None))]
    #[allow(non_snake_case, clippy::too_many_arguments)]
    fn torque<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qdot: &Bound<'py, PyAny>,
        H_v: &Bound<'py, PyAny>,
        v_v: Option<&Bound<'py, PyAny>>,
        M: Option<&Bound<'py, PyAny>>,
        sensed_wrench: Option<&Bound<'py, PyAny>>,
        gravity: Option<&Bound<'py, PyAny>>,
        friction: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let t = self.tick(py, q, qdot, H_v, v_v, M, sensed_wrench, gravity, friction)?;
        // The caller's own (writeable) copy of the tick's read-only `tau`.
        let tau = t.tau.bind(py).call_method0(pyo3::intern!(py, "copy"))?;
        Ok(tau.cast_into::<PyArray1<f64>>()?)
    }

    /// The tick with what it computed, an [`ImpedanceTick`](PyImpedanceTick): `tau` (n,),
    /// `null_space_torque` (n,), `task_inertia` (6×6), `task_damping` (6×6), `jacobian` (6×n), `tool_pose`
    /// (4×4), `tool_velocity` (6,) and `task_damping_wrench` (6,) (world axes at the tool point).
    #[pyo3(signature = (q, qdot, H_v, v_v=None, M=None, sensed_wrench=None, gravity=None, friction=None))]
    #[allow(non_snake_case, clippy::too_many_arguments)]
    fn tick<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qdot: &Bound<'py, PyAny>,
        H_v: &Bound<'py, PyAny>,
        v_v: Option<&Bound<'py, PyAny>>,
        M: Option<&Bound<'py, PyAny>>,
        sensed_wrench: Option<&Bound<'py, PyAny>>,
        gravity: Option<&Bound<'py, PyAny>>,
        friction: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<PyImpedanceTick> {
        let n = self.dof();
        let q = vector(q, "q", Some(n))?;
        let qdot = vector(qdot, "qdot", Some(n))?;
        let virt = MovingFrame::new(isometry(H_v, "H_v")?, body_twist(v_v, "v_v")?);
        let m = optional_matrix(M, "M", n)?;
        let opt = |o: Option<&Bound<'py, PyAny>>, what: &str| -> PyResult<Option<Vec<f64>>> {
            match o {
                Some(o) if !o.is_none() => Ok(Some(vector(o, what, Some(n))?)),
                _ => Ok(None),
            }
        };
        let grav = opt(gravity, "gravity")?;
        let fric = opt(friction, "friction")?;
        let input = ControlInput {
            q: &q,
            qdot: &qdot,
            virtual_frame: virt,
            sensed_wrench: sensed(sensed_wrench)?,
            gravity_compensation: grav.as_deref(),
            friction_compensation: fric.as_deref(),
        };
        let mut tau = vec![0.0; n];
        let mut ws = self.ws.lock().unwrap_or_else(|e| e.into_inner());
        let report = self
            .inner
            .torque_into(&input, m.as_ref(), &mut ws, &mut tau)
            .or_raise()?;
        Ok(PyImpedanceTick {
            tau: read_only(vector_to_py(py, &tau))?,
            null_space_torque: read_only(vector_to_py(py, ws.null_space_torque().as_slice()))?,
            task_inertia: read_only(matrix_to_py(py, ws.task_inertia()))?,
            task_damping: read_only(matrix_to_py(py, ws.task_damping()))?,
            jacobian: read_only(matrix_to_py(py, ws.jacobian()))?,
            tool_pose: read_only(matrix_to_py(
                py,
                &report.base.world_from_tool.to_homogeneous(),
            ))?,
            tool_velocity: read_only(vector_to_py(
                py,
                report.base.tool_velocity.to_vector().as_slice(),
            ))?,
            task_damping_wrench: read_only(vector_to_py(
                py,
                report.task_damping_wrench.to_vector().as_slice(),
            ))?,
        })
    }

    /// The damping design at `q` for `H_v` and `M`, a [`DampingDesign`](PyDampingDesign): `matrix` (6×6),
    /// `natural_frequencies` (6,, ascending, rad/s) and `modes` (6×6, mass-normalised principal directions as
    /// columns).
    #[pyo3(signature = (q, H_v, M))]
    #[allow(non_snake_case)]
    fn damping_design<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        H_v: &Bound<'py, PyAny>,
        M: &Bound<'py, PyAny>,
    ) -> PyResult<PyDampingDesign> {
        let n = self.dof();
        let q = vector(q, "q", Some(n))?;
        let m = dmatrix(M, "M", Some(n), Some(n))?;
        let d = self
            .inner
            .damping_design(&q, &isometry(H_v, "H_v")?, &m)
            .or_raise()?;
        design_dict(py, &d)
    }

    fn __repr__(&self) -> String {
        let td = match self.inner.task_damping() {
            None => "None".to_owned(),
            Some(TaskDamping::DoubleDiagonalization(z)) => format!("'double' {:?}", z.as_slice()),
            Some(TaskDamping::ConstantRatio(z)) => format!("'constant' {z:?}"),
            Some(_) => "?".to_owned(),
        };
        format!(
            "ArmImpedanceController(dof={}, null_space={}, task_damping={td}, regularisation={:?})",
            self.dof(),
            self.inner.null_space().is_some(),
            self.inner.regularisation()
        )
    }
}

fn design_dict(py: Python<'_>, d: &isocomp::impedance::DampingDesign) -> PyResult<PyDampingDesign> {
    Ok(PyDampingDesign {
        matrix: read_only(matrix_to_py(py, &d.matrix))?,
        natural_frequencies: read_only(vector_to_py(py, d.natural_frequencies.as_slice()))?,
        modes: read_only(matrix_to_py(py, &d.modes))?,
    })
}

/// `r[key]` of a result whose fields are the attributes `names` (the mapping these results were before):
/// `KeyError` for another key.
fn field_item<'py>(
    r: &Bound<'py, PyAny>,
    names: &[&str],
    key: &str,
) -> PyResult<Bound<'py, PyAny>> {
    if names.contains(&key) {
        r.getattr(key)
    } else {
        let class = r.get_type().name()?;
        Err(pyo3::exceptions::PyKeyError::new_err(format!(
            "{class} has no field {key:?}; fields: {names:?}"
        )))
    }
}

/// `Class(name=shape, …)` for a result whose fields are arrays.
fn shapes_repr(r: &Bound<'_, PyAny>, names: &[&str]) -> PyResult<String> {
    let mut parts = Vec::with_capacity(names.len());
    for n in names {
        let shape: Vec<usize> = r.getattr(*n)?.getattr("shape")?.extract()?;
        let dims: Vec<String> = shape.iter().map(usize::to_string).collect();
        let trailing = if dims.len() == 1 { "," } else { "" };
        parts.push(format!("{n}=({}{trailing})", dims.join(", ")));
    }
    Ok(format!("{}({})", r.get_type().name()?, parts.join(", ")))
}

/// The fields `names` of a result as a dict, for pickling.
fn fields_state<'py>(r: &Bound<'py, PyAny>, names: &[&str]) -> PyResult<Bound<'py, PyDict>> {
    let state = PyDict::new(r.py());
    for n in names {
        state.set_item(*n, r.getattr(*n)?)?;
    }
    Ok(state)
}

/// Field `name` of a pickled state: a float64 array, made read-only again (unpickled arrays are writeable).
fn state_field(state: &Bound<'_, PyDict>, class: &str, name: &str) -> PyResult<Py<PyAny>> {
    let v = state.get_item(name)?.ok_or_else(|| {
        invalid_input("state", format!("a {class} state needs the field {name:?}"))
    })?;
    let a = v.cast_into::<numpy::PyArrayDyn<f64>>().map_err(|_| {
        invalid_input(
            "state",
            format!("{class} state: {name:?} must be a float64 array"),
        )
    })?;
    crate::convert::read_only(a)
}

/// `(cls._from_state, (state,))`: a result pickled as its fields.
fn reduce_by_state<'py>(
    r: &Bound<'py, PyAny>,
    names: &[&str],
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
    let state = fields_state(r, names)?;
    Ok((
        r.get_type().getattr("_from_state")?,
        PyTuple::new(r.py(), [state])?,
    ))
}

const TICK_FIELDS: [&str; 8] = [
    "tau",
    "null_space_torque",
    "task_inertia",
    "task_damping",
    "jacobian",
    "tool_pose",
    "tool_velocity",
    "task_damping_wrench",
];

/// What one `ArmImpedanceController.tick` computed, immutable (arrays float64, read-only; world axes at the
/// tool point). Fields as attributes, and as `tick["tau"]` too.
///
/// >>> import numpy as np, kinestat as ks
/// >>> from kinestat import impedance as imp
/// >>> panda = ks.examples.panda()
/// >>> lam = imp.SpatialCompliance.co_stiffnesses_for(np.array([40.0, 35.0, 30.0]))
/// >>> base = imp.ImpedanceController(panda.arm, imp.SpatialCompliance(np.eye(3), [800.0] * 3, lam))
/// >>> ctl = imp.ArmImpedanceController(base)
/// >>> q = panda.q
/// >>> t = ctl.tick(q, np.zeros(7), panda.arm.fk(q))
/// >>> t.tau.shape, t.tau.flags.writeable, bool((t["tau"] == t.tau).all())
/// ((7,), False, True)
#[pyclass(name = "ImpedanceTick", module = "kinestat._native", frozen)]
pub struct PyImpedanceTick {
    /// `tau` (n,): the joint torque command.
    #[pyo3(get)]
    tau: Py<PyAny>,
    /// `null_space_torque` (n,): its null-space part.
    #[pyo3(get)]
    null_space_torque: Py<PyAny>,
    /// `task_inertia` (6,6): `Λ`, the task-space inertia.
    #[pyo3(get)]
    task_inertia: Py<PyAny>,
    /// `task_damping` (6,6): the task damping `D`.
    #[pyo3(get)]
    task_damping: Py<PyAny>,
    /// `jacobian` (6,n): at the tool point.
    #[pyo3(get)]
    jacobian: Py<PyAny>,
    /// `tool_pose` (4,4): world from tool.
    #[pyo3(get)]
    tool_pose: Py<PyAny>,
    /// `tool_velocity` (6,): `[v; ω]` of the tool.
    #[pyo3(get)]
    tool_velocity: Py<PyAny>,
    /// `task_damping_wrench` (6,): `−D (v − v_v)`.
    #[pyo3(get)]
    task_damping_wrench: Py<PyAny>,
}

#[pymethods]
impl PyImpedanceTick {
    /// A tick from the fields of a pickled one.
    #[staticmethod]
    fn _from_state(state: &Bound<'_, PyDict>) -> PyResult<Self> {
        let f = |name: &str| state_field(state, "ImpedanceTick", name);
        Ok(Self {
            tau: f("tau")?,
            null_space_torque: f("null_space_torque")?,
            task_inertia: f("task_inertia")?,
            task_damping: f("task_damping")?,
            jacobian: f("jacobian")?,
            tool_pose: f("tool_pose")?,
            tool_velocity: f("tool_velocity")?,
            task_damping_wrench: f("task_damping_wrench")?,
        })
    }

    /// Pickled as its fields.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        reduce_by_state(slf.as_any(), &TICK_FIELDS)
    }

    /// The field names.
    fn keys(&self) -> Vec<&'static str> {
        TICK_FIELDS.to_vec()
    }

    fn __getitem__<'py>(slf: &Bound<'py, Self>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        field_item(slf.as_any(), &TICK_FIELDS, key)
    }

    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        shapes_repr(slf.as_any(), &TICK_FIELDS)
    }
}

const DESIGN_FIELDS: [&str; 3] = ["matrix", "natural_frequencies", "modes"];

/// A task damping design (`damping_double_diagonalization`, `ArmImpedanceController.damping_design`),
/// immutable (arrays float64, read-only). Fields as attributes, and as `d["matrix"]` too.
///
/// >>> import numpy as np
/// >>> from kinestat import impedance as imp
/// >>> d = imp.damping_double_diagonalization(np.diag([4.0] * 6), np.eye(6), 0.5)
/// >>> d.natural_frequencies.tolist() == [2.0] * 6, float(d["matrix"][0, 0]), d.modes.flags.writeable
/// (True, 2.0, False)
#[pyclass(name = "DampingDesign", module = "kinestat._native", frozen)]
pub struct PyDampingDesign {
    /// `matrix` (6,6): the damping `D = Λ Φ diag(2 ζ_i ω_i) Φᵀ Λ`.
    #[pyo3(get)]
    matrix: Py<PyAny>,
    /// `natural_frequencies` (6,): `ω_i`, ascending (rad/s).
    #[pyo3(get)]
    natural_frequencies: Py<PyAny>,
    /// `modes` (6,6): `Φ`, the mass-normalised principal directions as columns.
    #[pyo3(get)]
    modes: Py<PyAny>,
}

#[pymethods]
impl PyDampingDesign {
    /// A design from the fields of a pickled one.
    #[staticmethod]
    fn _from_state(state: &Bound<'_, PyDict>) -> PyResult<Self> {
        let f = |name: &str| state_field(state, "DampingDesign", name);
        Ok(Self {
            matrix: f("matrix")?,
            natural_frequencies: f("natural_frequencies")?,
            modes: f("modes")?,
        })
    }

    /// Pickled as its fields.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        reduce_by_state(slf.as_any(), &DESIGN_FIELDS)
    }

    /// The field names.
    fn keys(&self) -> Vec<&'static str> {
        DESIGN_FIELDS.to_vec()
    }

    fn __getitem__<'py>(slf: &Bound<'py, Self>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        field_item(slf.as_any(), &DESIGN_FIELDS, key)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let w: Vec<f64> = self.natural_frequencies.bind(py).extract()?;
        let w: Vec<String> = w
            .iter()
            .map(|x| crate::convert::py_format(py, *x, ".4g"))
            .collect();
        Ok(format!(
            "DampingDesign(natural_frequencies=[{}])",
            w.join(", ")
        ))
    }
}

/// The task-space inertia `Λ = (J M⁻¹ Jᵀ + P)⁻¹` (6×6) of a 6×n Jacobian `J` and the n×n inertia `M`, with the
/// singularity-robust regularisation `P = ρ_rel blockdiag(tr(A_v)/3 I, tr(A_ω)/3 I)` (`0` for the raw inverse).
#[pyfunction]
#[pyo3(name = "task_space_inertia", signature = (J, M, regularisation=1e-4))]
#[allow(non_snake_case)]
fn task_space_inertia_py<'py>(
    py: Python<'py>,
    J: &Bound<'py, PyAny>,
    M: &Bound<'py, PyAny>,
    regularisation: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let j = jacobian(J)?;
    let m = dmatrix(M, "M", Some(j.ncols()), Some(j.ncols()))?;
    Ok(matrix_to_py(
        py,
        &task_space_inertia(&j, &m, regularisation).or_raise()?,
    ))
}

/// The null-space projector `I − Jᵀ J^{#ᵀ}` (n×n): kinematic for `M=None`, dynamically consistent otherwise.
#[pyfunction]
#[pyo3(name = "null_space_projector", signature = (J, M=None, regularisation=0.0))]
#[allow(non_snake_case)]
fn null_space_projector_py<'py>(
    py: Python<'py>,
    J: &Bound<'py, PyAny>,
    M: Option<&Bound<'py, PyAny>>,
    regularisation: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let j = jacobian(J)?;
    let m = optional_matrix(M, "M", j.ncols())?;
    Ok(matrix_to_py(
        py,
        &null_space_projector(&j, m.as_ref(), regularisation).or_raise()?,
    ))
}

/// Damping by double diagonalisation of `(K, Λ)` (6×6 each): a dict of `matrix`, `natural_frequencies`,
/// `modes`; `zeta` a float or (6,) per principal direction in ascending frequency.
#[pyfunction]
#[pyo3(name = "damping_double_diagonalization", signature = (K, Lambda, zeta=None))]
#[allow(non_snake_case)]
fn damping_double_diagonalization_py<'py>(
    py: Python<'py>,
    K: &Bound<'py, PyAny>,
    Lambda: &Bound<'py, PyAny>,
    zeta: Option<&Bound<'py, PyAny>>,
) -> PyResult<PyDampingDesign> {
    let z = match zeta.filter(|b| !b.is_none()) {
        None => Vector6::repeat(1.0),
        Some(o) => match o.extract::<f64>() {
            Ok(x) => Vector6::repeat(x),
            Err(_) => crate::convert::vector6(o, "zeta")?,
        },
    };
    let d = damping_double_diagonalization(&matrix6(K, "K")?, &matrix6(Lambda, "Lambda")?, &z)
        .or_raise()?;
    design_dict(py, &d)
}

/// Damping with one ratio, `D = 2ζ (K # Λ) = 2ζ K^½ (K^-½ Λ K^-½)^½ K^½` (6×6), positive definite.
#[pyfunction]
#[pyo3(name = "damping_constant_ratio", signature = (K, Lambda, zeta=1.0))]
#[allow(non_snake_case)]
fn damping_constant_ratio_py<'py>(
    py: Python<'py>,
    K: &Bound<'py, PyAny>,
    Lambda: &Bound<'py, PyAny>,
    zeta: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let d: Matrix6<f64> =
        damping_constant_ratio(&matrix6(K, "K")?, &matrix6(Lambda, "Lambda")?, zeta).or_raise()?;
    Ok(matrix_to_py(py, &d))
}

fn orientation_law(law: &str, stiffness: &Bound<'_, PyAny>) -> PyResult<OrientationLaw> {
    match law {
        "geometric" => OrientationLaw::geometric(vector3(stiffness, "stiffness")?).or_raise(),
        "quaternion" => {
            OrientationLaw::quaternion_vector(matrix3(stiffness, "stiffness")?).or_raise()
        }
        "rotation-vector" => {
            OrientationLaw::rotation_vector(matrix3(stiffness, "stiffness")?).or_raise()
        }
        other => Err(invalid_input(
            "law",
            format!("law must be 'geometric', 'quaternion' or 'rotation-vector', got {other:?}"),
        )),
    }
}

/// The restoring torque (3,) on the end-effector, world axes, of the rotational spring `law`: `"geometric"`
/// (Fasse & Broenink, `stiffness` the co-stiffnesses `λ_o` (3,)), `"quaternion"` (`2 K R_r vec(q_r⁻¹ q_v)`,
/// hemisphere-safe) or `"rotation-vector"` (`K R_r log(R_rᵀ R_v)`), `K` (3×3, base axes).
#[pyfunction]
#[pyo3(signature = (law, R_r, R_v, stiffness))]
#[allow(non_snake_case)]
fn orientation_torque<'py>(
    py: Python<'py>,
    law: &str,
    R_r: &Bound<'py, PyAny>,
    R_v: &Bound<'py, PyAny>,
    stiffness: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let l = orientation_law(law, stiffness)?;
    let t = l
        .restoring_torque(&rotation3(R_r, "R_r")?, &rotation3(R_v, "R_v")?)
        .or_raise()?;
    Ok(vector_to_py(py, t.as_slice()))
}

/// The rotational stiffness `−∂τ/∂δ` (3×3, world axes) of `law` at `R_r` (see `orientation_torque`).
#[pyfunction]
#[pyo3(signature = (law, R_r, R_v, stiffness))]
#[allow(non_snake_case)]
fn orientation_stiffness<'py>(
    py: Python<'py>,
    law: &str,
    R_r: &Bound<'py, PyAny>,
    R_v: &Bound<'py, PyAny>,
    stiffness: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let l = orientation_law(law, stiffness)?;
    let k: Matrix3<f64> = l
        .stiffness(&rotation3(R_r, "R_r")?, &rotation3(R_v, "R_v")?)
        .or_raise()?;
    Ok(matrix_to_py(py, &k))
}

/// The base-axes stiffness `R_v diag(λ2+λ3, λ3+λ1, λ1+λ2) R_vᵀ` (3×3) that gives the quaternion and
/// rotation-vector laws the small-angle stiffness of the geometric spring `λ_o` at `R_v`.
#[pyfunction]
#[pyo3(signature = (lambda_o, R_v))]
#[allow(non_snake_case)]
fn matched_orientation_stiffness<'py>(
    py: Python<'py>,
    lambda_o: &Bound<'py, PyAny>,
    R_v: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    match OrientationLaw::matched(
        OrientationErrorKind::RotationVector,
        vector3(lambda_o, "lambda_o")?,
        &rotation3(R_v, "R_v")?,
    )
    .or_raise()?
    {
        OrientationLaw::RotationVector(k) => Ok(matrix_to_py(py, &k)),
        _ => unreachable!("matched returns the kind asked for"),
    }
}

/// The error quaternion `q_r⁻¹ q_v` as `[w, x, y, z]` with `w ≥ 0` (hemisphere-safe), from unit quaternions
/// `[w, x, y, z]` (normalised here; zero or non-finite ones are refused).
#[pyfunction]
#[pyo3(name = "quaternion_error", signature = (q_r, q_v))]
fn quaternion_error_py<'py>(
    py: Python<'py>,
    q_r: &Bound<'py, PyAny>,
    q_v: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let unit = |o: &Bound<'py, PyAny>, what: &str| -> PyResult<UnitQuaternion<f64>> {
        let v = vector(o, what, Some(4))?;
        let q = Quaternion::new(v[0], v[1], v[2], v[3]);
        if q.norm() < 1e-12 {
            return Err(invalid_input(
                what,
                format!("{what} is the zero quaternion"),
            ));
        }
        Ok(UnitQuaternion::from_quaternion(q))
    };
    let e = quaternion_error(&unit(q_r, "q_r")?, &unit(q_v, "q_v")?);
    Ok(vector_to_py(py, &[e.w, e.i, e.j, e.k]))
}

/// The SPD matrix a fraction `s ∈ [0, 1]` of the way from `K0` to `K1` (both 3×3 or both 6×6) along
/// `method`: `"log-euclidean"` or `"affine-invariant"`.
#[pyfunction]
#[pyo3(name = "spd_interpolate", signature = (K0, K1, s, method="affine-invariant"))]
#[allow(non_snake_case)]
fn spd_interpolate_py<'py>(
    py: Python<'py>,
    K0: &Bound<'py, PyAny>,
    K1: &Bound<'py, PyAny>,
    s: f64,
    method: &str,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let m = spd_method(method)?;
    let a = dmatrix(K0, "K0", None, None)?;
    match (a.nrows(), a.ncols()) {
        (3, 3) => {
            let k = spd_interpolate(&matrix3(K0, "K0")?, &matrix3(K1, "K1")?, s, m).or_raise()?;
            Ok(matrix_to_py(py, &k))
        }
        (6, 6) => {
            let k = spd_interpolate(&matrix6(K0, "K0")?, &matrix6(K1, "K1")?, s, m).or_raise()?;
            Ok(matrix_to_py(py, &k))
        }
        (r, _) => Err(crate::errors::core_dimension_mismatch(
            format!(
                "K0: expected a 3×3 or 6×6 matrix, found {}×{}",
                a.nrows(),
                a.ncols()
            ),
            "K0",
            if r <= 3 { 3 } else { 6 },
            r,
        )),
    }
}

/// An energy tank bounding the energy that stiffness changes inject (Ferraguti et al. 2013).
///
/// `EnergyTank(energy, min=0.0, max=inf)`: `request(delta)` grants a change `delta` [J] of stored spring
/// energy when the tank can pay it without going below `min` (returns `True` and pays, or absorbs a negative
/// `delta` up to `max`), else returns `False`; `dissipated(e)` refills with energy the damper removed.
#[pyclass(name = "EnergyTank", module = "kinestat._native")]
pub struct PyEnergyTank {
    inner: EnergyTank,
}

#[pymethods]
impl PyEnergyTank {
    #[new]
    #[pyo3(signature = (energy, min=0.0, max=f64::MAX))]
    fn new(energy: f64, min: f64, max: f64) -> PyResult<Self> {
        Ok(Self {
            inner: EnergyTank::new(energy, min, max).or_raise()?,
        })
    }

    /// The energy in the tank, J.
    #[getter]
    fn energy(&self) -> f64 {
        self.inner.energy()
    }

    /// `T_min`.
    #[getter]
    fn min(&self) -> f64 {
        self.inner.min()
    }

    /// `T_max`.
    #[getter]
    fn max(&self) -> f64 {
        self.inner.max()
    }

    /// Ask for a change `delta` of stored energy: `True` when granted (and paid / absorbed).
    fn request(&mut self, delta: f64) -> bool {
        self.inner.request(delta)
    }

    /// Refill with `energy` (J, ignored unless finite and positive) dissipated by the damper.
    fn dissipated(&mut self, energy: f64) {
        self.inner.dissipated(energy)
    }

    fn __repr__(&self) -> String {
        format!(
            "EnergyTank(energy={:?}, min={:?}, max={:?})",
            self.inner.energy(),
            self.inner.min(),
            self.inner.max()
        )
    }
}

/// Add the real-arm impedance classes and functions to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyArmImpedanceController>()?;
    m.add_class::<PyEnergyTank>()?;
    m.add_class::<PyImpedanceTick>()?;
    m.add_class::<PyDampingDesign>()?;
    m.add_function(wrap_pyfunction!(task_space_inertia_py, m)?)?;
    m.add_function(wrap_pyfunction!(null_space_projector_py, m)?)?;
    m.add_function(wrap_pyfunction!(damping_double_diagonalization_py, m)?)?;
    m.add_function(wrap_pyfunction!(damping_constant_ratio_py, m)?)?;
    m.add_function(wrap_pyfunction!(orientation_torque, m)?)?;
    m.add_function(wrap_pyfunction!(orientation_stiffness, m)?)?;
    m.add_function(wrap_pyfunction!(matched_orientation_stiffness, m)?)?;
    m.add_function(wrap_pyfunction!(quaternion_error_py, m)?)?;
    m.add_function(wrap_pyfunction!(spd_interpolate_py, m)?)?;
    Ok(())
}
