//! Quasi-static nonlinear equilibrium of a serial arm with joint springs under a tip wrench (Verotti et al. 2016 §11.2).
//!
//! The paper verifies its synthesized control stiffness by loading the arm *gently* in a multibody code and
//! reading the finite tip displacement and rotation. The quasi-static limit of that experiment is the nonlinear
//! equilibrium solved here:
//!
//! ```text
//! r(q) = k (q − q_e) − J(q)ᵀ w = 0          k = k_p + k_c  (n × n, not necessarily symmetric)
//! ```
//!
//! * `J(q)` is the geometric Jacobian at the **current** tool point `P(q)` (base axes, linear-first);
//! * `w = [f; m]` is a **dead load** in base axes: the force `f` keeps its direction and magnitude and is
//!   applied at the material tool point, which moves with the tool; `m` is a constant couple. A wrench given
//!   about another point is first referred to the undeformed tool point `P(q_e)` (`w.at(P(q_e))`).
//! * The control torque `−k_c (q − q_e)` acts about the reference posture and does not change with `q`
//!   (the paper keeps the gain matrix constant, eq. 89).
//!
//! Newton iterations use the exact tangent `T(q) = k − G(q)`, `G = ∂(J(q)ᵀ w)/∂q` (the geometric stiffness
//! of the load): `G_ij = w · ∂J_i/∂q_j`, the kinematic Hessian of [`screw_core::hessian`] contracted with the
//! load. With `a_i`, `b_i` the linear and angular halves of Jacobian column `i` at `P(q)` (`b = 0` for a
//! prismatic joint):
//!
//! ```text
//! j < i:  G_ij = f·(b_j × a_i) + m·(b_j × b_i)   (column i turns about axis j)
//! j ≥ i:  G_ij = f·(b_i × a_j)                    (P moves by a_j δq_j)
//! ```
//!
//! `G` is not symmetric in general (a constant couple is not conservative in 3-D), so the tangent is solved by
//! LU with partial pivoting. The iteration is the workspace's one Newton solver, [`screw_core::newton`], with
//! its backtracking line search on `‖r‖`; optional load stepping makes large loads robust. The result reports the finite tip displacement `δp = P(q) − P(q_e)`, the rotation vector
//! `θ = log(R(q) R(q_e)ᵀ)` (base axes), the Newton iterations and the final residual. For small loads it tends
//! to the linear prediction `t = C w`, `C = J k⁻¹ Jᵀ` (Verotti et al. 2016 eq. 5), with an error of second order in the
//! load ([`linear_response`]).
//!
//! ```
//! use nalgebra::{DMatrix, Point3, Vector3};
//! use screw_core::{SerialChain, Wrench};
//! use isocomp::equilibrium::{solve, EquilibriumParams};
//! // A 2R planar arm with unit links, springs of 100 N m/rad, pushed at the tip along −x.
//! let arm = SerialChain::from_dh(&[0.0, 0.0], &[1.0, 1.0], &[0.0, 0.0]).unwrap();
//! let q_e = [0.3, 0.9];
//! let k = DMatrix::from_diagonal_element(2, 2, 100.0);
//! let tip = arm.base_from_tip(&q_e).unwrap().translation.vector;
//! let w = Wrench::new(Vector3::new(-1.0, 0.0, 0.0), Vector3::zeros(), Point3::from(tip));
//! let eq = solve(&arm, &q_e, &k, &w, &EquilibriumParams::default()).unwrap();
//! assert!(eq.residual < 1e-10 && eq.iterations <= 10);
//! // The force does work on the displacement: the tip gives way along the push.
//! assert!(eq.displacement.x < 0.0);
//! ```

use nalgebra::{DMatrix, DVector, Dyn, Isometry3, Matrix6xX, Point3, Vector3, Vector6};
use screw_core::newton::{self, NewtonError, NewtonParams, NewtonProblem, NewtonWorkspace};
use screw_core::{hessian_column, ScrewError, SerialChain, Twist, Wrench};
use thiserror::Error;

/// Everything that can go wrong in [`solve`], [`solve_into`] and [`linear_response`].
///
/// ```
/// use nalgebra::{DMatrix, Point3, Vector3};
/// use screw_core::{SerialChain, Wrench};
/// use isocomp::equilibrium::{solve, EquilibriumError, EquilibriumParams};
/// let arm = SerialChain::from_dh(&[0.0], &[1.0], &[0.0]).unwrap();
/// let w = Wrench::zero(Point3::new(1.0, 0.0, 0.0));
/// let k = DMatrix::from_element(2, 2, 1.0);
/// let err = solve(&arm, &[0.0], &k, &w, &EquilibriumParams::default()).unwrap_err();
/// assert_eq!(err, EquilibriumError::DimensionMismatch { what: "k rows", expected: 1, found: 2 });
/// ```
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum EquilibriumError {
    /// An input had the wrong size.
    #[error("{what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// Which input.
        what: &'static str,
        /// The size required.
        expected: usize,
        /// The size given.
        found: usize,
    },
    /// An input contained NaN or an infinity.
    #[error("{what} is not finite")]
    NonFinite {
        /// Which input.
        what: &'static str,
    },
    /// A solver parameter is out of its range.
    #[error("parameter {what} is invalid: {reason}")]
    InvalidParameter {
        /// Which parameter.
        what: &'static str,
        /// What is required of it.
        reason: &'static str,
    },
    /// The Newton tangent `k − ∂(Jᵀw)/∂q` (or `k` itself, for [`linear_response`]) is singular: the load
    /// reached a buckling (limit) point, or the stiffness has a null direction.
    #[error("singular tangent at Newton iteration {iteration} (condition number {cond:e})")]
    SingularTangent {
        /// The Newton iteration (counted over all load steps) at which it happened; 0 for [`linear_response`].
        iteration: usize,
        /// The 2-norm condition number of the matrix (may be infinite).
        cond: f64,
    },
    /// Newton did not reach the tolerance within the iteration budget.
    #[error("no convergence after {iterations} Newton iterations (residual {residual:e} N m, tolerance {tolerance:e})")]
    NoConvergence {
        /// Iterations performed (over all load steps).
        iterations: usize,
        /// The last residual norm `‖k (q − q_e) − J(q)ᵀ w‖₂`.
        residual: f64,
        /// The tolerance it had to meet.
        tolerance: f64,
    },
    /// Forward kinematics or the Jacobian failed (for example a wrong-length `q_e`).
    #[error(transparent)]
    Chain(#[from] ScrewError),
}

/// Solver settings of [`solve`].
///
/// Newton stops when `‖r‖₂ ≤ abs_tolerance + rel_tolerance · ‖J(q_e)ᵀ w‖₂` (joint-torque units, N m or N).
///
/// ```
/// use nalgebra::Point3;
/// use isocomp::equilibrium::EquilibriumParams;
/// let p = EquilibriumParams { tool_point: Point3::new(0.0, 0.0, 0.1), load_steps: 4, ..Default::default() };
/// assert_eq!(p.max_iterations, 50);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EquilibriumParams {
    /// The tool point in tip-frame coordinates (the tip origin by default): where the force is applied and
    /// whose displacement is reported.
    pub tool_point: Point3<f64>,
    /// Absolute residual tolerance (N m). Default `1e-12`.
    pub abs_tolerance: f64,
    /// Residual tolerance relative to the generalized load `‖J(q_e)ᵀ w‖₂`. Default `1e-10`.
    pub rel_tolerance: f64,
    /// Newton iterations allowed, over all load steps. Default 50.
    pub max_iterations: usize,
    /// The load is applied in this many equal increments, each solved to convergence from the previous
    /// equilibrium (continuation for large loads). Default 1.
    pub load_steps: usize,
}

impl Default for EquilibriumParams {
    fn default() -> Self {
        Self {
            tool_point: Point3::origin(),
            abs_tolerance: 1e-12,
            rel_tolerance: 1e-10,
            max_iterations: 50,
            load_steps: 1,
        }
    }
}

/// The finite response of [`solve_into`] (everything but the joint vector, which goes to the caller's buffer).
///
/// ```
/// use nalgebra::{Point3, Vector3};
/// use isocomp::equilibrium::EquilibriumReport;
/// let r = EquilibriumReport {
///     displacement: Vector3::x() * 1e-3, rotation: Vector3::zeros(),
///     reference_point: Point3::origin(), tool_point: Point3::new(1e-3, 0.0, 0.0),
///     iterations: 3, residual: 1e-14,
/// };
/// assert_eq!(r.twist().linear.x, 1e-3);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EquilibriumReport {
    /// `δp = P(q) − P(q_e)`, base axes (m).
    pub displacement: Vector3<f64>,
    /// Rotation vector `log(R(q) R(q_e)ᵀ)` of the tool, base axes (rad).
    pub rotation: Vector3<f64>,
    /// The undeformed tool point `P(q_e)`, base coordinates.
    pub reference_point: Point3<f64>,
    /// The deformed tool point `P(q)`, base coordinates.
    pub tool_point: Point3<f64>,
    /// Newton iterations performed, over all load steps.
    pub iterations: usize,
    /// Final residual `‖k (q − q_e) − J(q)ᵀ w‖₂`.
    pub residual: f64,
}

impl EquilibriumReport {
    /// The finite displacement as a twist `[δp; θ]` referred to the undeformed tool point `P(q_e)`, directly
    /// comparable with the linear prediction `C w` of [`linear_response`].
    pub fn twist(&self) -> Twist {
        Twist::new(self.displacement, self.rotation, self.reference_point)
    }
}

/// A solved equilibrium: the joint coordinates and the finite tip response (see the [module docs](self)).
///
/// ```
/// use nalgebra::{DMatrix, Point3, Vector3};
/// use screw_core::{SerialChain, Wrench};
/// use isocomp::equilibrium::{solve, EquilibriumParams};
/// let arm = SerialChain::from_dh(&[0.0], &[1.0], &[0.0]).unwrap();
/// let k = DMatrix::from_element(1, 1, 10.0);
/// // A pure couple of 1 N m about z on a 1R arm: k θ = m, exactly.
/// let w = Wrench::new(Vector3::zeros(), Vector3::z(), Point3::new(1.0, 0.0, 0.0));
/// let eq = solve(&arm, &[0.0], &k, &w, &EquilibriumParams::default()).unwrap();
/// assert!((eq.q[0] - 0.1).abs() < 1e-12 && (eq.rotation.z - 0.1).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Equilibrium {
    /// The equilibrium joint coordinates `q`.
    pub q: Vec<f64>,
    /// `δp = P(q) − P(q_e)`, base axes (m).
    pub displacement: Vector3<f64>,
    /// Rotation vector `log(R(q) R(q_e)ᵀ)` of the tool, base axes (rad).
    pub rotation: Vector3<f64>,
    /// The undeformed tool point `P(q_e)`, base coordinates.
    pub reference_point: Point3<f64>,
    /// The deformed tool point `P(q)`, base coordinates.
    pub tool_point: Point3<f64>,
    /// Newton iterations performed, over all load steps.
    pub iterations: usize,
    /// Final residual `‖k (q − q_e) − J(q)ᵀ w‖₂`.
    pub residual: f64,
}

impl Equilibrium {
    /// The finite displacement as a twist `[δp; θ]` referred to the undeformed tool point `P(q_e)`.
    ///
    /// ```
    /// use nalgebra::{DMatrix, Point3, Vector3};
    /// use screw_core::{SerialChain, Wrench};
    /// use isocomp::equilibrium::{solve, EquilibriumParams};
    /// let arm = SerialChain::from_dh(&[0.0], &[1.0], &[0.0]).unwrap();
    /// let k = DMatrix::from_element(1, 1, 10.0);
    /// let w = Wrench::new(Vector3::zeros(), Vector3::z(), Point3::new(1.0, 0.0, 0.0));
    /// let t = solve(&arm, &[0.0], &k, &w, &EquilibriumParams::default()).unwrap().twist();
    /// assert_eq!(t.point, Point3::new(1.0, 0.0, 0.0));
    /// ```
    pub fn twist(&self) -> Twist {
        Twist::new(self.displacement, self.rotation, self.reference_point)
    }
}

/// Preallocated buffers of [`solve_into`], so that repeated solves (load sweeps, many postures) allocate
/// nothing.
///
/// ```
/// use isocomp::equilibrium::Workspace;
/// let ws = Workspace::new(6);
/// assert_eq!(ws.dof(), 6);
/// ```
#[derive(Debug, Clone)]
pub struct Workspace {
    jacobian: Matrix6xX<f64>,
    dq: DVector<f64>,
    q: DVector<f64>,
    newton: NewtonWorkspace<Dyn>,
}

impl Workspace {
    /// Buffers for a chain of `n` joints.
    pub fn new(n: usize) -> Self {
        Self {
            jacobian: Matrix6xX::zeros(n),
            dq: DVector::zeros(n),
            q: DVector::zeros(n),
            newton: NewtonWorkspace::new(n),
        }
    }

    /// The number of joints these buffers are sized for.
    pub fn dof(&self) -> usize {
        self.q.len()
    }
}

/// Solve the quasi-static equilibrium `k (q − q_e) = J(q)ᵀ w` by Newton's method, starting from `q_e`.
///
/// `k` is the total joint stiffness `k_p + k_c` (n × n, any, for example the synthesized parallel control
/// added to the passive springs); `w` is a dead load in base axes, applied at the tool point
/// `params.tool_point` (see the [module docs](self) for what moves and what stays fixed).
///
/// # Errors
/// [`EquilibriumError::DimensionMismatch`] for a `k` that is not n × n or a `q_e` of the wrong length,
/// [`EquilibriumError::NonFinite`] for NaN/inf in `q_e`, `k`, `w` or the tool point,
/// [`EquilibriumError::InvalidParameter`] for bad [`EquilibriumParams`],
/// [`EquilibriumError::SingularTangent`] at a limit (buckling) point or for a singular `k`,
/// [`EquilibriumError::NoConvergence`] when the iteration budget runs out.
///
/// ```
/// use nalgebra::{DMatrix, Point3, Vector3};
/// use screw_core::{SerialChain, Wrench};
/// use isocomp::equilibrium::{solve, linear_response, EquilibriumParams};
/// let arm = SerialChain::from_dh(&[0.0, 0.0], &[1.0, 1.0], &[0.0, 0.0]).unwrap();
/// let q_e = [0.4, 1.1];
/// let k = DMatrix::from_row_slice(2, 2, &[200.0, 20.0, 20.0, 80.0]);
/// let p = Point3::from(arm.base_from_tip(&q_e).unwrap().translation.vector);
/// let w = Wrench::new(Vector3::new(0.0, 0.01, 0.0), Vector3::zeros(), p);
/// let params = EquilibriumParams::default();
/// let eq = solve(&arm, &q_e, &k, &w, &params).unwrap();
/// let lin = linear_response(&arm, &q_e, &k, &w, &params).unwrap();
/// // A small load: the finite displacement agrees with C w to second order.
/// assert!((eq.displacement - lin.linear).norm() < 1e-3 * lin.linear.norm());
/// ```
pub fn solve(
    chain: &SerialChain,
    q_e: &[f64],
    k: &DMatrix<f64>,
    w: &Wrench,
    params: &EquilibriumParams,
) -> Result<Equilibrium, EquilibriumError> {
    let n = chain.dof();
    let mut ws = Workspace::new(n);
    let mut q = vec![0.0; n];
    let r = solve_into(chain, q_e, k, w, params, &mut ws, &mut q)?;
    Ok(Equilibrium {
        q,
        displacement: r.displacement,
        rotation: r.rotation,
        reference_point: r.reference_point,
        tool_point: r.tool_point,
        iterations: r.iterations,
        residual: r.residual,
    })
}

/// [`solve`] with caller-owned buffers: writes the equilibrium joint coordinates into `q_out` and returns the
/// tip response. No heap allocation unless an error is returned (the condition number of a singular tangent
/// is computed on the error path only).
///
/// # Errors
/// As [`solve`]; additionally [`EquilibriumError::DimensionMismatch`] if `ws` or `q_out` are not sized for the
/// chain.
///
/// ```
/// use nalgebra::{DMatrix, Point3, Vector3};
/// use screw_core::{SerialChain, Wrench};
/// use isocomp::equilibrium::{solve_into, EquilibriumParams, Workspace};
/// let arm = SerialChain::from_dh(&[0.0, 0.0], &[1.0, 1.0], &[0.0, 0.0]).unwrap();
/// let k = DMatrix::from_diagonal_element(2, 2, 50.0);
/// let mut ws = Workspace::new(2);
/// let mut q = [0.0; 2];
/// let p = Point3::from(arm.base_from_tip(&[0.2, 0.7]).unwrap().translation.vector);
/// for scale in [0.1, 0.2, 0.4] {
///     let w = Wrench::new(Vector3::new(scale, 0.0, 0.0), Vector3::zeros(), p);
///     let r = solve_into(&arm, &[0.2, 0.7], &k, &w, &EquilibriumParams::default(), &mut ws, &mut q).unwrap();
///     assert!(r.displacement.x > 0.0);
/// }
/// ```
pub fn solve_into(
    chain: &SerialChain,
    q_e: &[f64],
    k: &DMatrix<f64>,
    w: &Wrench,
    params: &EquilibriumParams,
    ws: &mut Workspace,
    q_out: &mut [f64],
) -> Result<EquilibriumReport, EquilibriumError> {
    let n = chain.dof();
    check_inputs(chain, q_e, k, w, params)?;
    check_dim("workspace joints", n, ws.dof())?;
    check_dim("q_out", n, q_out.len())?;

    let base_from_tip_e = chain.jacobian_into(q_e, &params.tool_point, &mut ws.jacobian)?;
    let p_e = base_from_tip_e * params.tool_point;
    // The dead load, referred to the undeformed tool point: the force is applied at that material point.
    let w_full = w.at(p_e).to_vector();
    let load_norm = ws
        .jacobian
        .column_iter()
        .map(|c| c.dot(&w_full).powi(2))
        .sum::<f64>()
        .sqrt();
    let tolerance = params.abs_tolerance + params.rel_tolerance * load_norm;

    ws.q.copy_from_slice(q_e);
    let mut iterations = 0usize;
    let mut residual_norm = 0.0;
    for step in 1..=params.load_steps {
        let load = w_full * (step as f64 / params.load_steps as f64);
        let mut problem = LoadedArm {
            chain,
            q_e,
            k,
            load: &load,
            tool_point: &params.tool_point,
            jacobian: &mut ws.jacobian,
            dq: &mut ws.dq,
        };
        let newton = NewtonParams {
            tolerance,
            max_iterations: params.max_iterations - iterations,
            ..NewtonParams::default()
        };
        // Iterations are counted over all load steps.
        let report = newton::solve(&mut problem, &mut ws.q, &mut ws.newton, &newton).map_err(
            |e| match e {
                EquilibriumError::SingularTangent { iteration, cond } => {
                    EquilibriumError::SingularTangent {
                        iteration: iteration + iterations,
                        cond,
                    }
                }
                EquilibriumError::NoConvergence {
                    iterations: it,
                    residual,
                    tolerance,
                } => EquilibriumError::NoConvergence {
                    iterations: it + iterations,
                    residual,
                    tolerance,
                },
                other => other,
            },
        )?;
        iterations += report.iterations;
        residual_norm = report.residual;
    }
    q_out.copy_from_slice(ws.q.as_slice());

    let base_from_tip = chain.base_from_tip(q_out)?;
    Ok(report(
        &base_from_tip_e,
        &base_from_tip,
        params,
        iterations,
        residual_norm,
    ))
}

/// The linear (first-order) prediction of the same experiment: `δq = k⁻¹ J(q_e)ᵀ w`, `t = J(q_e) δq = C w`
/// with `C = J k⁻¹ Jᵀ` (Verotti et al. 2016 eq. 5), referred to the undeformed tool point `P(q_e)`.
///
/// # Errors
/// As [`solve`]; [`EquilibriumError::SingularTangent`] (iteration 0) for a singular `k`.
///
/// ```
/// use nalgebra::{DMatrix, Point3, Vector3};
/// use screw_core::{SerialChain, Wrench};
/// use isocomp::equilibrium::{linear_response, EquilibriumParams};
/// let arm = SerialChain::from_dh(&[0.0], &[1.0], &[0.0]).unwrap();
/// let k = DMatrix::from_element(1, 1, 10.0);
/// let w = Wrench::new(Vector3::y(), Vector3::zeros(), Point3::new(1.0, 0.0, 0.0));
/// let t = linear_response(&arm, &[0.0], &k, &w, &EquilibriumParams::default()).unwrap();
/// // c = l²/k = 0.1 m/N along y, rotation 1/k·l = 0.1 rad.
/// assert!((t.linear.y - 0.1).abs() < 1e-15 && (t.angular.z - 0.1).abs() < 1e-15);
/// ```
pub fn linear_response(
    chain: &SerialChain,
    q_e: &[f64],
    k: &DMatrix<f64>,
    w: &Wrench,
    params: &EquilibriumParams,
) -> Result<Twist, EquilibriumError> {
    check_inputs(chain, q_e, k, w, params)?;
    let mut j = Matrix6xX::zeros(chain.dof());
    let tip = chain.jacobian_into(q_e, &params.tool_point, &mut j)?;
    let p_e = tip * params.tool_point;
    let mut dq = j.transpose() * w.at(p_e).to_vector();
    let mut a = k.clone();
    if !newton::lu_solve_in_place(&mut a, &mut dq) {
        return Err(EquilibriumError::SingularTangent {
            iteration: 0,
            cond: newton::condition_number(k),
        });
    }
    let t: Vector6<f64> = &j * dq;
    Ok(Twist::from_vector(&t, p_e))
}

fn check_dim(what: &'static str, expected: usize, found: usize) -> Result<(), EquilibriumError> {
    if expected == found {
        Ok(())
    } else {
        Err(EquilibriumError::DimensionMismatch {
            what,
            expected,
            found,
        })
    }
}

fn check_inputs(
    chain: &SerialChain,
    q_e: &[f64],
    k: &DMatrix<f64>,
    w: &Wrench,
    params: &EquilibriumParams,
) -> Result<(), EquilibriumError> {
    let n = chain.dof();
    check_dim("q_e", n, q_e.len())?;
    check_dim("k rows", n, k.nrows())?;
    check_dim("k columns", n, k.ncols())?;
    if !q_e.iter().all(|x| x.is_finite()) {
        return Err(EquilibriumError::NonFinite { what: "q_e" });
    }
    if !k.iter().all(|x| x.is_finite()) {
        return Err(EquilibriumError::NonFinite { what: "k" });
    }
    if !w.is_finite() {
        return Err(EquilibriumError::NonFinite { what: "wrench" });
    }
    if !params.tool_point.coords.iter().all(|x| x.is_finite()) {
        return Err(EquilibriumError::NonFinite { what: "tool_point" });
    }
    let tolerance_ok = |t: f64| t.is_finite() && t >= 0.0;
    if !tolerance_ok(params.abs_tolerance) {
        return Err(EquilibriumError::InvalidParameter {
            what: "abs_tolerance",
            reason: "must be finite and ≥ 0",
        });
    }
    if !tolerance_ok(params.rel_tolerance) {
        return Err(EquilibriumError::InvalidParameter {
            what: "rel_tolerance",
            reason: "must be finite and ≥ 0",
        });
    }
    if params.abs_tolerance == 0.0 && params.rel_tolerance == 0.0 {
        return Err(EquilibriumError::InvalidParameter {
            what: "abs_tolerance",
            reason: "abs_tolerance and rel_tolerance cannot both be 0 (round-off never reaches 0)",
        });
    }
    if params.load_steps == 0 {
        return Err(EquilibriumError::InvalidParameter {
            what: "load_steps",
            reason: "must be ≥ 1",
        });
    }
    Ok(())
}

/// The equilibrium as a [`NewtonProblem`]: `r(q) = k (q − q_e) − J(q)ᵀ w`, tangent `k − G(q)`. The residual
/// leaves `J(q)` in `jacobian`, from which the tangent at the same `q` is built.
struct LoadedArm<'a> {
    chain: &'a SerialChain,
    q_e: &'a [f64],
    k: &'a DMatrix<f64>,
    load: &'a Vector6<f64>,
    tool_point: &'a Point3<f64>,
    jacobian: &'a mut Matrix6xX<f64>,
    dq: &'a mut DVector<f64>,
}

impl NewtonProblem<Dyn> for LoadedArm<'_> {
    type Error = EquilibriumError;

    fn residual(&mut self, q: &DVector<f64>, r: &mut DVector<f64>) -> Result<(), EquilibriumError> {
        self.chain
            .jacobian_into(q.as_slice(), self.tool_point, &mut *self.jacobian)?;
        fill_residual(
            self.q_e,
            self.k,
            self.load,
            self.jacobian,
            q.as_slice(),
            &mut *self.dq,
            r,
        );
        Ok(())
    }

    fn tangent(&mut self, _q: &DVector<f64>, t: &mut DMatrix<f64>) -> Result<(), EquilibriumError> {
        // `residual` left J(q) at this q.
        tangent_into(self.k, self.load, self.jacobian, t);
        Ok(())
    }
}

impl From<NewtonError> for EquilibriumError {
    fn from(e: NewtonError) -> Self {
        match e {
            NewtonError::SingularTangent { iteration, cond } => {
                EquilibriumError::SingularTangent { iteration, cond }
            }
            NewtonError::NoConvergence {
                iterations,
                residual,
                tolerance,
            } => EquilibriumError::NoConvergence {
                iterations,
                residual,
                tolerance,
            },
            NewtonError::NonFinite { .. } => EquilibriumError::NonFinite {
                what: "equilibrium residual",
            },
            NewtonError::InvalidParameter { what, reason } => {
                EquilibriumError::InvalidParameter { what, reason }
            }
            // `NewtonError` is non-exhaustive: a future failure is reported as not converging.
            _ => EquilibriumError::NoConvergence {
                iterations: 0,
                residual: f64::NAN,
                tolerance: f64::NAN,
            },
        }
    }
}

fn fill_residual(
    q_e: &[f64],
    k: &DMatrix<f64>,
    load: &Vector6<f64>,
    jacobian: &Matrix6xX<f64>,
    q: &[f64],
    dq: &mut DVector<f64>,
    out: &mut DVector<f64>,
) {
    for (i, d) in dq.iter_mut().enumerate() {
        *d = q[i] - q_e[i];
    }
    k.mul_to(dq, out);
    for (i, col) in jacobian.column_iter().enumerate() {
        out[i] -= col.dot(load);
    }
}

/// The geometric stiffness of the dead load, `G_ij = ∂(J(q)ᵀ w)_i / ∂q_j`, from the Jacobian columns at the
/// current tool point (formulas in the [module docs](self)); `load = [f; m]` with `m` about that point.
///
/// # Errors
/// [`EquilibriumError::DimensionMismatch`] if `jacobian` has not one column per joint of `chain`.
///
/// ```
/// use nalgebra::{Point3, Vector6};
/// use screw_core::SerialChain;
/// use isocomp::equilibrium::load_geometric_stiffness;
/// // 1R arm of length 1, force −x at the tip: τ = f·(z × P(q)) = sin q, so ∂τ/∂q = cos 0 = 1 at q = 0.
/// let arm = SerialChain::from_dh(&[0.0], &[1.0], &[0.0]).unwrap();
/// let j = arm.jacobian(&[0.0], &Point3::origin()).unwrap();
/// let g = load_geometric_stiffness(&arm, &j, &Vector6::new(-1.0, 0.0, 0.0, 0.0, 0.0, 0.0)).unwrap();
/// assert!((g[(0, 0)] - 1.0).abs() < 1e-15);
/// ```
pub fn load_geometric_stiffness(
    chain: &SerialChain,
    jacobian: &Matrix6xX<f64>,
    load: &Vector6<f64>,
) -> Result<DMatrix<f64>, EquilibriumError> {
    let n = chain.dof();
    check_dim("jacobian columns", n, jacobian.ncols())?;
    if !load.iter().chain(jacobian.iter()).all(|x| x.is_finite()) {
        return Err(EquilibriumError::NonFinite {
            what: "jacobian or load",
        });
    }
    let mut g = DMatrix::zeros(n, n);
    geometric_stiffness_into(load, jacobian, |i, j, v| g[(i, j)] = v);
    Ok(g)
}

fn geometric_stiffness_into(
    load: &Vector6<f64>,
    jacobian: &Matrix6xX<f64>,
    mut write: impl FnMut(usize, usize, f64),
) {
    // G_ij = w · H[:, i, j], the kinematic Hessian contracted with the load (one formula: screw-core's).
    let n = jacobian.ncols();
    for i in 0..n {
        for j in 0..n {
            write(i, j, load.dot(&hessian_column(jacobian, i, j)));
        }
    }
}

/// `T = k − G(q)` into `out`.
fn tangent_into(
    k: &DMatrix<f64>,
    load: &Vector6<f64>,
    jacobian: &Matrix6xX<f64>,
    out: &mut DMatrix<f64>,
) {
    out.copy_from(k);
    geometric_stiffness_into(load, jacobian, |i, j, v| out[(i, j)] -= v);
}

fn report(
    base_from_tip_e: &Isometry3<f64>,
    base_from_tip: &Isometry3<f64>,
    params: &EquilibriumParams,
    iterations: usize,
    residual: f64,
) -> EquilibriumReport {
    let p_e = base_from_tip_e * params.tool_point;
    let p = base_from_tip * params.tool_point;
    // R(q) R(q_e)ᵀ: the tool's rotation from the reference posture, in base axes.
    let delta = base_from_tip.rotation * base_from_tip_e.rotation.inverse();
    EquilibriumReport {
        displacement: p - p_e,
        rotation: delta.scaled_axis(),
        reference_point: p_e,
        tool_point: p,
        iterations,
        residual,
    }
}
