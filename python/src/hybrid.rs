//! Bindings of `hybrid3rpr` (Module 5): the 3-RPR spring wrist, contact models, the hybrid step and its
//! decomposition, the planar 3R arm, and the closed-loop press-and-slide run. Re-exported by `kinestat.hybrid`.
//!
//! Planar conventions: poses `(x, y, φ)`, twists `[δr_ox, δr_oy, δφ]` (displacement of the origin first),
//! wrenches `[f_x, f_y, m_O]`, all in the coordinates of the frame the points are given in (the ground).
use crate::convert::{matrix3, matrix_to_py, rows, vector, vector3, vector_to_py};
use crate::errors::{core_dimension_mismatch, core_non_finite, raise, ErrorClass};
use hybrid3rpr::closed_loop::{press_and_slide, run_closed_loop, ContactKind, LoopOptions};
use hybrid3rpr::{
    Arm3R, ContactModel, Elbow, HybridController, HybridError, OutsidePolicy, PlanarPose, Wrist3RPR,
};
use nalgebra::{Matrix3, Vector2, Vector3};
use numpy::ndarray::Array2;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// `HybridError` → the matching `kinestat.errors` class, structured fields as attributes.
pub fn hybrid_error(e: HybridError) -> PyErr {
    let msg = e.to_string();
    match e {
        HybridError::NonFinite { what } => core_non_finite(msg, what),
        HybridError::InvalidParameter { what, value } => raise(
            ErrorClass::InvalidInput,
            "InvalidParameter",
            msg,
            &[("what", what.into()), ("value", value.into())],
        ),
        HybridError::DimensionMismatch {
            what,
            expected,
            found,
        } => core_dimension_mismatch(msg, what, expected, found),
        HybridError::DegenerateLeg { leg } => raise(
            ErrorClass::DegenerateGeometry,
            "DegenerateLeg",
            msg,
            &[("leg", leg.into())],
        ),
        HybridError::Singular { what, cond } => {
            // A singular pose of the wrist or the arm is a posture; a singular K or decomposition a matrix.
            let class = if what.contains("leg-line") || what.contains("arm Jacobian") {
                ErrorClass::SingularPosture
            } else {
                ErrorClass::SingularMatrix
            };
            raise(
                class,
                "Singular",
                msg,
                &[("what", what.into()), ("cond", cond.into())],
            )
        }
        HybridError::OutsideSubspace { what, residual } => raise(
            ErrorClass::InvalidInput,
            "OutsideSubspace",
            msg,
            &[("what", what.into()), ("residual", residual.into())],
        ),
        HybridError::InvalidContact { reason } => raise(
            ErrorClass::InvalidInput,
            "InvalidContact",
            msg,
            &[("reason", reason.into())],
        ),
        HybridError::ContinuumOfSolutions => raise(
            ErrorClass::DegenerateGeometry,
            "ContinuumOfSolutions",
            msg,
            &[],
        ),
        HybridError::NoAssembly => raise(ErrorClass::DegenerateGeometry, "NoAssembly", msg, &[]),
        HybridError::NoConvergence { what, iterations } => raise(
            ErrorClass::Convergence,
            "NoConvergence",
            msg,
            &[("what", what.into()), ("iterations", iterations.into())],
        ),
        HybridError::ContactLost { normal_force } => raise(
            ErrorClass::Kinestat,
            "ContactLost",
            msg,
            &[("normal_force", normal_force.into())],
        ),
        HybridError::Unreachable => raise(ErrorClass::DegenerateGeometry, "Unreachable", msg, &[]),
        // Non-exhaustive: a later variant still reaches Python as a KinestatError.
        _ => raise(ErrorClass::Kinestat, "HybridError", msg, &[]),
    }
}

trait OrRaise<T> {
    fn or_raise(self) -> PyResult<T>;
}

impl<T> OrRaise<T> for Result<T, HybridError> {
    fn or_raise(self) -> PyResult<T> {
        self.map_err(hybrid_error)
    }
}

fn pose(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<PlanarPose> {
    let v = vector3(obj, what)?;
    Ok(PlanarPose::new(v.x, v.y, v.z))
}

fn pose_to_py<'py>(py: Python<'py>, p: &PlanarPose) -> Bound<'py, PyArray1<f64>> {
    vector_to_py(py, &[p.x, p.y, p.phi])
}

fn points3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<[Vector2<f64>; 3]> {
    let (n, v) = rows(obj, what, 2)?;
    if n != 3 {
        return Err(crate::errors::dimension(what, &[Some(3), Some(2)], &[n, 2]));
    }
    Ok([
        Vector2::new(v[0], v[1]),
        Vector2::new(v[2], v[3]),
        Vector2::new(v[4], v[5]),
    ])
}

fn point2(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vector2<f64>> {
    let v = vector(obj, what, Some(2))?;
    Ok(Vector2::new(v[0], v[1]))
}

/// Two 1-D arrays returned together (`(pose, wrench)`, `(coordinates, uncontrollable part)`).
type ArrayPair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

fn array3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// The planar 3-RPR spring wrist (Module 5 §5.3).
///
/// `Wrist3RPR(base_points (3, 2), platform_points (3, 2), k (3,), l0 (3,))`: base pivots `B_i` in the ground
/// (wrist-base) frame, platform pivots `c_i` in the platform frame, spring constants `k_i > 0` [N/m], rest lengths
/// `l_0i ≥ 0` [m]. Poses are `(x, y, φ)` of the platform frame; wrenches `[f_x, f_y, m_O]` and rigidities are in
/// ground coordinates about the ground origin `O`.
#[pyclass(name = "Wrist3RPR", module = "kinestat._native", frozen)]
pub struct PyWrist3RPR {
    inner: Wrist3RPR,
}

#[pymethods]
impl PyWrist3RPR {
    #[new]
    #[pyo3(signature = (base_points, platform_points, k, l0))]
    fn new(
        base_points: &Bound<'_, PyAny>,
        platform_points: &Bound<'_, PyAny>,
        k: &Bound<'_, PyAny>,
        l0: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let inner = Wrist3RPR::new(
            points3(base_points, "base_points")?,
            points3(platform_points, "platform_points")?,
            array3(&vector3(k, "k")?),
            array3(&vector3(l0, "l0")?),
        )
        .or_raise()?;
        Ok(Self { inner })
    }

    /// The example wrist of the Rust crate (`Wrist3RPR::example`): a ring 0.12 m below the base origin, unloaded
    /// at the pose `(0, −0.12, 0)`.
    #[staticmethod]
    fn example() -> Self {
        Self {
            inner: Wrist3RPR::example(),
        }
    }

    /// Base pivots `B_i` (3, 2).
    #[getter]
    fn base_points<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let b = self.inner.base_points();
        PyArray2::from_owned_array(py, Array2::from_shape_fn((3, 2), |(i, j)| b[i][j]))
    }

    /// Platform pivots `c_i` (3, 2), platform frame.
    #[getter]
    fn platform_points<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let c = self.inner.platform_points();
        PyArray2::from_owned_array(py, Array2::from_shape_fn((3, 2), |(i, j)| c[i][j]))
    }

    /// Spring constants `k_i` (3,).
    #[getter]
    fn k<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_to_py(py, self.inner.spring_constants().as_slice())
    }

    /// Rest lengths `l_0i` (3,).
    #[getter]
    fn l0<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_to_py(py, self.inner.rest_lengths().as_slice())
    }

    /// Inverse kinematics: `{"lengths": (3,), "angles": (3,)}` of the legs at `pose` (3,).
    fn inverse_kinematics<'py>(
        &self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let legs = self
            .inner
            .inverse_kinematics(&self::pose(pose, "pose")?)
            .or_raise()?;
        let out = PyDict::new(py);
        out.set_item("lengths", vector_to_py(py, legs.lengths.as_slice()))?;
        out.set_item("angles", vector_to_py(py, legs.angles().as_slice()))?;
        Ok(out)
    }

    /// The wrench `ŵ = Σ k_i (l_i − l_0i) ŝ_i` (eq. 5.6) at `pose`, `[f_x, f_y, m_O]` (3,).
    fn wrench<'py>(
        &self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let w = self.inner.wrench(&self::pose(pose, "pose")?).or_raise()?;
        Ok(vector_to_py(py, w.as_slice()))
    }

    /// The rigidity `K = j k jᵀ + B k(1−ρ) Cᵀ` (eq. 5.8) at `pose`, (3, 3): `δŵ = K δD`.
    fn rigidity<'py>(
        &self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let k = self.inner.rigidity(&self::pose(pose, "pose")?).or_raise()?;
        Ok(matrix_to_py(py, &k))
    }

    /// The leg-line matrices `{"j", "B", "C"}` (3, 3) at `pose` (columns `ŝ_i`, `ŝ_iB`, `ŝ_iC`).
    fn leg_lines<'py>(
        &self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let lines = self
            .inner
            .inverse_kinematics(&self::pose(pose, "pose")?)
            .or_raise()?
            .lines();
        let out = PyDict::new(py);
        out.set_item("j", matrix_to_py(py, &lines.j))?;
        out.set_item("B", matrix_to_py(py, &lines.b))?;
        out.set_item("C", matrix_to_py(py, &lines.c))?;
        Ok(out)
    }

    /// The singularity measure at `pose`: condition number of the scaled leg-line matrix (`inf` if singular).
    fn singularity(&self, pose: &Bound<'_, PyAny>) -> PyResult<f64> {
        Ok(self.inner.singularity(&self::pose(pose, "pose")?))
    }

    /// All assembly modes for leg lengths `l` (3,): a list of poses (3,), sorted by `φ`; empty if unreachable.
    fn forward_kinematics<'py>(
        &self,
        py: Python<'py>,
        l: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyList>> {
        let modes = self
            .inner
            .forward_kinematics(&vector3(l, "l")?)
            .or_raise()?;
        PyList::new(py, modes.iter().map(|m| pose_to_py(py, &m.pose)))
    }

    /// The assembly mode continuing `previous` (3,) for leg lengths `l` (3,) (path-following tracker).
    fn forward_kinematics_near<'py>(
        &self,
        py: Python<'py>,
        l: &Bound<'py, PyAny>,
        previous: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let p = self
            .inner
            .forward_kinematics_near(&vector3(l, "l")?, &pose(previous, "previous")?)
            .or_raise()?;
        Ok(pose_to_py(py, &p))
    }

    /// What a sensorized wrist reports from measured leg lengths `l`: `(pose, wrench)`, forward kinematics
    /// (mode nearest `previous`) then eq. 5.6.
    fn measured_wrench<'py>(
        &self,
        py: Python<'py>,
        l: &Bound<'py, PyAny>,
        previous: &Bound<'py, PyAny>,
    ) -> PyResult<ArrayPair<'py>> {
        let (p, w) = self
            .inner
            .measured_wrench(&vector3(l, "l")?, &pose(previous, "previous")?)
            .or_raise()?;
        Ok((pose_to_py(py, &p), vector_to_py(py, w.as_slice())))
    }

    fn __repr__(&self) -> String {
        format!(
            "Wrist3RPR(k={:?}, l0={:?})",
            self.inner.spring_constants().as_slice(),
            self.inner.rest_lengths().as_slice()
        )
    }
}

/// A contact model (Module 5 Table 1): bases `T` (3, dim T) of the twists of freedom and `W` (3, dim W) of the
/// wrenches of constraint, ground coordinates. Build with the static constructors.
#[pyclass(name = "ContactModel", module = "kinestat._native", frozen)]
pub struct PyContactModel {
    inner: ContactModel,
}

fn columns<'py>(py: Python<'py>, cols: &[Vector3<f64>]) -> Bound<'py, PyArray2<f64>> {
    PyArray2::from_owned_array(
        py,
        Array2::from_shape_fn((3, cols.len()), |(i, j)| cols[j][i]),
    )
}

#[pymethods]
impl PyContactModel {
    /// Frictionless point contact at `point` (2,) on a ground line of direction `tangent_angle`:
    /// `T = ⟨x, φ⟩`, `W = ⟨y⟩` in the contact frame.
    #[staticmethod]
    #[pyo3(signature = (point, tangent_angle=0.0))]
    fn frictionless_point(point: &Bound<'_, PyAny>, tangent_angle: f64) -> PyResult<Self> {
        Ok(Self {
            inner: ContactModel::frictionless_point(&point2(point, "point")?, tangent_angle),
        })
    }

    /// Point contact with friction: `T = ⟨φ⟩`, `W = ⟨y, x⟩` in the contact frame.
    #[staticmethod]
    #[pyo3(signature = (point, tangent_angle=0.0))]
    fn point_with_friction(point: &Bound<'_, PyAny>, tangent_angle: f64) -> PyResult<Self> {
        Ok(Self {
            inner: ContactModel::point_with_friction(&point2(point, "point")?, tangent_angle),
        })
    }

    /// Frictionless planar contact (reference point `point`): `T = ⟨x⟩`, `W = ⟨y, φ⟩` in the contact frame.
    #[staticmethod]
    #[pyo3(signature = (point, tangent_angle=0.0))]
    fn frictionless_planar(point: &Bound<'_, PyAny>, tangent_angle: f64) -> PyResult<Self> {
        Ok(Self {
            inner: ContactModel::frictionless_planar(&point2(point, "point")?, tangent_angle),
        })
    }

    /// The anchored workpiece (§5.5.1): `T = ⟨⟩`, `W = ℝ³`.
    #[staticmethod]
    fn anchored() -> Self {
        Self {
            inner: ContactModel::anchored(),
        }
    }

    /// Complete freedom: `T = ℝ³`, `W = ⟨⟩`.
    #[staticmethod]
    fn free() -> Self {
        Self {
            inner: ContactModel::free(),
        }
    }

    /// A custom model from twists of freedom `twists` (n, 3), n ≤ 3; `W` is their reciprocal complement.
    #[staticmethod]
    fn from_twists(twists: &Bound<'_, PyAny>) -> PyResult<Self> {
        let (n, v) = rows(twists, "twists", 3)?;
        let ts: Vec<Vector3<f64>> = (0..n)
            .map(|i| Vector3::new(v[3 * i], v[3 * i + 1], v[3 * i + 2]))
            .collect();
        Ok(Self {
            inner: ContactModel::from_twists(&ts).or_raise()?,
        })
    }

    /// `T` (3, dim T).
    #[getter(T)]
    fn t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let cols: Vec<Vector3<f64>> = (0..self.inner.dim_t())
            .map(|i| self.inner.twist(i))
            .collect();
        columns(py, &cols)
    }

    /// `W` (3, dim W).
    #[getter(W)]
    fn w<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let cols: Vec<Vector3<f64>> = (0..self.inner.dim_w())
            .map(|i| self.inner.wrench(i))
            .collect();
        columns(py, &cols)
    }

    /// `dim T`.
    #[getter]
    fn dim_t(&self) -> usize {
        self.inner.dim_t()
    }

    /// `dim W`.
    #[getter]
    fn dim_w(&self) -> usize {
        self.inner.dim_w()
    }

    /// `max |w_iᵀ t_j| / (|w_i| |t_j|)` (0 for a reciprocal model).
    fn reciprocity_residual(&self) -> f64 {
        self.inner.reciprocity_residual()
    }

    /// Split a wrench (3,) as `W μ + u`: returns `(μ (dim W,), u (3,))`, `u` the uncontrollable part.
    fn split_wrench<'py>(
        &self,
        py: Python<'py>,
        w: &Bound<'py, PyAny>,
    ) -> PyResult<ArrayPair<'py>> {
        let (mu, out) = self.inner.split_wrench(&vector3(w, "w")?);
        Ok((
            vector_to_py(py, &mu.as_slice()[..self.inner.dim_w()]),
            vector_to_py(py, out.as_slice()),
        ))
    }

    /// Split a twist (3,) as `T ε + u`: returns `(ε (dim T,), u (3,))`, `u` the part that breaks the contact.
    fn split_twist<'py>(&self, py: Python<'py>, t: &Bound<'py, PyAny>) -> PyResult<ArrayPair<'py>> {
        let (eps, out) = self.inner.split_twist(&vector3(t, "t")?);
        Ok((
            vector_to_py(py, &eps.as_slice()[..self.inner.dim_t()]),
            vector_to_py(py, out.as_slice()),
        ))
    }

    fn __repr__(&self) -> String {
        format!(
            "ContactModel(dim_t={}, dim_w={})",
            self.inner.dim_t(),
            self.inner.dim_w()
        )
    }
}

fn step_dict<'py>(py: Python<'py>, s: &hybrid3rpr::HybridStep) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("delta_D_G", vector_to_py(py, s.delta_d_g.as_slice()))?;
    out.set_item("delta_D_F", vector_to_py(py, s.delta_d_f.as_slice()))?;
    out.set_item("delta_D_E", vector_to_py(py, s.delta_d_e.as_slice()))?;
    out.set_item("delta_w_a", vector_to_py(py, s.delta_w_a.as_slice()))?;
    out.set_item(
        "uncontrollable_force",
        vector_to_py(py, s.uncontrollable_force.as_slice()),
    )?;
    out.set_item(
        "uncontrollable_motion",
        vector_to_py(py, s.uncontrollable_motion.as_slice()),
    )?;
    Ok(out)
}

/// The hybrid step (eq. 5.13): `δD_G = −K⁻¹ δŵ_a + δD_E` for rigidity `K` (3, 3) and `contact`, a force
/// variation `delta_w_a` (3,) of the ground on the workpiece and a workpiece motion `delta_D_E` (3,). Requests
/// outside `W` / `T` raise `InvalidInputError(kind='OutsideSubspace')`, or are projected with `project=True`.
/// Returns a dict: `delta_D_G`, `delta_D_F`, `delta_D_E`, `delta_w_a`, `uncontrollable_force`,
/// `uncontrollable_motion` (3,) each.
#[pyfunction]
#[pyo3(signature = (K, contact, delta_w_a, delta_D_E, *, project=false))]
#[allow(non_snake_case)]
pub fn hybrid_step<'py>(
    py: Python<'py>,
    K: &Bound<'py, PyAny>,
    contact: PyRef<'py, PyContactModel>,
    delta_w_a: &Bound<'py, PyAny>,
    delta_D_E: &Bound<'py, PyAny>,
    project: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let k: Matrix3<f64> = matrix3(K, "K")?;
    let ctl = HybridController::new(&k, &contact.inner).or_raise()?;
    let policy = if project {
        OutsidePolicy::Project
    } else {
        OutsidePolicy::Reject
    };
    let s = ctl
        .step(
            &vector3(delta_w_a, "delta_w_a")?,
            &vector3(delta_D_E, "delta_D_E")?,
            policy,
        )
        .or_raise()?;
    step_dict(py, &s)
}

/// The unique decomposition (§5.5.2) of a wrist-base displacement `delta_D_G` (3,) for rigidity `K` and
/// `contact`: a dict `eps` (dim T,), `mu` (dim W,), `delta_D_F`, `delta_D_E`, `delta_w_a` (3,).
#[pyfunction]
#[pyo3(signature = (K, contact, delta_D_G))]
#[allow(non_snake_case)]
pub fn hybrid_decompose<'py>(
    py: Python<'py>,
    K: &Bound<'py, PyAny>,
    contact: PyRef<'py, PyContactModel>,
    delta_D_G: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let k: Matrix3<f64> = matrix3(K, "K")?;
    let ctl = HybridController::new(&k, &contact.inner).or_raise()?;
    let d = ctl
        .decompose(&vector3(delta_D_G, "delta_D_G")?)
        .or_raise()?;
    let out = PyDict::new(py);
    out.set_item(
        "eps",
        vector_to_py(py, &d.eps.as_slice()[..contact.inner.dim_t()]),
    )?;
    out.set_item(
        "mu",
        vector_to_py(py, &d.mu.as_slice()[..contact.inner.dim_w()]),
    )?;
    out.set_item("delta_D_F", vector_to_py(py, d.delta_d_f.as_slice()))?;
    out.set_item("delta_D_E", vector_to_py(py, d.delta_d_e.as_slice()))?;
    out.set_item("delta_w_a", vector_to_py(py, d.delta_w_a.as_slice()))?;
    Ok(out)
}

/// The planar 3R arm carrying the wrist: `Arm3R(base (2,), lengths (3,), tool=(0, 0, 0))`.
#[pyclass(name = "Arm3R", module = "kinestat._native", frozen)]
pub struct PyArm3R {
    inner: Arm3R,
}

#[pymethods]
impl PyArm3R {
    #[new]
    #[pyo3(signature = (base, lengths, tool=None))]
    fn new(
        base: &Bound<'_, PyAny>,
        lengths: &Bound<'_, PyAny>,
        tool: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let tool = match tool {
            Some(t) => pose(t, "tool")?,
            None => PlanarPose::identity(),
        };
        let inner = Arm3R::new(
            point2(base, "base")?,
            array3(&vector3(lengths, "lengths")?),
            tool,
        )
        .or_raise()?;
        Ok(Self { inner })
    }

    /// The wrist-base pose `(x, y, φ)` at joint angles `psi` (3,).
    fn wrist_base_pose<'py>(
        &self,
        py: Python<'py>,
        psi: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(pose_to_py(
            py,
            &self.inner.wrist_base_pose(&vector3(psi, "psi")?),
        ))
    }

    /// The planar Jacobian `J` (3, 3), columns `[y_i, −x_i, 1]`: `δD_G = J δψ`.
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        psi: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(matrix_to_py(
            py,
            &self.inner.jacobian(&vector3(psi, "psi")?),
        ))
    }

    /// `δψ = J⁻¹ δD_G` (eq. 5.14); `SingularPostureError` with collinear joints.
    #[allow(non_snake_case)]
    fn joint_increments<'py>(
        &self,
        py: Python<'py>,
        psi: &Bound<'py, PyAny>,
        delta_D_G: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let d = self
            .inner
            .joint_increments(&vector3(psi, "psi")?, &vector3(delta_D_G, "delta_D_G")?)
            .or_raise()?;
        Ok(vector_to_py(py, d.as_slice()))
    }

    /// Joint angles placing the wrist-base frame at `pose` (3,); `elbow` is `"up"` or `"down"`.
    #[pyo3(signature = (pose, elbow="up"))]
    fn inverse_kinematics<'py>(
        &self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
        elbow: &str,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let elbow = match elbow {
            "up" => Elbow::Up,
            "down" => Elbow::Down,
            other => {
                return Err(crate::errors::invalid_input(
                    "elbow",
                    format!("elbow: expected 'up' or 'down', got {other:?}"),
                ))
            }
        };
        let q = self
            .inner
            .inverse_kinematics(&self::pose(pose, "pose")?, elbow)
            .or_raise()?;
        Ok(vector_to_py(py, q.as_slice()))
    }
}

fn contact_kind(name: &str) -> PyResult<ContactKind> {
    name.parse().map_err(|e: screw_core::names::UnknownName| {
        crate::errors::invalid_input("contact", e.to_string())
    })
}

/// The Module 5 scenario in closed loop (`hybrid3rpr::closed_loop::press_and_slide`): press the workpiece to a target
/// force while moving it to a target position, under `contact`, for `cycles` cycles with gain `gain`.
///
/// Returns a dict of per-cycle arrays (`cycles + 1` rows, cycle 0 the initial state): `cycle` (n,),
/// `force_error` (n,), `position_error` (n,), `force` (n, dim W) sensed `μ`, `position` (n, dim T) camera `q`,
/// `reaction` (n, 3) the true ground reaction, `joints` (n, 3); and `force_target` (dim W,),
/// `position_target` (dim T,), `contact` (str), `gain`.
#[pyfunction]
#[pyo3(signature = (contact="frictionless-point", cycles=25, gain=1.0))]
pub fn hybrid_press_and_slide<'py>(
    py: Python<'py>,
    contact: &str,
    cycles: usize,
    gain: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let kind = contact_kind(contact)?;
    let scenario = press_and_slide(kind).or_raise()?;
    let mut world = scenario.world;
    let options = LoopOptions { cycles, gain };
    let targets = scenario.targets;
    // Pure Rust, no Python objects: release the GIL while the loop runs.
    let run = py
        .detach(|| crate::errors::catch_panic(|| run_closed_loop(&mut world, &targets, &options)))
        .map_err(crate::errors::internal)?
        .or_raise()?;
    let n = run.records.len();
    let (dt, dw) = (run.dim_t, run.dim_w);
    let col = |f: &dyn Fn(&hybrid3rpr::closed_loop::CycleRecord) -> f64| -> Vec<f64> {
        run.records.iter().map(f).collect()
    };
    let table = |width: usize, f: &dyn Fn(&hybrid3rpr::closed_loop::CycleRecord, usize) -> f64| {
        PyArray2::from_owned_array(
            py,
            Array2::from_shape_fn((n, width), |(i, j)| f(&run.records[i], j)),
        )
    };
    let out = PyDict::new(py);
    out.set_item("cycle", vector_to_py(py, &col(&|r| r.cycle as f64)))?;
    out.set_item("force_error", vector_to_py(py, &col(&|r| r.force_error)))?;
    out.set_item(
        "position_error",
        vector_to_py(py, &col(&|r| r.position_error)),
    )?;
    out.set_item("force", table(dw, &|r, j| r.force[j]))?;
    out.set_item("position", table(dt, &|r, j| r.position[j]))?;
    out.set_item("reaction", table(3, &|r, j| r.reaction[j]))?;
    out.set_item("joints", table(3, &|r, j| r.joints[j]))?;
    out.set_item(
        "force_target",
        vector_to_py(py, &targets.force.as_slice()[..dw]),
    )?;
    out.set_item(
        "position_target",
        vector_to_py(py, &targets.position.as_slice()[..dt]),
    )?;
    out.set_item("contact", contact)?;
    out.set_item("gain", gain)?;
    Ok(out)
}

/// Add the 3-RPR wrist classes and functions to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyWrist3RPR>()?;
    m.add_class::<PyContactModel>()?;
    m.add_class::<PyArm3R>()?;
    m.add_function(wrap_pyfunction!(hybrid_step, m)?)?;
    m.add_function(wrap_pyfunction!(hybrid_decompose, m)?)?;
    m.add_function(wrap_pyfunction!(hybrid_press_and_slide, m)?)?;
    Ok(())
}
