//! Bindings of `screw-core`: serial chains, screws, point shifts and adjoints.
//!
//! Conventions (unchanged from the Rust core): spatial vectors are linear-first, `t = [δp; δθ]`,
//! `w = [f; m]`, each referred to a reference point (default: the origin of the frame they are written in).

use crate::convert::{
    dmatrix, isometry, isometry_to_py, matrix6, matrix_to_py, point3, vector, vector3, vector6,
    vector_to_py, with_view,
};
use crate::errors::{guard, invalid_input, non_finite, raise, ErrorClass, Field, OrRaise};
use nalgebra::{
    Isometry3, Matrix6xX, Point3, Quaternion, Translation3, Unit, UnitQuaternion, Vector3,
};
use numpy::ndarray::Array3;
use numpy::{PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use screw_core::{
    adjoint, adjoint_dual, skew, twist_shift, wrench_shift, Compliance, DhOptions, Joint,
    JointKind, JointLimits, Line, Screw, SerialChain, Stiffness, Twist, Wrench,
};
use std::path::PathBuf;

/// Version tag of the pickled state of [`PySerialChain`], so old pickles fail loudly rather than silently.
/// Version 2 added the joint limits; version-1 states (no limits) load as unbounded joints.
const CHAIN_STATE_VERSION: u32 = 2;

fn kind_name(k: JointKind) -> &'static str {
    k.name()
}

fn parse_kind(s: &str) -> PyResult<JointKind> {
    s.parse()
        .map_err(|e: screw_core::names::UnknownName| invalid_input("joint_types", e.to_string()))
}

fn point_or_origin(obj: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<Point3<f64>> {
    obj.map_or(Ok(Point3::origin()), |p| point3(p, what))
}

/// An immutable serial chain of revolute/prismatic joints from a base frame to a tip frame.
///
/// Forward kinematics `fk(q)` is the 4×4 pose of the tip frame in the base frame; `jacobian(q, point)` the
/// geometric Jacobian, linear-first, base axes, at the tip origin or at `point` (tip-frame coordinates):
/// column `i` is `[z_i × (P − o_i); z_i]` (revolute) or `[z_i; 0]` (prismatic).
///
/// >>> import numpy as np, kinestat as ks
/// >>> arm = ks.SerialChain.from_dh([0.0, 0.0], [1.0, 1.0], [0.0, 0.0])
/// >>> arm.dof, arm.joint_types
/// (2, ['revolute', 'revolute'])
#[pyclass(name = "SerialChain", module = "kinestat._native", frozen)]
pub struct PySerialChain {
    /// The Rust chain.
    pub chain: SerialChain,
}

impl PySerialChain {
    /// Joint coordinates from a Python object, checked against `dof`.
    pub fn q(&self, obj: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
        vector(obj, "q", Some(self.chain.dof()))
    }
}

fn iso_state(t: &Isometry3<f64>) -> ([f64; 3], [f64; 4]) {
    let v = t.translation.vector;
    let q = t.rotation.coords; // (i, j, k, w)
    ([v.x, v.y, v.z], [q[0], q[1], q[2], q[3]])
}

fn iso_from_state(tr: [f64; 3], q: [f64; 4]) -> PyResult<Isometry3<f64>> {
    if !tr.iter().chain(q.iter()).all(|x| x.is_finite()) {
        return Err(crate::errors::non_finite("pose"));
    }
    let quat = Quaternion::new(q[3], q[0], q[1], q[2]);
    let norm = quat.norm();
    // Pickled quaternions are already unit: keep their bits; anything else is normalised or rejected.
    let rot = if (norm - 1.0).abs() < 1e-12 {
        UnitQuaternion::new_unchecked(quat)
    } else if norm > 0.0 {
        UnitQuaternion::from_quaternion(quat)
    } else {
        return Err(invalid_input("pose", "zero quaternion in chain state"));
    };
    Ok(Isometry3::from_parts(
        Translation3::new(tr[0], tr[1], tr[2]),
        rot,
    ))
}

type JointState = (String, String, [f64; 3], [f64; 4], [f64; 3], f64, [f64; 2]);
type ChainState = (u32, Vec<JointState>, ([f64; 3], [f64; 4]));
/// The state before joint limits were pickled.
type JointStateV1 = (String, String, [f64; 3], [f64; 4], [f64; 3], f64);
type ChainStateV1 = (u32, Vec<JointStateV1>, ([f64; 3], [f64; 4]));

/// Joint limits from an `(n, 2)` array of `[lower, upper]` rows (`±inf` allowed, NaN refused by the core).
fn limits_from_py(obj: &Bound<'_, PyAny>, n: usize) -> PyResult<Vec<JointLimits>> {
    with_view(obj, "limits", &[Some(n), Some(2)], false, |v| {
        (0..n)
            .map(|i| JointLimits {
                lower: v[[i, 0]],
                upper: v[[i, 1]],
            })
            .collect()
    })
}

fn chain_state(chain: &SerialChain) -> ChainState {
    let joints = chain
        .joints()
        .iter()
        .map(|j| {
            let (t, q) = iso_state(&j.origin);
            let a = j.axis.into_inner();
            (
                j.name.clone(),
                kind_name(j.kind).to_owned(),
                t,
                q,
                [a.x, a.y, a.z],
                j.offset,
                [j.limits.lower, j.limits.upper],
            )
        })
        .collect();
    (CHAIN_STATE_VERSION, joints, iso_state(chain.tip()))
}

/// Rebuild a chain from the state written by `SerialChain.__reduce__` (the unpickling entry point).
#[pyfunction]
pub fn _chain_from_state(state: &Bound<'_, PyAny>) -> PyResult<PySerialChain> {
    let version: u32 = state.get_item(0)?.extract()?;
    let (joints, tip) = match version {
        CHAIN_STATE_VERSION => {
            let (_, joints, tip): ChainState = state.extract()?;
            (joints, tip)
        }
        1 => {
            let (_, joints, tip): ChainStateV1 = state.extract()?;
            let unbounded = [f64::NEG_INFINITY, f64::INFINITY];
            let joints = joints
                .into_iter()
                .map(|(n, k, t, q, a, o)| (n, k, t, q, a, o, unbounded))
                .collect();
            (joints, tip)
        }
        _ => {
            return Err(invalid_input(
                "state",
                format!("SerialChain state version {version} is not supported (expected {CHAIN_STATE_VERSION})"),
            ))
        }
    };
    let mut out = Vec::with_capacity(joints.len());
    for (name, kind, t, q, axis, offset, [lower, upper]) in joints {
        let axis = Vector3::new(axis[0], axis[1], axis[2]);
        let n = axis.norm();
        let axis = if (n - 1.0).abs() < 1e-12 {
            Unit::new_unchecked(axis)
        } else {
            Unit::try_new(axis, 0.0).ok_or_else(|| invalid_input("state", "zero joint axis"))?
        };
        let mut j = Joint::new(name, parse_kind(&kind)?, iso_from_state(t, q)?, axis);
        j.offset = offset;
        j.limits = JointLimits { lower, upper };
        out.push(j);
    }
    let chain = SerialChain::new(out, iso_from_state(tip.0, tip.1)?).or_raise()?;
    Ok(PySerialChain { chain })
}

#[pymethods]
impl PySerialChain {
    /// Build from a DH table (metres, radians): standard `A_i = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i)`, or modified
    /// (Craig) `A_i = Rx(α_{i−1}) Tx(a_{i−1}) Rz(θ_i) Tz(d_i)`; `offset` is added to `q`, `joint_types` is a
    /// list of `'revolute'`/`'prismatic'` (or `'R'`/`'P'`). `limits` is an `(n, 2)` array of `[lower, upper]`
    /// rows (radians / metres, `±inf` where unbounded); without it every joint is unbounded.
    ///
    /// >>> import numpy as np, kinestat as ks
    /// >>> slider = ks.SerialChain.from_dh([0.0], [0.0], [0.0], joint_types=["P"])
    /// >>> float(slider.fk([0.25])[2, 3])
    /// 0.25
    /// >>> ks.SerialChain.from_dh([0.0], [1.0], [0.0], limits=[[-1.0, 2.0]]).limits
    /// array([[-1.,  2.]])
    /// >>> ks.SerialChain.from_dh([0.0, 0.0], [1.0], [0.0, 0.0])
    /// Traceback (most recent call last):
    /// ...
    /// kinestat.errors.DimensionError: a: expected length 2, found 1
    #[staticmethod]
    #[pyo3(signature = (d, a, alpha, offset=None, joint_types=None, modified=false, limits=None))]
    #[allow(clippy::too_many_arguments)]
    fn from_dh(
        d: &Bound<'_, PyAny>,
        a: &Bound<'_, PyAny>,
        alpha: &Bound<'_, PyAny>,
        offset: Option<&Bound<'_, PyAny>>,
        joint_types: Option<Vec<String>>,
        modified: bool,
        limits: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let d = vector(d, "d", None)?;
        let a = vector(a, "a", None)?;
        let alpha = vector(alpha, "alpha", None)?;
        let offset = offset.map(|o| vector(o, "offset", None)).transpose()?;
        let joint_kinds = joint_types
            .map(|v| {
                v.iter()
                    .map(|s| parse_kind(s))
                    .collect::<PyResult<Vec<_>>>()
            })
            .transpose()?;
        let opts = DhOptions {
            offset,
            joint_kinds,
            modified,
        };
        let chain = guard(|| SerialChain::from_dh_with(&d, &a, &alpha, &opts).or_raise())?;
        let chain = match limits {
            Some(l) => chain
                .with_limits(&limits_from_py(l, chain.dof())?)
                .or_raise()?,
            None => chain,
        };
        Ok(Self { chain })
    }

    /// Load the chain from `base_link` to `tip_link` of a URDF file (fixed joints folded in).
    #[staticmethod]
    fn from_urdf(path: PathBuf, base_link: &str, tip_link: &str) -> PyResult<Self> {
        let chain = guard(|| SerialChain::from_urdf_file(&path, base_link, tip_link).or_raise())?;
        Ok(Self { chain })
    }

    /// Load the chain from `base_link` to `tip_link` of a URDF document given as a string.
    ///
    /// >>> import kinestat as ks
    /// >>> xml = '''<robot name="r"><link name="base"/><link name="l1"/><link name="tool"/>
    /// ...   <joint name="j1" type="continuous"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/></joint>
    /// ...   <joint name="f" type="fixed"><parent link="l1"/><child link="tool"/><origin xyz="1 0 0"/></joint>
    /// ... </robot>'''
    /// >>> arm = ks.SerialChain.from_urdf_string(xml, "base", "tool")
    /// >>> arm.dof, arm.joint_names
    /// (1, ['j1'])
    /// >>> ks.SerialChain.from_urdf_string(xml, "base", "nowhere")
    /// Traceback (most recent call last):
    /// ...
    /// kinestat.errors.UrdfError: URDF link `nowhere` not found
    #[staticmethod]
    fn from_urdf_string(xml: &str, base_link: &str, tip_link: &str) -> PyResult<Self> {
        let chain = guard(|| SerialChain::from_urdf_str(xml, base_link, tip_link).or_raise())?;
        Ok(Self { chain })
    }

    /// The number of moving joints `n`.
    #[getter]
    fn dof(&self) -> usize {
        self.chain.dof()
    }

    /// The joint names, base to tip.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.chain.joints().iter().map(|j| j.name.clone()).collect()
    }

    /// The joint limits, base to tip: an `(n, 2)` float64 array of `[lower, upper]` rows (radians for revolute,
    /// metres for prismatic joints), `-inf`/`inf` where a joint is unbounded (DH chains unless given `limits`,
    /// URDF `continuous` joints and joints without `<limit>`).
    ///
    /// >>> import kinestat as ks
    /// >>> ks.SerialChain.from_dh([0.0, 0.0], [1.0, 1.0], [0.0, 0.0]).limits
    /// array([[-inf,  inf],
    ///        [-inf,  inf]])
    #[getter]
    fn limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let l = self.chain.limits();
        let m =
            nalgebra::DMatrix::from_fn(
                l.len(),
                2,
                |i, j| {
                    if j == 0 {
                        l[i].lower
                    } else {
                        l[i].upper
                    }
                },
            );
        matrix_to_py(py, &m)
    }

    /// A copy with the joint limits replaced: `limits` is an `(n, 2)` array of `[lower, upper]` rows
    /// (`±inf` where unbounded).
    ///
    /// >>> import numpy as np, kinestat as ks
    /// >>> arm = ks.SerialChain.from_dh([0.0], [1.0], [0.0]).with_limits([[-np.pi / 2, np.pi / 2]])
    /// >>> arm.limits.round(4)
    /// array([[-1.5708,  1.5708]])
    /// >>> arm.with_limits([[1.0, -1.0]])
    /// Traceback (most recent call last):
    /// ...
    /// kinestat.errors.InvalidInputError: joint `joint1`: invalid limits [1, -1]
    fn with_limits(&self, limits: &Bound<'_, PyAny>) -> PyResult<Self> {
        let l = limits_from_py(limits, self.chain.dof())?;
        Ok(Self {
            chain: self.chain.with_limits(&l).or_raise()?,
        })
    }

    /// `n` postures drawn uniformly inside the joint limits, an `(n, dof)` float64 array, reproducible from
    /// `seed`. Every joint needs finite limits (`InvalidInputError` naming the first unbounded joint otherwise:
    /// give it a range with `with_limits`).
    ///
    /// >>> import numpy as np, kinestat as ks
    /// >>> arm = ks.SerialChain.from_dh([0.0] * 2, [1.0] * 2, [0.0] * 2, limits=[[-1, 1], [0, 0.5]])
    /// >>> q = arm.sample_within_limits(1000, seed=7)
    /// >>> q.shape, bool((q[:, 1] >= 0).all() and (q[:, 1] <= 0.5).all())
    /// ((1000, 2), True)
    #[pyo3(signature = (n, seed=0))]
    fn sample_within_limits<'py>(
        &self,
        py: Python<'py>,
        n: usize,
        seed: u64,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.chain.sample_within_limits(n, seed).or_raise()?;
        Ok(matrix_to_py(py, &q))
    }

    /// The joint types (`'revolute'` / `'prismatic'`), base to tip.
    #[getter]
    fn joint_types(&self) -> Vec<&'static str> {
        self.chain
            .joints()
            .iter()
            .map(|j| kind_name(j.kind))
            .collect()
    }

    /// Forward kinematics: the 4×4 pose of the tip frame in the base frame.
    ///
    /// >>> import numpy as np, kinestat as ks
    /// >>> arm = ks.SerialChain.from_dh([0.0, 0.0], [1.0, 1.0], [0.0, 0.0])
    /// >>> arm.fk([np.pi / 2, 0.0])[:3, 3].round(12) + 0.0
    /// array([0., 2., 0.])
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.q(q)?;
        let t = guard(|| self.chain.base_from_tip(&q).or_raise())?;
        Ok(isometry_to_py(py, &t))
    }

    /// The 4×4 poses of every joint frame (on its axis, after its motion), base to tip, and then the tip frame:
    /// shape `(n + 1, 4, 4)`.
    ///
    /// >>> import kinestat as ks
    /// >>> ks.SerialChain.from_dh([0.0, 0.0], [1.0, 1.0], [0.0, 0.0]).joint_frames([0.0, 0.0])[:, 0, 3]
    /// array([0., 1., 2.])
    fn joint_frames<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let q = self.q(q)?;
        let frames = guard(|| self.chain.base_from_joints(&q).or_raise())?;
        let out = Array3::from_shape_fn((frames.len(), 4, 4), |(k, i, j)| {
            frames[k].to_homogeneous()[(i, j)]
        });
        Ok(PyArray3::from_owned_array(py, out))
    }

    /// Geometric Jacobian `(6, n)`, linear-first, base axes, at the tip origin or at `point` (tip-frame
    /// coordinates): `[δp_P; δθ] = J δq`.
    ///
    /// >>> import kinestat as ks
    /// >>> arm = ks.SerialChain.from_dh([0.0], [1.0], [0.0])
    /// >>> arm.jacobian([0.0])[:, 0]          # the tip at (1, 0, 0) moves along +y, turning about +z
    /// array([0., 1., 0., 0., 0., 1.])
    /// >>> float(arm.jacobian([0.0], point=[0.5, 0.0, 0.0])[1, 0])
    /// 1.5
    #[pyo3(signature = (q, point=None))]
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        point: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.q(q)?;
        let p = point_or_origin(point, "point")?;
        let mut j = Matrix6xX::zeros(self.chain.dof());
        guard(|| self.chain.jacobian_into(&q, &p, &mut j).or_raise())?;
        Ok(matrix_to_py(py, &j))
    }

    /// Kinematic Hessian `(6, n, n)`: `H[:, i, j] = ∂J[:, i]/∂q_j`, the derivative of the Jacobian at the tip
    /// origin or at `tool_point` (tip coordinates), linear-first, base axes (revolute and prismatic joints).
    ///
    /// >>> import kinestat as ks
    /// >>> arm = ks.SerialChain.from_dh([0.0], [1.0], [0.0])
    /// >>> arm.hessian([0.0])[:, 0, 0]         # J = [-sin q, cos q, 0, 0, 0, 1], so dJ/dq = [-1, 0, ...]
    /// array([-1.,  0.,  0.,  0.,  0.,  0.])
    #[pyo3(signature = (q, tool_point=None))]
    fn hessian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        tool_point: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        guard(|| crate::loaded::hessian(py, &self.chain, q, tool_point))
    }

    /// :meth:`hessian` for every row of `qs` `(N, n)`: `(N, 6, n, n)`, in parallel, GIL released.
    ///
    /// >>> import numpy as np, kinestat as ks
    /// >>> arm = ks.SerialChain.from_dh([0.0, 0.0], [1.0, 1.0], [0.0, 0.0])
    /// >>> arm.hessian_batch(np.zeros((3, 2))).shape
    /// (3, 6, 2, 2)
    #[pyo3(signature = (qs, tool_point=None))]
    fn hessian_batch<'py>(
        &self,
        py: Python<'py>,
        qs: &Bound<'py, PyAny>,
        tool_point: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, numpy::PyArray4<f64>>> {
        guard(|| crate::loaded::hessian_batch(py, &self.chain, qs, tool_point))
    }

    /// Body Jacobian `(6, n)`: the tip twist at the tip origin in tip axes, linear-first.
    ///
    /// >>> import kinestat as ks
    /// >>> arm = ks.SerialChain.from_dh([0.0], [1.0], [0.0])
    /// >>> round(float(arm.body_jacobian([0.3])[1, 0]), 12)   # in tip axes the tip always moves along its y
    /// 1.0
    fn body_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.q(q)?;
        let j = guard(|| self.chain.body_jacobian(&q).or_raise())?;
        Ok(matrix_to_py(py, &j))
    }

    /// A copy with the tip frame moved by the 4×4 rigid transform `tip_from_tool`.
    ///
    /// >>> import numpy as np, kinestat as ks
    /// >>> T = np.eye(4); T[0, 3] = 0.5
    /// >>> float(ks.SerialChain.from_dh([0.0], [1.0], [0.0]).with_tool(T).fk([0.0])[0, 3])
    /// 1.5
    fn with_tool(&self, tip_from_tool: &Bound<'_, PyAny>) -> PyResult<Self> {
        let t = isometry(tip_from_tool, "tip_from_tool")?;
        Ok(Self {
            chain: self.chain.with_tool(t),
        })
    }

    fn __repr__(&self) -> String {
        let kinds: String = self
            .chain
            .joints()
            .iter()
            .map(|j| match j.kind {
                JointKind::Revolute => 'R',
                _ => 'P',
            })
            .collect();
        format!(
            "SerialChain(dof={}, joints='{}', names={:?})",
            self.chain.dof(),
            kinds,
            self.joint_names()
        )
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PySerialChain>()
            .map(|o| o.get().chain == self.chain)
            .unwrap_or(false)
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let f = py
            .import("kinestat._native")?
            .getattr("_chain_from_state")?;
        let state = chain_state(&self.chain).into_pyobject(py)?;
        PyTuple::new(py, [f, PyTuple::new(py, [state])?.into_any()])
    }
}

/// The screw of a twist or wrench: `kind` is `'finite'`, `'infinite_pitch'` (a pure couple / pure translation)
/// or `'zero'`.
///
/// Finite: `direction` (unit), `point` (the axis point nearest the reference point, absolute coordinates),
/// `pitch` and `magnitude` (`|f|` or `|δθ|`). Infinite pitch: `direction` and `magnitude` (`|m|` or `|δp|`),
/// `point is None`, `pitch == inf`. Zero: `direction`, `point` and `pitch` are `None`, `magnitude == 0`.
///
/// >>> import kinestat as ks
/// >>> s = ks.Screw([0, 0, 2.0], [1, 0, 0], 0.5, 1.0)      # direction is normalised
/// >>> s.kind, s.direction.tolist(), s.pitch
/// ('finite', [0.0, 0.0, 1.0], 0.5)
/// >>> s.to_wrench().tolist()                              # m = λ f + p × f about the origin
/// [0.0, 0.0, 1.0, 0.0, -1.0, 0.5]
#[pyclass(name = "Screw", module = "kinestat._native", frozen)]
#[derive(Clone)]
pub struct PyScrew {
    /// The Rust screw.
    pub screw: Screw,
}

fn unit_direction(obj: &Bound<'_, PyAny>) -> PyResult<Unit<Vector3<f64>>> {
    let d = vector3(obj, "direction")?;
    // An already-unit direction keeps its bits, so that pickling round-trips exactly.
    if (d.norm() - 1.0).abs() <= 4.0 * f64::EPSILON {
        return Ok(Unit::new_unchecked(d));
    }
    Unit::try_new(d, 0.0).ok_or_else(|| {
        raise(
            ErrorClass::DegenerateGeometry,
            "ZeroDirection",
            "direction has zero length".to_owned(),
            &[("what", Field::from("direction"))],
        )
    })
}

fn positive(x: f64, what: &str) -> PyResult<f64> {
    if !x.is_finite() {
        Err(crate::errors::non_finite(what))
    } else if x <= 0.0 {
        Err(invalid_input(what, format!("{what} must be > 0, got {x}")))
    } else {
        Ok(x)
    }
}

#[pymethods]
impl PyScrew {
    /// A finite-pitch screw along the line through `point` with unit `direction` (normalised here).
    #[new]
    fn new(
        direction: &Bound<'_, PyAny>,
        point: &Bound<'_, PyAny>,
        pitch: f64,
        magnitude: f64,
    ) -> PyResult<Self> {
        let direction = unit_direction(direction)?;
        let point = point3(point, "point")?;
        if !pitch.is_finite() {
            return Err(crate::errors::non_finite("pitch"));
        }
        let magnitude = positive(magnitude, "magnitude")?;
        Ok(Self {
            screw: Screw::Finite {
                axis: Line { direction, point },
                pitch,
                magnitude,
            },
        })
    }

    /// A pure couple (wrench) or pure translation (twist) of `magnitude` along `direction`.
    ///
    /// >>> import kinestat as ks
    /// >>> ks.Screw.infinite_pitch([0, 1, 0], 2.0).to_wrench().tolist()
    /// [0.0, 0.0, 0.0, 0.0, 2.0, 0.0]
    #[staticmethod]
    fn infinite_pitch(direction: &Bound<'_, PyAny>, magnitude: f64) -> PyResult<Self> {
        Ok(Self {
            screw: Screw::InfinitePitch {
                direction: unit_direction(direction)?,
                magnitude: positive(magnitude, "magnitude")?,
            },
        })
    }

    /// The zero screw (no load / no motion).
    ///
    /// >>> import kinestat as ks
    /// >>> ks.Screw.zero().kind, ks.Screw.zero().pitch
    /// ('zero', None)
    #[staticmethod]
    fn zero() -> Self {
        Self { screw: Screw::Zero }
    }

    /// `'finite'`, `'infinite_pitch'` or `'zero'`.
    #[getter]
    fn kind(&self) -> &'static str {
        match self.screw {
            Screw::Finite { .. } => "finite",
            Screw::InfinitePitch { .. } => "infinite_pitch",
            _ => "zero",
        }
    }

    /// The unit direction `(3,)`, or `None` for the zero screw.
    #[getter]
    fn direction<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        match &self.screw {
            Screw::Finite { axis, .. } => Some(vector_to_py(py, axis.direction.as_slice())),
            Screw::InfinitePitch { direction, .. } => Some(vector_to_py(py, direction.as_slice())),
            _ => None,
        }
    }

    /// The axis point `(3,)` nearest the reference point (finite pitch only, else `None`).
    #[getter]
    fn point<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.screw
            .axis()
            .map(|a| vector_to_py(py, a.point.coords.as_slice()))
    }

    /// The pitch: a float, `inf` for infinite pitch, `None` for zero.
    #[getter]
    fn pitch(&self) -> Option<f64> {
        self.screw.pitch()
    }

    /// `|f|` / `|δθ|` (finite), `|m|` / `|δp|` (infinite pitch), `0.0` (zero).
    #[getter]
    fn magnitude(&self) -> f64 {
        match self.screw {
            Screw::Finite { magnitude, .. } | Screw::InfinitePitch { magnitude, .. } => magnitude,
            _ => 0.0,
        }
    }

    /// The wrench `[f; m]` `(6,)` of this screw referred to `point` (default the origin).
    ///
    /// >>> import kinestat as ks
    /// >>> ks.Screw([0, 0, 1], [1, 0, 0], 0.0, 1.0).to_wrench(point=[1, 0, 0]).tolist()
    /// [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
    #[pyo3(signature = (point=None))]
    fn to_wrench<'py>(
        &self,
        py: Python<'py>,
        point: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let p = point_or_origin(point, "point")?;
        Ok(vector_to_py(
            py,
            self.screw.to_wrench(p).to_vector().as_slice(),
        ))
    }

    /// The twist `[δp; δθ]` `(6,)` of this screw referred to `point` (default the origin).
    ///
    /// >>> import kinestat as ks
    /// >>> ks.Screw([0, 0, 1], [0, 0, 0], 0.1, 2.0).to_twist().tolist()   # δp = ν δθ on the axis
    /// [0.0, 0.0, 0.2, 0.0, 0.0, 2.0]
    #[pyo3(signature = (point=None))]
    fn to_twist<'py>(
        &self,
        py: Python<'py>,
        point: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let p = point_or_origin(point, "point")?;
        Ok(vector_to_py(
            py,
            self.screw.to_twist(p).to_vector().as_slice(),
        ))
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyScrew>()
            .map(|o| o.get().screw == self.screw)
            .unwrap_or(false)
    }

    fn __repr__(&self) -> String {
        let v = |x: &[f64]| {
            format!(
                "[{}]",
                x.iter()
                    .map(|c| format!("{c:?}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        };
        match &self.screw {
            Screw::Finite {
                axis,
                pitch,
                magnitude,
            } => format!(
                "Screw(direction={}, point={}, pitch={pitch:?}, magnitude={magnitude:?})",
                v(axis.direction.as_slice()),
                v(axis.point.coords.as_slice())
            ),
            Screw::InfinitePitch {
                direction,
                magnitude,
            } => format!(
                "Screw.infinite_pitch(direction={}, magnitude={magnitude:?})",
                v(direction.as_slice())
            ),
            _ => "Screw.zero()".to_owned(),
        }
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let cls = py.get_type::<PyScrew>();
        match &self.screw {
            Screw::Finite {
                axis,
                pitch,
                magnitude,
            } => {
                let d = axis.direction.into_inner();
                let args = (
                    [d.x, d.y, d.z],
                    [axis.point.x, axis.point.y, axis.point.z],
                    *pitch,
                    *magnitude,
                )
                    .into_pyobject(py)?;
                PyTuple::new(py, [cls.into_any(), args.into_any()])
            }
            Screw::InfinitePitch {
                direction,
                magnitude,
            } => {
                let f = cls.getattr("infinite_pitch")?;
                let args =
                    ([direction.x, direction.y, direction.z], *magnitude).into_pyobject(py)?;
                PyTuple::new(py, [f, args.into_any()])
            }
            _ => {
                let f = cls.getattr("zero")?;
                PyTuple::new(py, [f, PyTuple::empty(py).into_any()])
            }
        }
    }
}

/// The screw of the wrench `w = [f; m]` `(6,)` referred to `point` (default the origin).
///
/// >>> import kinestat as ks
/// >>> s = ks.screw_of_wrench([0, 0, 1, 0, 0, 0.5], point=[1, 0, 0])
/// >>> s.kind, s.point.tolist(), s.pitch, s.magnitude
/// ('finite', [1.0, 0.0, 0.0], 0.5, 1.0)
/// >>> ks.screw_of_wrench([0, 0, 0, 0, 2.0, 0]).kind                 # a pure couple
/// 'infinite_pitch'
#[pyfunction]
#[pyo3(signature = (w, point=None))]
pub fn screw_of_wrench(
    w: &Bound<'_, PyAny>,
    point: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyScrew> {
    let v = vector6(w, "w")?;
    let p = point_or_origin(point, "point")?;
    let screw = guard(|| Wrench::from_vector(&v, p).screw().or_raise())?;
    Ok(PyScrew { screw })
}

/// The screw of the twist `t = [δp; δθ]` `(6,)` referred to `point` (default the origin).
///
/// >>> import kinestat as ks
/// >>> ks.screw_of_twist([1.0, 0, 0, 0, 0, 0]).kind, ks.screw_of_twist([0.0] * 6).kind
/// ('infinite_pitch', 'zero')
#[pyfunction]
#[pyo3(signature = (t, point=None))]
pub fn screw_of_twist(t: &Bound<'_, PyAny>, point: Option<&Bound<'_, PyAny>>) -> PyResult<PyScrew> {
    let v = vector6(t, "t")?;
    let p = point_or_origin(point, "point")?;
    let screw = guard(|| Twist::from_vector(&v, p).screw().or_raise())?;
    Ok(PyScrew { screw })
}

/// The skew matrix `S(v)` `(3, 3)` with `S(v) x = v × x`.
///
/// >>> import numpy as np, kinestat as ks
/// >>> (ks.skew([1.0, 2.0, 3.0]) @ [0.0, 0.0, 1.0]).tolist()       # (1, 2, 3) × z
/// [2.0, -1.0, 0.0]
#[pyfunction(name = "skew")]
pub fn py_skew<'py>(py: Python<'py>, v: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    Ok(matrix_to_py(py, &skew(&vector3(v, "v")?)))
}

/// `(6, 6)` map of twist coordinates from point `P` to `Q = P + d`: `[[I, −S(d)], [0, I]]`.
///
/// >>> import kinestat as ks
/// >>> (ks.twist_shift([1.0, 0, 0]) @ [0, 0, 0, 0, 0, 1.0]).tolist()
/// [0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
#[pyfunction(name = "twist_shift")]
pub fn py_twist_shift<'py>(
    py: Python<'py>,
    d: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    Ok(matrix_to_py(py, &twist_shift(&vector3(d, "d")?)))
}

/// `(6, 6)` map of wrench coordinates from point `P` to `Q = P + d`: `[[I, 0], [−S(d), I]]`.
///
/// >>> import kinestat as ks
/// >>> (ks.wrench_shift([0, 1.0, 0]) @ [1.0, 0, 0, 0, 0, 0]).tolist()  # a force x through the origin, about (0,1,0)
/// [1.0, 0.0, 0.0, 0.0, 0.0, 1.0]
#[pyfunction(name = "wrench_shift")]
pub fn py_wrench_shift<'py>(
    py: Python<'py>,
    d: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    Ok(matrix_to_py(py, &wrench_shift(&vector3(d, "d")?)))
}

/// The twist `t` `(6,)` given at `point`, referred to `new_point`: `δp_Q = δp_P + δθ × (Q − P)`.
///
/// >>> import kinestat as ks
/// >>> ks.twist_at([0, 0, 0, 0, 0, 1.0], [0, 0, 0], [1.0, 0, 0]).tolist()
/// [0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
#[pyfunction]
pub fn twist_at<'py>(
    py: Python<'py>,
    t: &Bound<'py, PyAny>,
    point: &Bound<'py, PyAny>,
    new_point: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let t = Twist::from_vector(&vector6(t, "t")?, point3(point, "point")?);
    let q = point3(new_point, "new_point")?;
    let out = finite_out(t.at(q).to_vector(), "twist_at (overflow)")?;
    Ok(vector_to_py(py, out.as_slice()))
}

/// The wrench `w` `(6,)` given at `point`, referred to `new_point`: `m_Q = m_P + (P − Q) × f`.
///
/// >>> import kinestat as ks
/// >>> ks.wrench_at([1.0, 0, 0, 0, 0, 0], [0, 1.0, 0], [0, 0, 0]).tolist()
/// [1.0, 0.0, 0.0, 0.0, 0.0, -1.0]
#[pyfunction]
pub fn wrench_at<'py>(
    py: Python<'py>,
    w: &Bound<'py, PyAny>,
    point: &Bound<'py, PyAny>,
    new_point: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let w = Wrench::from_vector(&vector6(w, "w")?, point3(point, "point")?);
    let q = point3(new_point, "new_point")?;
    let out = finite_out(w.at(q).to_vector(), "wrench_at (overflow)")?;
    Ok(vector_to_py(py, out.as_slice()))
}

/// The compliance `C` `(6, 6)` given at `point`, referred to `new_point`: `C_Q = X C_P Xᵀ`, `X = twist_shift(Q − P)`.
///
/// >>> import numpy as np, kinestat as ks
/// >>> C = ks.compliance_at(np.eye(6), [0, 0, 0], [0, 0, 1.0])
/// >>> bool(np.allclose(ks.compliance_at(C, [0, 0, 1.0], [0, 0, 0]), np.eye(6)))
/// True
#[pyfunction]
pub fn compliance_at<'py>(
    py: Python<'py>,
    c: &Bound<'py, PyAny>,
    point: &Bound<'py, PyAny>,
    new_point: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let c = Compliance::new(matrix6(c, "C")?, point3(point, "point")?);
    let q = point3(new_point, "new_point")?;
    Ok(matrix_to_py(
        py,
        &finite_out(c.at(q).matrix, "compliance_at (overflow)")?,
    ))
}

/// The stiffness `K` `(6, 6)` given at `point`, referred to `new_point`: `K_Q = X⁻ᵀ K_P X⁻¹`.
///
/// >>> import numpy as np, kinestat as ks
/// >>> K = ks.stiffness_at(np.eye(6), [0, 0, 0], [0.3, 0, 0])
/// >>> bool(np.allclose(K, np.linalg.inv(ks.compliance_at(np.eye(6), [0, 0, 0], [0.3, 0, 0]))))
/// True
#[pyfunction]
pub fn stiffness_at<'py>(
    py: Python<'py>,
    k: &Bound<'py, PyAny>,
    point: &Bound<'py, PyAny>,
    new_point: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let k = Stiffness::new(matrix6(k, "K")?, point3(point, "point")?);
    let q = point3(new_point, "new_point")?;
    Ok(matrix_to_py(
        py,
        &finite_out(k.at(q).matrix, "stiffness_at (overflow)")?,
    ))
}

/// The adjoint `Ad(T)` `(6, 6)` of a 4×4 rigid transform `a_from_b = (R, p)`: `[[R, S(p) R], [0, R]]`.
///
/// >>> import numpy as np, kinestat as ks
/// >>> T = np.eye(4); T[:3, 3] = [1.0, 0, 0]
/// >>> (ks.adjoint(T) @ [0, 0, 0, 0, 0, 1.0]).tolist()   # a rotation about b's z axis, seen at a's origin
/// [0.0, -1.0, 0.0, 0.0, 0.0, 1.0]
#[pyfunction(name = "adjoint")]
pub fn py_adjoint<'py>(
    py: Python<'py>,
    a_from_b: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    Ok(matrix_to_py(py, &adjoint(&isometry(a_from_b, "a_from_b")?)))
}

/// The dual adjoint `Ad(T)⁻ᵀ` `(6, 6)` mapping wrenches: `[[R, 0], [S(p) R, R]]`.
///
/// >>> import numpy as np, kinestat as ks
/// >>> T = np.eye(4); T[:3, 3] = [1.0, 0, 0]
/// >>> bool(np.allclose(ks.adjoint_dual(T), np.linalg.inv(ks.adjoint(T)).T))
/// True
#[pyfunction(name = "adjoint_dual")]
pub fn py_adjoint_dual<'py>(
    py: Python<'py>,
    a_from_b: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    Ok(matrix_to_py(
        py,
        &adjoint_dual(&isometry(a_from_b, "a_from_b")?),
    ))
}

/// The reciprocal product (pairing) `w · t = f·δp + m·δθ` of a twist and a wrench at the same point.
///
/// >>> import kinestat as ks
/// >>> ks.reciprocal_product([1.0, 0, 0, 0, 0, 2.0], [3.0, 0, 0, 0, 0, 1.0])
/// 5.0
#[pyfunction]
pub fn reciprocal_product(t: &Bound<'_, PyAny>, w: &Bound<'_, PyAny>) -> PyResult<f64> {
    let p = vector6(t, "t")?.dot(&vector6(w, "w")?);
    if p.is_finite() {
        Ok(p)
    } else {
        Err(non_finite("reciprocal_product (overflow)"))
    }
}

/// `m`, or `NonFiniteError` when finite inputs near `f64::MAX` overflowed: no inf/NaN reaches Python.
fn finite_out<R: nalgebra::Dim, C: nalgebra::Dim, S: nalgebra::RawStorage<f64, R, C>>(
    m: nalgebra::Matrix<f64, R, C, S>,
    what: &str,
) -> PyResult<nalgebra::Matrix<f64, R, C, S>> {
    if m.iter().all(|x| x.is_finite()) {
        Ok(m)
    } else {
        Err(non_finite(what))
    }
}

/// `(n, n)` matrix reader re-exported for the sibling binding modules' convenience.
pub fn square(obj: &Bound<'_, PyAny>, what: &str, n: usize) -> PyResult<nalgebra::DMatrix<f64>> {
    dmatrix(obj, what, Some(n), Some(n))
}

/// Add the screw-core classes and functions to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySerialChain>()?;
    m.add_class::<PyScrew>()?;
    m.add_function(wrap_pyfunction!(_chain_from_state, m)?)?;
    m.add_function(wrap_pyfunction!(screw_of_wrench, m)?)?;
    m.add_function(wrap_pyfunction!(screw_of_twist, m)?)?;
    m.add_function(wrap_pyfunction!(py_skew, m)?)?;
    m.add_function(wrap_pyfunction!(py_twist_shift, m)?)?;
    m.add_function(wrap_pyfunction!(py_wrench_shift, m)?)?;
    m.add_function(wrap_pyfunction!(twist_at, m)?)?;
    m.add_function(wrap_pyfunction!(wrench_at, m)?)?;
    m.add_function(wrap_pyfunction!(compliance_at, m)?)?;
    m.add_function(wrap_pyfunction!(stiffness_at, m)?)?;
    m.add_function(wrap_pyfunction!(py_adjoint, m)?)?;
    m.add_function(wrap_pyfunction!(py_adjoint_dual, m)?)?;
    m.add_function(wrap_pyfunction!(reciprocal_product, m)?)?;
    Ok(())
}
