//! Bindings of stiffness under load: the kinematic Hessian (`SerialChain.hessian`, `hessian_batch`), the loaded
//! tangent compliance and stiffness of `isocomp::loaded`, and the load-aware synthesis.
//!
//! The results are native immutable classes (`LoadedStiffness`, `PreloadedSynthesisResult`) with read-only
//! arrays; `kinestat/loaded.py` adds the documented Python signatures.

use crate::convert::{
    as_f64_array, dmatrix, matrix_to_py, point3, py_format, read_only, vector, vector6,
    vector_to_py, with_rows,
};
use crate::errors::{
    catch_panic, core_dimension_mismatch, core_non_finite, internal, invalid_input, raise,
    screw_error, ErrorClass, OrRaise,
};
use crate::isocomp::isotropy_error;
use crate::screw::PySerialChain;
use crate::synthesis::Spec;
use isocomp::loaded::{
    loaded_compliance, loaded_compliance_batch, synthesize_preloaded, LoadedError, LoadedParams,
    LoadedStiffness,
};
use nalgebra::{DMatrix, DVector, Matrix6, Matrix6xX, Point3};
use numpy::ndarray::{Array3, Array4};
use numpy::{PyArray3, PyArray4, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat, PyString, PyTuple};
use rayon::prelude::*;
use screw_core::{SerialChain, Wrench};

/// `LoadedError` → the matching `kinestat.errors` class, fields as attributes.
fn loaded_error(e: LoadedError) -> PyErr {
    let msg = e.to_string();
    match e {
        LoadedError::DimensionMismatch {
            what,
            expected,
            found,
        } => core_dimension_mismatch(msg, what, expected, found),
        LoadedError::NonFinite { what } => core_non_finite(msg, what),
        LoadedError::NonPositive { what, value } => raise(
            ErrorClass::InvalidInput,
            "NonPositive",
            msg,
            &[("what", what.into()), ("value", value.into())],
        ),
        LoadedError::Buckling {
            cond,
            min_singular_value,
        } => raise(
            ErrorClass::SingularMatrix,
            "Buckling",
            msg,
            &[
                ("cond", cond.into()),
                ("min_singular_value", min_singular_value.into()),
            ],
        ),
        LoadedError::NoCartesianStiffness { rank } => raise(
            ErrorClass::SingularMatrix,
            "NoCartesianStiffness",
            msg,
            &[("rank", rank.into())],
        ),
        LoadedError::Synthesis(e) => isotropy_error(e),
        LoadedError::Chain(e) => screw_error(e),
        // Non-exhaustive: a later variant still reaches Python as a KinestatError.
        #[allow(unreachable_patterns)]
        _ => raise(ErrorClass::Kinestat, "LoadedError", msg, &[]),
    }
}

impl<T> OrRaise<T> for Result<T, LoadedError> {
    fn or_raise(self) -> PyResult<T> {
        self.map_err(loaded_error)
    }
}

fn tool_point_or_origin(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Point3<f64>> {
    obj.map(|p| point3(p, "tool_point"))
        .transpose()
        .map(|p| p.unwrap_or_else(Point3::origin))
}

/// `(6, n, n)` C-order data of the Hessian `H[k, i, j] = ∂J[k, i]/∂q_j` from `h[j][(k, i)]`.
fn hessian_flat(h: &[Matrix6xX<f64>], out: &mut [f64]) {
    let n = h.len();
    for k in 0..6 {
        for i in 0..n {
            for (j, hj) in h.iter().enumerate() {
                out[(k * n + i) * n + j] = hj[(k, i)];
            }
        }
    }
}

/// `SerialChain.hessian`: `(6, n, n)`.
pub fn hessian<'py>(
    py: Python<'py>,
    chain: &SerialChain,
    q: &Bound<'py, PyAny>,
    tool_point: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    let n = chain.dof();
    let q = vector(q, "q", Some(n))?;
    let p = tool_point_or_origin(tool_point)?;
    let h = chain.jacobian_hessian(&q, &p).or_raise()?;
    let mut flat = vec![0.0; 6 * n * n];
    hessian_flat(&h, &mut flat);
    let a = Array3::from_shape_vec((6, n, n), flat).map_err(|e| internal(e.to_string()))?;
    Ok(PyArray3::from_owned_array(py, a))
}

/// `SerialChain.hessian_batch`: `(N, 6, n, n)`, in parallel, GIL released, one Jacobian and Hessian buffer
/// per rayon task (no allocation per posture beyond them).
pub fn hessian_batch<'py>(
    py: Python<'py>,
    chain: &SerialChain,
    qs: &Bound<'py, PyAny>,
    tool_point: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray4<f64>>> {
    let n = chain.dof();
    let p = tool_point_or_origin(tool_point)?;
    let (count, flat) = with_rows(qs, "qs", n, |count, rows| {
        let mut out = vec![0.0; count * 6 * n * n];
        let r = py.detach(|| {
            catch_panic(|| {
                out.par_chunks_mut((6 * n * n).max(1))
                    .zip(rows.par_chunks(n.max(1)))
                    .try_for_each_init(
                        || (Matrix6xX::zeros(n), vec![Matrix6xX::zeros(n); n]),
                        |(j, h), (slot, q)| {
                            chain.jacobian_hessian_into(q, &p, j, h)?;
                            hessian_flat(h, slot);
                            Ok::<(), screw_core::ScrewError>(())
                        },
                    )
            })
        });
        (count, r.map(|r| r.map(|()| out)))
    })?;
    let flat = flat.map_err(internal)?.or_raise()?;
    let a = Array4::from_shape_vec((count, 6, n, n), flat).map_err(|e| internal(e.to_string()))?;
    Ok(PyArray4::from_owned_array(py, a))
}

/// A joint stiffness `(n,)` (diagonal) or `(n, n)` (any: the total of passive and control).
fn joint_matrix(obj: &Bound<'_, PyAny>, what: &str, n: usize) -> PyResult<DMatrix<f64>> {
    if as_f64_array(obj, what)?.ndim() == 2 {
        dmatrix(obj, what, Some(n), Some(n))
    } else {
        Ok(DMatrix::from_diagonal(&DVector::from_vec(vector(
            obj,
            what,
            Some(n),
        )?)))
    }
}

fn params(tool_point: Option<&Bound<'_, PyAny>>, max_cond: f64) -> PyResult<LoadedParams> {
    if !max_cond.is_finite() || max_cond <= 0.0 {
        return Err(invalid_input(
            "max_cond",
            format!("max_cond must be a positive finite number, got {max_cond}"),
        ));
    }
    Ok(LoadedParams {
        tool_point: tool_point_or_origin(tool_point)?,
        max_cond,
    })
}

/// The wrench `[f; m]` referred to `wrench_point` (base coordinates), or to the tool point `P(q)` when `None`.
fn load(
    chain: &SerialChain,
    q: &[f64],
    w: &Bound<'_, PyAny>,
    what: &str,
    wrench_point: Option<&Bound<'_, PyAny>>,
    tool_point: &Point3<f64>,
) -> PyResult<Wrench> {
    let v = vector6(w, what)?;
    let p = match wrench_point {
        Some(p) => point3(p, "wrench_point")?,
        None => chain.base_from_tip(q).or_raise()? * tool_point,
    };
    Ok(Wrench::from_vector(&v, p))
}

/// The tangent stiffness of a loaded arm at one posture (`kinestat.loaded`), immutable; arrays float64,
/// read-only, linear-first at P.
///
/// `C` (6,6) tangent compliance `J (k − G)⁻¹ Jᵀ`; `K` (6,6) its inverse (`None` for fewer than six joints or a
/// singular posture); `G` (n,n) geometric stiffness of the load; `tangent` (n,n) `k − G`; `J` (6,n) at P;
/// `point` P (base); `wrench` the load referred to P; `K_sym`, `K_skew` and `relative_skew` split `K`.
///
/// >>> import kinestat as ks
/// >>> arm = ks.SerialChain.from_dh([0.0], [1.0], [0.0])
/// >>> s = ks.loaded(arm, [0.0], [100.0], [10.0, 0, 0, 0, 0, 0])
/// >>> s
/// LoadedStiffness(dof=1, |w|=10, relative_skew=n/a, has_K=False)
/// >>> float(s.tangent[0, 0]), s.C.flags.writeable
/// (110.0, False)
#[pyclass(name = "LoadedStiffness", module = "kinestat._native", frozen)]
pub struct PyLoadedStiffness {
    /// `C` (6,6): the tangent compliance `C_w = J (k − G)⁻¹ Jᵀ`.
    #[pyo3(get, name = "C")]
    c: Py<PyAny>,
    /// `K` (6,6): the tangent stiffness `C_w⁻¹`, `None` when `C_w` is singular.
    #[pyo3(get, name = "K")]
    k: Option<Py<PyAny>>,
    /// `G` (n,n): the geometric stiffness of the load, `∂(J(q)ᵀ w)/∂q`.
    #[pyo3(get, name = "G")]
    g: Py<PyAny>,
    /// `tangent` (n,n): `k − G`.
    #[pyo3(get)]
    tangent: Py<PyAny>,
    /// `J` (6,n): the Jacobian at P.
    #[pyo3(get, name = "J")]
    j: Py<PyAny>,
    /// `point` (3,): P in base coordinates.
    #[pyo3(get)]
    point: Py<PyAny>,
    /// `wrench` (6,): the load `[f; m]` referred to P.
    #[pyo3(get)]
    wrench: Py<PyAny>,
    /// The arguments of the `_loaded_compliance` call that made it (for pickling: it is rebuilt by that call).
    arguments: Option<Py<PyTuple>>,
    /// `K` itself, for the split.
    stiffness: Option<Matrix6<f64>>,
    dof: usize,
    wrench_norm: f64,
}

impl PyLoadedStiffness {
    fn new(py: Python<'_>, l: &LoadedStiffness) -> PyResult<Self> {
        Ok(Self {
            arguments: None,
            c: read_only(matrix_to_py(py, &l.compliance.matrix))?,
            k: l.stiffness
                .as_ref()
                .map(|k| read_only(matrix_to_py(py, &k.matrix)))
                .transpose()?,
            g: read_only(matrix_to_py(py, &l.geometric))?,
            tangent: read_only(matrix_to_py(py, &l.tangent))?,
            j: read_only(matrix_to_py(py, &l.j))?,
            point: read_only(vector_to_py(py, l.point.coords.as_slice()))?,
            wrench: read_only(vector_to_py(py, l.wrench.to_vector().as_slice()))?,
            stiffness: l.stiffness.as_ref().map(|k| k.matrix),
            dof: l.j.ncols(),
            wrench_norm: l.wrench.to_vector().norm(),
        })
    }

    fn k_or_raise(&self) -> PyResult<&Matrix6<f64>> {
        self.stiffness.as_ref().ok_or_else(|| {
            raise(
                ErrorClass::SingularMatrix,
                "NoCartesianStiffness",
                "the loaded compliance is singular: no Cartesian stiffness".into(),
                &[],
            )
        })
    }
}

/// `(kinestat._native.<function>, arguments)`: a result pickled as the call that made it.
fn reduce_by_call<'py>(
    py: Python<'py>,
    arguments: Option<&Py<PyTuple>>,
    function: &str,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
    let args = arguments.ok_or_else(|| {
        pyo3::exceptions::PyTypeError::new_err("cannot pickle a result not made by its call")
    })?;
    let rebuild = py
        .import(pyo3::intern!(py, "kinestat._native"))?
        .getattr(function)?;
    Ok((rebuild, args.bind(py).clone()))
}

#[pymethods]
impl PyLoadedStiffness {
    /// Pickled as the call that made it, rebuilt bit for bit on unpickling.
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        reduce_by_call(py, self.arguments.as_ref(), "_loaded_compliance")
    }
    /// `(K + Kᵀ)/2`: the conservative part of the loaded stiffness (`SingularMatrixError` without `K`).
    #[getter(K_sym)]
    fn k_sym<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let k = self.k_or_raise()?;
        Ok(matrix_to_py(py, &((k + k.transpose()) * 0.5)).into_any())
    }

    /// `(K − Kᵀ)/2`: the non-conservative part (zero unless the load has a couple).
    #[getter(K_skew)]
    fn k_skew<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let k = self.k_or_raise()?;
        Ok(matrix_to_py(py, &((k - k.transpose()) * 0.5)).into_any())
    }

    /// `‖K_skew‖_F / ‖K‖_F` (0 for `K = 0`).
    #[getter]
    fn relative_skew(&self) -> PyResult<f64> {
        let k = self.k_or_raise()?;
        Ok(relative_skew(k))
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let skew = self.stiffness.as_ref().map_or_else(
            || "n/a".to_owned(),
            |k| py_format(py, relative_skew(k), ".3g"),
        );
        format!(
            "LoadedStiffness(dof={}, |w|={}, relative_skew={skew}, has_K={})",
            self.dof,
            py_format(py, self.wrench_norm, ".4g"),
            if self.stiffness.is_some() {
                "True"
            } else {
                "False"
            }
        )
    }
}

fn relative_skew(k: &Matrix6<f64>) -> f64 {
    let norm = k.norm();
    if norm > 0.0 {
        ((k - k.transpose()) * 0.5).norm() / norm
    } else {
        0.0
    }
}

/// The loaded tangent compliance (and stiffness, when it exists) of `arm` at `q` with total joint stiffness
/// `k` under the dead load `wrench`, as used by `kinestat.loaded`, `loaded_compliance` and `loaded_stiffness`.
#[pyfunction]
#[pyo3(signature = (arm, q, k, wrench, tool_point=None, wrench_point=None, max_cond=1e12))]
#[allow(clippy::too_many_arguments)]
pub fn _loaded_compliance<'py>(
    py: Python<'py>,
    arm: &Bound<'py, PySerialChain>,
    q: &Bound<'py, PyAny>,
    k: &Bound<'py, PyAny>,
    wrench: &Bound<'py, PyAny>,
    tool_point: Option<&Bound<'py, PyAny>>,
    wrench_point: Option<&Bound<'py, PyAny>>,
    max_cond: f64,
) -> PyResult<PyLoadedStiffness> {
    let chain = &arm.get().chain;
    let n = chain.dof();
    let (q_in, k_in) = (q, k);
    let q = vector(q, "q", Some(n))?;
    let k = joint_matrix(k, "k", n)?;
    let params = params(tool_point, max_cond)?;
    let w = load(
        chain,
        &q,
        wrench,
        "wrench",
        wrench_point,
        &params.tool_point,
    )?;
    let l = py
        .detach(|| catch_panic(|| loaded_compliance(chain, &q, &k, &w, &params)))
        .map_err(internal)?
        .or_raise()?;
    let mut r = PyLoadedStiffness::new(py, &l)?;
    let none = || py.None().into_bound(py);
    r.arguments = Some(
        PyTuple::new(
            py,
            [
                arm.clone().into_any(),
                q_in.clone(),
                k_in.clone(),
                wrench.clone(),
                tool_point.cloned().unwrap_or_else(none),
                wrench_point.cloned().unwrap_or_else(none),
                PyFloat::new(py, max_cond).into_any(),
            ],
        )?
        .unbind(),
    );
    Ok(r)
}

/// `_loaded_compliance` over the rows of `qs` `(N, n)`, in parallel with the GIL released; the wrench
/// `[f; m]` is referred to each posture's tool point. Returns `(C, K)` stacked `(N, 6, 6)` (`K` is `None`
/// when some posture has no Cartesian stiffness). The first failing posture raises its error.
#[pyfunction]
#[pyo3(signature = (arm, qs, k, wrench, tool_point=None, max_cond=1e12))]
#[allow(clippy::type_complexity)]
pub fn _loaded_compliance_batch<'py>(
    py: Python<'py>,
    arm: &Bound<'py, PySerialChain>,
    qs: &Bound<'py, PyAny>,
    k: &Bound<'py, PyAny>,
    wrench: &Bound<'py, PyAny>,
    tool_point: Option<&Bound<'py, PyAny>>,
    max_cond: f64,
) -> PyResult<(Bound<'py, PyArray3<f64>>, Option<Bound<'py, PyArray3<f64>>>)> {
    let chain = &arm.get().chain;
    let n = chain.dof();
    let k = joint_matrix(k, "k", n)?;
    let params = params(tool_point, max_cond)?;
    let w = vector6(wrench, "wrench")?;
    let (count, results) = with_rows(qs, "qs", n, |count, rows| {
        let r = py.detach(|| catch_panic(|| loaded_compliance_batch(chain, rows, &k, &w, &params)));
        (count, r)
    })?;
    let results = results.map_err(internal)?.or_raise()?;
    let mut c = vec![0.0; count * 36];
    let mut kk = vec![0.0; count * 36];
    let mut all_k = true;
    for (idx, r) in results.into_iter().enumerate() {
        let l = r.or_raise()?;
        for row in 0..6 {
            for col in 0..6 {
                c[idx * 36 + row * 6 + col] = l.compliance.matrix[(row, col)];
                if let Some(s) = &l.stiffness {
                    kk[idx * 36 + row * 6 + col] = s.matrix[(row, col)];
                }
            }
        }
        all_k &= l.stiffness.is_some();
    }
    let c = Array3::from_shape_vec((count, 6, 6), c).map_err(|e| internal(e.to_string()))?;
    let kk = Array3::from_shape_vec((count, 6, 6), kk).map_err(|e| internal(e.to_string()))?;
    Ok((
        PyArray3::from_owned_array(py, c),
        all_k.then(|| PyArray3::from_owned_array(py, kk)),
    ))
}

/// The load-aware synthesis: the arguments of `_synthesize` and the `preload` `[f; m]` (referred to the tool
/// point, or to `preload_point` in base coordinates), as used by `kinestat.synthesize_preloaded`; the
/// result carries the unloaded synthesis of the same target (`unloaded`, as `synthesize` returns it).
#[pyfunction]
#[pyo3(signature = (arm, q, kp, cd, cr, preload, kind="local", arrangement="parallel", wrench=None,
                    twist_axis_offset=None, wrench_point=None, tool_point=None, max_cond=1e4,
                    project_offset=false, preload_point=None))]
#[allow(clippy::too_many_arguments)]
pub fn _synthesize_preloaded<'py>(
    py: Python<'py>,
    arm: &Bound<'py, PySerialChain>,
    q: &Bound<'py, PyAny>,
    kp: &Bound<'py, PyAny>,
    cd: f64,
    cr: f64,
    preload: &Bound<'py, PyAny>,
    kind: &str,
    arrangement: &str,
    wrench: Option<&Bound<'py, PyAny>>,
    twist_axis_offset: Option<&Bound<'py, PyAny>>,
    wrench_point: Option<&Bound<'py, PyAny>>,
    tool_point: Option<&Bound<'py, PyAny>>,
    max_cond: f64,
    project_offset: bool,
    preload_point: Option<&Bound<'py, PyAny>>,
) -> PyResult<PyPreloadedSynthesisResult> {
    let chain = &arm.get().chain;
    let q_in = q;
    let q = vector(q, "q", Some(chain.dof()))?;
    let req = Spec::parse(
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
    let lp = LoadedParams {
        tool_point: req.tool_point,
        ..LoadedParams::default()
    };
    let w0 = load(chain, &q, preload, "preload", preload_point, &lp.tool_point)?;
    let s = py
        .detach(|| {
            catch_panic(|| {
                let target = req.target(&q).map_err(LoadedError::from)?;
                synthesize_preloaded(
                    chain,
                    &q,
                    &req.kp,
                    &target,
                    req.arrangement,
                    &w0,
                    &req.params,
                    &lp,
                )
            })
        })
        .map_err(internal)?
        .or_raise()?;
    let unloaded = crate::synthesis::synthesize(
        py,
        arm,
        q_in,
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
        None,
        None,
    )?;
    let total_unloaded = s.unloaded.realise().or_raise()?.total_joint;
    let m = |a: &DMatrix<f64>| read_only(matrix_to_py(py, a));
    let v = |a: &[f64]| read_only(vector_to_py(py, a));
    let opt =
        |a: Option<&Bound<'py, PyAny>>| a.cloned().unwrap_or_else(|| py.None().into_bound(py));
    Ok(PyPreloadedSynthesisResult {
        q: v(&q)?,
        q_e: v(&s.q_e)?,
        preload: v(s.preload.to_vector().as_slice())?,
        point: v(s.preload.point.coords.as_slice())?,
        g: m(&s.geometric)?,
        kc: m(&s.kc_joint)?,
        cc: s.cc_joint.as_ref().map(m).transpose()?,
        total: m(&s.total_joint)?,
        tangent: m(&s.tangent)?,
        k_c: s
            .k_c
            .as_ref()
            .map(|k| read_only(matrix_to_py(py, &k.matrix)))
            .transpose()?,
        c: read_only(matrix_to_py(py, &s.c.matrix))?,
        c_target: read_only(matrix_to_py(py, &s.unloaded.target.compliance.matrix))?,
        kc_unloaded: m(&s.unloaded.kc_joint)?,
        total_unloaded: m(&total_unloaded)?,
        target_residual: s.target_residual,
        conservative: s.conservative,
        stable: s.stable,
        min_tangent_eigenvalue: s.min_tangent_eigenvalue,
        tangent_sym_eigenvalues: v(s.tangent_sym_eigenvalues.as_slice())?,
        kc_skew_norm: s.kc_parts.skew_norm,
        kc_norm: s.kc_parts.norm,
        preload_norm: s.preload.to_vector().norm(),
        max_setpoint_offset: q
            .iter()
            .zip(&s.q_e)
            .map(|(a, b)| (b - a).abs())
            .fold(0.0, f64::max),
        arrangement: arrangement.to_owned(),
        unloaded: unloaded.into_any().unbind(),
        arguments: Some(
            PyTuple::new(
                py,
                [
                    arm.clone().into_any(),
                    q_in.clone(),
                    kp.clone(),
                    PyFloat::new(py, cd).into_any(),
                    PyFloat::new(py, cr).into_any(),
                    preload.clone(),
                    PyString::new(py, kind).into_any(),
                    PyString::new(py, arrangement).into_any(),
                    opt(wrench),
                    opt(twist_axis_offset),
                    opt(wrench_point),
                    opt(tool_point),
                    PyFloat::new(py, max_cond).into_any(),
                    PyBool::new(py, project_offset).to_owned().into_any(),
                    opt(preload_point),
                ],
            )?
            .unbind(),
        ),
    })
}

/// The result of `kinestat.synthesize_preloaded`, immutable (arrays float64, read-only; Cartesian ones
/// linear-first at P).
///
/// `q` the working posture under the preload and `q_e` the joint set-point that puts the loaded arm there
/// (`total (q − q_e) = J(q)ᵀ w_0`); `preload` `w_0` at P (`point`); `G` its geometric stiffness at `q`; `kc`
/// the load-aware joint control stiffness (parallel: the unloaded one plus `G`); `cc` the serial joint
/// control compliance; `total` the total joint stiffness; `tangent` `total − G`; `Kc` Cartesian control
/// stiffness (six joints; else `None`); `C` the realised tangent compliance under the preload and `C_target`;
/// `target_residual`; `conservative` (`k_c` symmetric: derives from a potential), `stable` (symmetric part of
/// `total − G` positive definite, `min_tangent_eigenvalue`, `tangent_sym_eigenvalues`); `kc_skew_norm`,
/// `kc_norm`; `kc_unloaded`, `total_unloaded`; `arrangement`; `unloaded` the `kinestat.synthesize` result of
/// the same target without the preload.
///
/// >>> import kinestat as ks
/// >>> ex = ks.examples.puma_verotti2016()
/// >>> r = ks.synthesize_preloaded(ex.arm, ex.q, ex.kp, ex.cd, ex.cr, preload=[0, 0, -50.0, 0, 0, 0])
/// >>> r.stable, r.kc.flags.writeable, type(r.unloaded).__name__
/// (True, False, 'SynthesisResult')
#[pyclass(name = "PreloadedSynthesisResult", module = "kinestat._native", frozen)]
pub struct PyPreloadedSynthesisResult {
    /// `q` (n,): the working posture under the preload.
    #[pyo3(get)]
    q: Py<PyAny>,
    /// `q_e` (n,): the joint set-point that the preload bends onto `q`.
    #[pyo3(get)]
    q_e: Py<PyAny>,
    /// `preload` (6,): `w_0 = [f; m]` referred to P.
    #[pyo3(get)]
    preload: Py<PyAny>,
    /// `point` (3,): P in base coordinates.
    #[pyo3(get)]
    point: Py<PyAny>,
    /// `G` (n,n): the preload's geometric stiffness at `q`.
    #[pyo3(get, name = "G")]
    g: Py<PyAny>,
    /// `kc` (n,n): the load-aware joint control stiffness.
    #[pyo3(get)]
    kc: Py<PyAny>,
    /// `cc` (n,n): the serial joint control compliance (`None` in parallel).
    #[pyo3(get)]
    cc: Option<Py<PyAny>>,
    /// `total` (n,n): the total joint stiffness.
    #[pyo3(get)]
    total: Py<PyAny>,
    /// `tangent` (n,n): `total − G`.
    #[pyo3(get)]
    tangent: Py<PyAny>,
    /// `Kc` (6,6): the Cartesian control stiffness (six joints; else `None`).
    #[pyo3(get, name = "Kc")]
    k_c: Option<Py<PyAny>>,
    /// `C` (6,6): the realised tangent compliance under the preload.
    #[pyo3(get, name = "C")]
    c: Py<PyAny>,
    /// `C_target` (6,6): the target compliance.
    #[pyo3(get, name = "C_target")]
    c_target: Py<PyAny>,
    /// `kc_unloaded` (n,n): the joint control stiffness of the unloaded synthesis.
    #[pyo3(get)]
    kc_unloaded: Py<PyAny>,
    /// `total_unloaded` (n,n): the total joint stiffness of the unloaded synthesis.
    #[pyo3(get)]
    total_unloaded: Py<PyAny>,
    /// `‖C − C_target‖ / ‖C_target‖`.
    #[pyo3(get)]
    target_residual: f64,
    /// Whether `k_c` is symmetric (derives from a potential).
    #[pyo3(get)]
    conservative: bool,
    /// Whether the symmetric part of `total − G` is positive definite.
    #[pyo3(get)]
    stable: bool,
    /// The smallest eigenvalue of the symmetric part of `total − G`.
    #[pyo3(get)]
    min_tangent_eigenvalue: f64,
    /// `tangent_sym_eigenvalues` (n,): the eigenvalues of the symmetric part of `total − G`, ascending.
    #[pyo3(get)]
    tangent_sym_eigenvalues: Py<PyAny>,
    /// `‖(k_c − k_cᵀ)/2‖_F`.
    #[pyo3(get)]
    kc_skew_norm: f64,
    /// `‖k_c‖_F`.
    #[pyo3(get)]
    kc_norm: f64,
    preload_norm: f64,
    max_setpoint_offset: f64,
    /// The arrangement, `'parallel'` or `'serial'`, as given.
    #[pyo3(get)]
    arrangement: String,
    /// The `kinestat.synthesize` result of the same target without the preload.
    #[pyo3(get)]
    unloaded: Py<PyAny>,
    /// The arguments of the `_synthesize_preloaded` call that made it (for pickling).
    arguments: Option<Py<PyTuple>>,
}

#[pymethods]
impl PyPreloadedSynthesisResult {
    /// Pickled as the call that made it, rebuilt bit for bit on unpickling.
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        reduce_by_call(py, self.arguments.as_ref(), "_synthesize_preloaded")
    }
    fn __repr__(&self, py: Python<'_>) -> String {
        let b = |x: bool| if x { "True" } else { "False" };
        format!(
            "PreloadedSynthesisResult(arrangement='{}', |w0|={}, residual={}, conservative={}, stable={}, \
             max|q_e - q|={} rad)",
            self.arrangement,
            py_format(py, self.preload_norm, ".4g"),
            py_format(py, self.target_residual, ".3g"),
            b(self.conservative),
            b(self.stable),
            py_format(py, self.max_setpoint_offset, ".3g"),
        )
    }
}

/// Add the functions of stiffness under load to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_loaded_compliance, m)?)?;
    m.add_function(wrap_pyfunction!(_loaded_compliance_batch, m)?)?;
    m.add_function(wrap_pyfunction!(_synthesize_preloaded, m)?)?;
    m.add_class::<PyLoadedStiffness>()?;
    m.add_class::<PyPreloadedSynthesisResult>()?;
    Ok(())
}
