//! Bindings of `isocomp::impedance` (Fasse & Broenink 1997): the spatial compliance and damping
//! families, the control laws of eq. 31–41 for a `SerialChain`, and the centre of compliance (§VI).
//!
//! Poses are 4×4 homogeneous float64 arrays (`world_from_frame`), rotations 3×3, twists and wrenches (6,)
//! linear-first. Body quantities are in the frame's own axes about its origin. `kinestat/impedance.py`
//! re-exports these classes as `ks.impedance.*`.

use crate::convert::{
    dmatrix, isometry, matrix6, matrix_to_py, point3, rotation3, vector, vector3, vector6,
    vector_to_py,
};
use crate::errors::{
    core_dimension_mismatch, core_non_finite, raise, screw_error, ErrorClass, Field,
};
use crate::screw::PySerialChain;
use isocomp::impedance::{
    centre_of_compliance as centre_rs, ControlInput, DampingLaw, ImpedanceController,
    ImpedanceError, MovingFrame, SpatialCompliance, SpatialDamping,
};
use nalgebra::{Isometry3, Point3, Rotation3, Vector6};
use numpy::ndarray::Array3;
use numpy::{PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use screw_core::{Stiffness, Twist, Wrench};

/// `ImpedanceError` → the matching `kinestat.errors` class, structured fields as attributes.
pub fn impedance_error(e: ImpedanceError) -> PyErr {
    let msg = e.to_string();
    match e {
        ImpedanceError::NonFinite { what } => core_non_finite(msg, what),
        ImpedanceError::DimensionMismatch {
            what,
            expected,
            found,
        } => core_dimension_mismatch(msg, what, expected, found),
        ImpedanceError::NonPositive { what, index, value } => raise(
            ErrorClass::InvalidInput,
            "NonPositive",
            msg,
            &[
                ("what", what.into()),
                ("index", index.into()),
                ("value", value.into()),
            ],
        ),
        ImpedanceError::Negative { what, index, value } => raise(
            ErrorClass::InvalidInput,
            "Negative",
            msg,
            &[
                ("what", what.into()),
                ("index", index.into()),
                ("value", value.into()),
            ],
        ),
        ImpedanceError::TooFewPositive { what, positive } => raise(
            ErrorClass::InvalidInput,
            "TooFewPositive",
            msg,
            &[("what", what.into()), ("positive", positive.into())],
        ),
        ImpedanceError::RepeatedCoStiffness { i, j, value } => raise(
            ErrorClass::InvalidInput,
            "RepeatedCoStiffness",
            msg,
            &[("i", i.into()), ("j", j.into()), ("value", value.into())],
        ),
        ImpedanceError::NotRigid { what, deviation } => raise(
            ErrorClass::InvalidInput,
            "NotRigid",
            msg,
            &[("what", what.into()), ("deviation", deviation.into())],
        ),
        ImpedanceError::NotSymmetric { what, asymmetry } => raise(
            ErrorClass::InvalidInput,
            "NotSymmetric",
            msg,
            &[("what", what.into()), ("asymmetry", asymmetry.into())],
        ),
        ImpedanceError::NotPositiveDefinite {
            what,
            min_eigenvalue,
        } => raise(
            ErrorClass::InvalidInput,
            "NotPositiveDefinite",
            msg,
            &[
                ("what", what.into()),
                ("min_eigenvalue", min_eigenvalue.into()),
            ],
        ),
        ImpedanceError::NoUniqueCentre { trace, eigenvalue } => raise(
            ErrorClass::DegenerateGeometry,
            "NoUniqueCentre",
            msg,
            &[("trace", trace.into()), ("eigenvalue", eigenvalue.into())],
        ),
        ImpedanceError::Singular { what, cond } => raise(
            ErrorClass::SingularMatrix,
            "Singular",
            msg,
            &[("what", what.into()), ("cond", Field::Float(cond))],
        ),
        ImpedanceError::OutOfRange {
            what,
            value,
            min,
            max,
        } => raise(
            ErrorClass::InvalidInput,
            "OutOfRange",
            msg,
            &[
                ("what", what.into()),
                ("value", value.into()),
                ("min", min.into()),
                ("max", max.into()),
            ],
        ),
        ImpedanceError::InertiaRequired { what } => raise(
            ErrorClass::InvalidInput,
            "InertiaRequired",
            msg,
            &[("what", what.into())],
        ),
        ImpedanceError::Kinematics(e) => screw_error(e),
        // `ImpedanceError` is non-exhaustive: a later variant still reaches Python as a KinestatError.
        _ => raise(ErrorClass::Kinestat, "ImpedanceError", msg, &[]),
    }
}

pub(crate) trait OrRaiseImpedance<T> {
    fn or_raise(self) -> PyResult<T>;
}

impl<T> OrRaiseImpedance<T> for Result<T, ImpedanceError> {
    fn or_raise(self) -> PyResult<T> {
        self.map_err(impedance_error)
    }
}

fn vec6_to_py<'py>(py: Python<'py>, v: &Vector6<f64>) -> Bound<'py, PyArray1<f64>> {
    vector_to_py(py, v.as_slice())
}

fn wrench_to_py<'py>(py: Python<'py>, w: &Wrench) -> Bound<'py, PyArray1<f64>> {
    vec6_to_py(py, &w.to_vector())
}

/// A body twist `[v_b; ω_b]` (6,), or zero for `None`.
pub(crate) fn body_twist(obj: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<Twist> {
    match obj {
        None => Ok(Twist::zero(Point3::origin())),
        Some(o) if o.is_none() => Ok(Twist::zero(Point3::origin())),
        Some(o) => Ok(Twist::from_vector(&vector6(o, what)?, Point3::origin())),
    }
}

fn rotation_to_py<'py>(py: Python<'py>, r: &Rotation3<f64>) -> Bound<'py, PyArray2<f64>> {
    matrix_to_py(py, r.matrix())
}

/// The spatial compliance family of eq. 15–18 (minus the virtual frame, passed per call).
///
/// `SpatialCompliance(R_t, gamma_t, lambda_o)`: principal translational directions `R_t` (3×3 rotation),
/// translational stiffnesses `gamma_t` (3,) > 0 [N/m], orientational co-stiffnesses `lambda_o` (3,) ≥ 0 with at
/// least two positive [N·m]. `U = ½ Δpᵀ K_t Δp − tr(Λ_o R_vᵀ R_r)`, `K_t = R_t diag(γ) R_tᵀ`; the body wrench
/// `[f_b; m_b] = [R_rᵀ K_t Δp; vee(Λ_o R_vᵀ R_r − R_rᵀ R_v Λ_o)]` is `dU` along body twists.
#[pyclass(name = "SpatialCompliance", module = "kinestat._native", frozen)]
pub struct PySpatialCompliance {
    /// The Rust compliance.
    pub inner: SpatialCompliance,
}

#[pymethods]
impl PySpatialCompliance {
    #[new]
    #[pyo3(signature = (R_t, gamma_t, lambda_o))]
    #[allow(non_snake_case)]
    fn new(
        R_t: &Bound<'_, PyAny>,
        gamma_t: &Bound<'_, PyAny>,
        lambda_o: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let inner = SpatialCompliance::new(
            rotation3(R_t, "R_t")?,
            vector3(gamma_t, "gamma_t")?,
            vector3(lambda_o, "lambda_o")?,
        )
        .or_raise()?;
        Ok(Self { inner })
    }

    /// `R_t` (3×3).
    #[getter(R_t)]
    fn r_t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rotation_to_py(py, self.inner.principal_directions())
    }

    /// `(γ_1t, γ_2t, γ_3t)` [N/m].
    #[getter]
    fn gamma_t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_to_py(py, self.inner.translational_stiffnesses().as_slice())
    }

    /// `(λ_1o, λ_2o, λ_3o)` [N·m].
    #[getter]
    fn lambda_o<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_to_py(py, self.inner.co_stiffnesses().as_slice())
    }

    /// `K_t = R_t Γ_t R_tᵀ` (3×3, world axes).
    #[getter(K_t)]
    fn k_t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        matrix_to_py(py, self.inner.translational_stiffness())
    }

    /// `(λ2+λ3, λ3+λ1, λ1+λ2)`: the rotational stiffnesses about `e_1v, e_2v, e_3v` near `H_v` (eq. 53).
    #[getter]
    fn effective_rotational_stiffnesses<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_to_py(py, self.inner.effective_rotational_stiffnesses().as_slice())
    }

    /// The co-stiffnesses `λ_i = (k_j + k_k − k_i) / 2` that give the rotational stiffnesses `k` (3,) about
    /// `e_1v, e_2v, e_3v` near `H_v` (the inverse of eq. 53); `InvalidInputError(kind='Negative')` when `k` breaks
    /// a triangle inequality `k_i ≤ k_j + k_k`.
    #[staticmethod]
    fn co_stiffnesses_for<'py>(
        py: Python<'py>,
        k: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let l = SpatialCompliance::co_stiffnesses_for(&vector3(k, "k")?).or_raise()?;
        Ok(vector_to_py(py, l.as_slice()))
    }

    /// Raise `InvalidInputError(kind='RepeatedCoStiffness')` unless the co-stiffnesses are distinct (Claim 2).
    fn check_morse(&self) -> PyResult<()> {
        self.inner.check_morse().or_raise()
    }

    /// The family member moved by the rigid motion `sigma` (4×4): `R_t ↦ R_σ R_t` (Claim 1).
    fn moved_by(&self, sigma: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(Self {
            inner: self.inner.moved_by(&isometry(sigma, "sigma")?),
        })
    }

    /// The potential energy `U(H_r)` (eq. 18) [J].
    #[pyo3(signature = (H_r, H_v))]
    #[allow(non_snake_case)]
    fn potential(&self, H_r: &Bound<'_, PyAny>, H_v: &Bound<'_, PyAny>) -> PyResult<f64> {
        self.inner
            .potential(&isometry(H_r, "H_r")?, &isometry(H_v, "H_v")?)
            .or_raise()
    }

    /// The body wrench `[f_b; m_b]` (6,), linear-first, end-effector axes about `p_r` (eq. 17).
    #[pyo3(signature = (H_r, H_v))]
    #[allow(non_snake_case)]
    fn body_wrench<'py>(
        &self,
        py: Python<'py>,
        H_r: &Bound<'py, PyAny>,
        H_v: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let w = self
            .inner
            .body_wrench(&isometry(H_r, "H_r")?, &isometry(H_v, "H_v")?)
            .or_raise()?;
        Ok(wrench_to_py(py, &w))
    }

    /// The same wrench in world axes about `p_r`: `[K_t Δp; −Σ λ_i e_ir × e_iv]` (6,).
    #[pyo3(signature = (H_r, H_v))]
    #[allow(non_snake_case)]
    fn wrench<'py>(
        &self,
        py: Python<'py>,
        H_r: &Bound<'py, PyAny>,
        H_v: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let w = self
            .inner
            .wrench(&isometry(H_r, "H_r")?, &isometry(H_v, "H_v")?)
            .or_raise()?;
        Ok(wrench_to_py(py, &w))
    }

    /// The linearisation `∂w_b/∂ξ` (6×6, body axes, linear-first) at `H_r`; not symmetric off equilibrium.
    #[pyo3(signature = (H_r, H_v))]
    #[allow(non_snake_case)]
    fn body_stiffness<'py>(
        &self,
        py: Python<'py>,
        H_r: &Bound<'py, PyAny>,
        H_v: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let k = self
            .inner
            .body_stiffness(&isometry(H_r, "H_r")?, &isometry(H_v, "H_v")?)
            .or_raise()?;
        Ok(matrix_to_py(py, &k))
    }

    /// The Hessian of `U` in body exponential coordinates (6×6, the symmetric part of `body_stiffness`).
    #[pyo3(signature = (H_r, H_v))]
    #[allow(non_snake_case)]
    fn hessian<'py>(
        &self,
        py: Python<'py>,
        H_r: &Bound<'py, PyAny>,
        H_v: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let k = self
            .inner
            .hessian(&isometry(H_r, "H_r")?, &isometry(H_v, "H_v")?)
            .or_raise()?;
        Ok(matrix_to_py(py, &k))
    }

    /// The linearisation in world axes about `p_r` (6×6); at `H_v`: `blockdiag(K_t, R_v diag(λ2+λ3, λ3+λ1, λ1+λ2) R_vᵀ)`.
    #[pyo3(signature = (H_r, H_v))]
    #[allow(non_snake_case)]
    fn stiffness<'py>(
        &self,
        py: Python<'py>,
        H_r: &Bound<'py, PyAny>,
        H_v: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let k = self
            .inner
            .stiffness(&isometry(H_r, "H_r")?, &isometry(H_v, "H_v")?)
            .or_raise()?;
        Ok(matrix_to_py(py, &k.matrix))
    }

    /// The four critical points of eq. 23 as a (4, 4, 4) array of poses: `H_v`, `H_v E_1`, `H_v E_2`, `H_v E_3`.
    #[pyo3(signature = (H_v))]
    #[allow(non_snake_case)]
    fn critical_points<'py>(
        &self,
        py: Python<'py>,
        H_v: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let pts = self
            .inner
            .critical_points(&isometry(H_v, "H_v")?)
            .or_raise()?;
        let a = Array3::from_shape_fn((4, 4, 4), |(k, i, j)| pts[k].to_homogeneous()[(i, j)]);
        Ok(PyArray3::from_owned_array(py, a))
    }

    /// The stored energy `V = U + λ1 + λ2 + λ3 ≥ 0` (zero at `H_r = H_v`), J: what a stiffness change at
    /// fixed poses adds or removes (the request to an `EnergyTank`).
    #[pyo3(signature = (H_r, H_v))]
    #[allow(non_snake_case)]
    fn stored_energy(&self, H_r: &Bound<'_, PyAny>, H_v: &Bound<'_, PyAny>) -> PyResult<f64> {
        self.inner
            .stored_energy(&isometry(H_r, "H_r")?, &isometry(H_v, "H_v")?)
            .or_raise()
    }

    /// The compliance a fraction `s ∈ [0, 1]` of the way to `other`: `K_t` along the SPD path `method`
    /// (`"log-euclidean"` or `"affine-invariant"`), the effective rotational stiffnesses geometrically.
    #[pyo3(signature = (other, s, method="log-euclidean"))]
    fn interpolate(&self, other: &PySpatialCompliance, s: f64, method: &str) -> PyResult<Self> {
        let m = crate::impedance_arms::spd_method(method)?;
        Ok(Self {
            inner: self.inner.interpolate(&other.inner, s, m).or_raise()?,
        })
    }

    fn __repr__(&self) -> String {
        let g = self.inner.translational_stiffnesses();
        let l = self.inner.co_stiffnesses();
        format!(
            "SpatialCompliance(gamma_t=[{:?}, {:?}, {:?}], lambda_o=[{:?}, {:?}, {:?}])",
            g.x, g.y, g.z, l.x, l.y, l.z
        )
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let cls = py.get_type::<PySpatialCompliance>();
        let args = (
            rotation_to_py(py, self.inner.principal_directions()),
            vector_to_py(py, self.inner.translational_stiffnesses().as_slice()),
            vector_to_py(py, self.inner.co_stiffnesses().as_slice()),
        )
            .into_pyobject(py)?;
        PyTuple::new(py, [cls.into_any(), args.into_any()])
    }
}

/// The spatial damping family of eq. 24–29.
///
/// `SpatialDamping(R_t, gamma_t, lambda_o)`: principal directions `R̂_t`, damping coefficients `gamma_t` > 0
/// [N·s/m], co-damping coefficients `lambda_o` ≥ 0 with at least two positive [N·m·s]. Velocities are body
/// twists `[v_b; ω_b]` (6,). Body wrench `[R_rᵀ B_t Δṗ; (tr Λ̂ − Λ̂)(ω_r − ω_v)]`, `Δṗ = R_r v_r − R_v v_v`.
#[pyclass(name = "SpatialDamping", module = "kinestat._native", frozen)]
pub struct PySpatialDamping {
    /// The Rust damping.
    pub inner: SpatialDamping,
}

#[pymethods]
impl PySpatialDamping {
    #[new]
    #[pyo3(signature = (R_t, gamma_t, lambda_o))]
    #[allow(non_snake_case)]
    fn new(
        R_t: &Bound<'_, PyAny>,
        gamma_t: &Bound<'_, PyAny>,
        lambda_o: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let inner = SpatialDamping::new(
            rotation3(R_t, "R_t")?,
            vector3(gamma_t, "gamma_t")?,
            vector3(lambda_o, "lambda_o")?,
        )
        .or_raise()?;
        Ok(Self { inner })
    }

    /// `R̂_t` (3×3).
    #[getter(R_t)]
    fn r_t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rotation_to_py(py, self.inner.principal_directions())
    }

    /// `(γ̂_1t, γ̂_2t, γ̂_3t)` [N·s/m].
    #[getter]
    fn gamma_t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_to_py(py, self.inner.translational_dampings().as_slice())
    }

    /// `(λ̂_1o, λ̂_2o, λ̂_3o)` [N·m·s].
    #[getter]
    fn lambda_o<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_to_py(py, self.inner.co_dampings().as_slice())
    }

    /// `B_t = R̂_t Γ̂_t R̂_tᵀ` (3×3).
    #[getter(B_t)]
    fn b_t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        matrix_to_py(py, self.inner.translational_damping())
    }

    /// `(λ̂2+λ̂3, λ̂3+λ̂1, λ̂1+λ̂2)`: rotational damping about the body axes (eq. 60).
    #[getter]
    fn rotational_dampings<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_to_py(py, self.inner.rotational_dampings().as_slice())
    }

    /// The family member moved by the rigid motion `sigma` (4×4): `R̂_t ↦ R_σ R̂_t` (Claim 3).
    fn moved_by(&self, sigma: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(Self {
            inner: self.inner.moved_by(&isometry(sigma, "sigma")?),
        })
    }

    /// The body wrench of eq. 27 (6,). `v_r`, `v_v`: body twists of the end-effector and virtual frames.
    #[pyo3(signature = (H_r, v_r, H_v, v_v=None))]
    #[allow(non_snake_case)]
    fn body_wrench<'py>(
        &self,
        py: Python<'py>,
        H_r: &Bound<'py, PyAny>,
        v_r: &Bound<'py, PyAny>,
        H_v: &Bound<'py, PyAny>,
        v_v: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let r = MovingFrame::new(isometry(H_r, "H_r")?, body_twist(Some(v_r), "v_r")?);
        let v = MovingFrame::new(isometry(H_v, "H_v")?, body_twist(v_v, "v_v")?);
        Ok(wrench_to_py(
            py,
            &self.inner.body_wrench(&r, &v).or_raise()?,
        ))
    }

    /// The body wrench of `D'` (eq. 29), independent of the virtual frame (6,).
    #[pyo3(signature = (H_r, v_r))]
    #[allow(non_snake_case)]
    fn body_wrench_inertial<'py>(
        &self,
        py: Python<'py>,
        H_r: &Bound<'py, PyAny>,
        v_r: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let r = MovingFrame::new(isometry(H_r, "H_r")?, body_twist(Some(v_r), "v_r")?);
        Ok(wrench_to_py(
            py,
            &self.inner.body_wrench_inertial(&r).or_raise()?,
        ))
    }

    /// The damping power of eq. 28 [W]; positive for any non-zero `v_r` when `v_v = 0` (Claim 4).
    #[pyo3(signature = (H_r, v_r, H_v, v_v=None))]
    #[allow(non_snake_case)]
    fn power(
        &self,
        H_r: &Bound<'_, PyAny>,
        v_r: &Bound<'_, PyAny>,
        H_v: &Bound<'_, PyAny>,
        v_v: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<f64> {
        let r = MovingFrame::new(isometry(H_r, "H_r")?, body_twist(Some(v_r), "v_r")?);
        let v = MovingFrame::new(isometry(H_v, "H_v")?, body_twist(v_v, "v_v")?);
        self.inner.power(&r, &v).or_raise()
    }

    fn __repr__(&self) -> String {
        let g = self.inner.translational_dampings();
        let l = self.inner.co_dampings();
        format!(
            "SpatialDamping(gamma_t=[{:?}, {:?}, {:?}], lambda_o=[{:?}, {:?}, {:?}])",
            g.x, g.y, g.z, l.x, l.y, l.z
        )
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let cls = py.get_type::<PySpatialDamping>();
        let args = (
            rotation_to_py(py, self.inner.principal_directions()),
            vector_to_py(py, self.inner.translational_dampings().as_slice()),
            vector_to_py(py, self.inner.co_dampings().as_slice()),
        )
            .into_pyobject(py)?;
        PyTuple::new(py, [cls.into_any(), args.into_any()])
    }
}

/// The spatial impedance controller of eq. 31/41 for a serial arm (its tip frame is the end-effector frame).
///
/// `ImpedanceController(chain, compliance, damping=None, inertial_damping=False, joint_damping=None,
/// force_feedback_scale=1.0)`: `damping` a `SpatialDamping` (eq. 35, or eq. 36 with `inertial_damping=True`),
/// or `joint_damping` an n×n symmetric positive definite `B_j` (eq. 41); `γ = force_feedback_scale > 0`.
#[pyclass(name = "ImpedanceController", module = "kinestat._native", frozen)]
pub struct PyImpedanceController {
    pub(crate) inner: ImpedanceController,
}

impl PyImpedanceController {
    fn q(&self, obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
        vector(obj, what, Some(self.inner.chain().dof()))
    }

    fn optional_torques(
        &self,
        obj: Option<&Bound<'_, PyAny>>,
        what: &str,
    ) -> PyResult<Option<Vec<f64>>> {
        match obj {
            Some(o) if !o.is_none() => Ok(Some(self.q(o, what)?)),
            _ => Ok(None),
        }
    }
}

pub(crate) fn sensed(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Wrench> {
    match obj {
        Some(o) if !o.is_none() => Ok(Wrench::from_vector(
            &vector6(o, "sensed_wrench")?,
            Point3::origin(),
        )),
        _ => Ok(Wrench::zero(Point3::origin())),
    }
}

#[pymethods]
impl PyImpedanceController {
    #[new]
    #[pyo3(signature = (chain, compliance, damping=None, inertial_damping=false, joint_damping=None, force_feedback_scale=1.0))]
    fn new(
        chain: &PySerialChain,
        compliance: &PySpatialCompliance,
        damping: Option<&PySpatialDamping>,
        inertial_damping: bool,
        joint_damping: Option<&Bound<'_, PyAny>>,
        force_feedback_scale: f64,
    ) -> PyResult<Self> {
        let n = chain.chain.dof();
        let law = match (damping, joint_damping.filter(|b| !b.is_none())) {
            (Some(_), Some(_)) => {
                return Err(crate::errors::invalid_input(
                    "damping",
                    "give either damping (a SpatialDamping) or joint_damping (B_j), not both",
                ))
            }
            (Some(d), None) if inertial_damping => DampingLaw::Inertial(d.inner),
            (Some(d), None) => DampingLaw::Spatial(d.inner),
            (None, Some(b)) => DampingLaw::Joint(dmatrix(b, "joint_damping", Some(n), Some(n))?),
            (None, None) => DampingLaw::None,
        };
        let inner = ImpedanceController::new(
            chain.chain.clone(),
            compliance.inner,
            law,
            force_feedback_scale,
        )
        .or_raise()?;
        Ok(Self { inner })
    }

    /// The number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.chain().dof()
    }

    /// The force-feedback scale `γ`.
    #[getter]
    fn force_feedback_scale(&self) -> f64 {
        self.inner.force_feedback_scale()
    }

    /// `τ_comp = ∂(U∘L)/∂θ = Jᵀ w_comp` (eq. 32), shape (n,).
    #[pyo3(signature = (q, H_v))]
    #[allow(non_snake_case)]
    fn compliance_torque<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        H_v: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self.q(q, "q")?;
        let h_v = isometry(H_v, "H_v")?;
        let mut ws = self.inner.workspace();
        let mut tau = vec![0.0; q.len()];
        self.inner
            .compliance_torque_into(&q, &h_v, &mut ws, &mut tau)
            .or_raise()?;
        Ok(vector_to_py(py, &tau))
    }

    /// The damping torque of the configured law (eq. 35, 36 or `B_j θ̇`), shape (n,). `H_v`, `v_v` are the virtual
    /// frame and its body twist (used by eq. 35 only; default identity / at rest).
    #[pyo3(signature = (q, qdot, H_v=None, v_v=None))]
    #[allow(non_snake_case)]
    fn damping_torque<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qdot: &Bound<'py, PyAny>,
        H_v: Option<&Bound<'py, PyAny>>,
        v_v: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self.q(q, "q")?;
        let qdot = self.q(qdot, "qdot")?;
        let h_v = match H_v {
            Some(h) if !h.is_none() => isometry(h, "H_v")?,
            _ => Isometry3::identity(),
        };
        let virt = MovingFrame::new(h_v, body_twist(v_v, "v_v")?);
        let mut ws = self.inner.workspace();
        let mut tau = vec![0.0; q.len()];
        self.inner
            .damping_torque_into(&q, &qdot, &virt, &mut ws, &mut tau)
            .or_raise()?;
        Ok(vector_to_py(py, &tau))
    }

    /// `τ_ff = (γ − 1) Jᵀ [R_r f_s; R_r m_s]` (eq. 40) for a sensed body wrench `[f_s; m_s]` (6,).
    fn force_feedback_torque<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        sensed_wrench: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self.q(q, "q")?;
        let w = sensed(Some(sensed_wrench))?;
        let mut ws = self.inner.workspace();
        let mut tau = vec![0.0; q.len()];
        self.inner
            .force_feedback_torque_into(&q, &w, &mut ws, &mut tau)
            .or_raise()?;
        Ok(vector_to_py(py, &tau))
    }

    /// The full law `τ_a = τ_−gr + τ_−fr − τ_comp − τ_damp + τ_ff` (eq. 31/41), shape (n,).
    #[pyo3(signature = (q, qdot, H_v, v_v=None, sensed_wrench=None, gravity=None, friction=None))]
    #[allow(non_snake_case, clippy::too_many_arguments)]
    fn torque<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qdot: &Bound<'py, PyAny>,
        H_v: &Bound<'py, PyAny>,
        v_v: Option<&Bound<'py, PyAny>>,
        sensed_wrench: Option<&Bound<'py, PyAny>>,
        gravity: Option<&Bound<'py, PyAny>>,
        friction: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self.q(q, "q")?;
        let qdot = self.q(qdot, "qdot")?;
        let virt = MovingFrame::new(isometry(H_v, "H_v")?, body_twist(v_v, "v_v")?);
        let grav = self.optional_torques(gravity, "gravity")?;
        let fric = self.optional_torques(friction, "friction")?;
        let input = ControlInput {
            q: &q,
            qdot: &qdot,
            virtual_frame: virt,
            sensed_wrench: sensed(sensed_wrench)?,
            gravity_compensation: grav.as_deref(),
            friction_compensation: fric.as_deref(),
        };
        let tau = self.inner.torque(&input).or_raise()?;
        Ok(vector_to_py(py, tau.as_slice()))
    }

    fn __repr__(&self) -> String {
        format!(
            "ImpedanceController(dof={}, force_feedback_scale={:?})",
            self.inner.chain().dof(),
            self.inner.force_feedback_scale()
        )
    }
}

/// The centre of compliance of a symmetric 6×6 stiffness `K` (linear-first) referred to `point` (§VI).
///
/// Returns a dict: `point` (3,), `stiffness` (6×6 at the centre), `coupling` (3×3, symmetric),
/// `translational_axes`, `rotational_axes` (3×3, columns, ascending compliance), `translational_compliances`,
/// `rotational_compliances` (3,). Raises `DegenerateGeometryError(kind='NoUniqueCentre')` when `tr(K_t)` is an
/// eigenvalue of the translational block, `SingularMatrixError` for a singular `K`.
#[pyfunction]
#[pyo3(signature = (K, point=None))]
#[allow(non_snake_case)]
fn centre_of_compliance<'py>(
    py: Python<'py>,
    K: &Bound<'py, PyAny>,
    point: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let k = matrix6(K, "K")?;
    let p = match point {
        Some(p) if !p.is_none() => point3(p, "point")?,
        _ => Point3::origin(),
    };
    let cc = centre_rs(&Stiffness::new(k, p)).or_raise()?;
    let d = PyDict::new(py);
    d.set_item("point", vector_to_py(py, cc.point.coords.as_slice()))?;
    d.set_item("stiffness", matrix_to_py(py, &cc.stiffness.matrix))?;
    d.set_item("coupling", matrix_to_py(py, &cc.coupling))?;
    d.set_item(
        "translational_axes",
        matrix_to_py(py, &cc.translational_axes),
    )?;
    d.set_item(
        "translational_compliances",
        vector_to_py(py, cc.translational_compliances.as_slice()),
    )?;
    d.set_item("rotational_axes", matrix_to_py(py, &cc.rotational_axes))?;
    d.set_item(
        "rotational_compliances",
        vector_to_py(py, cc.rotational_compliances.as_slice()),
    )?;
    Ok(d)
}

/// Add the impedance classes and functions to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySpatialCompliance>()?;
    m.add_class::<PySpatialDamping>()?;
    m.add_class::<PyImpedanceController>()?;
    m.add_function(wrap_pyfunction!(centre_of_compliance, m)?)?;
    crate::impedance_arms::register(m)?;
    Ok(())
}
