//! One damped Newton solver for the square nonlinear systems of the workspace: `r(x) = 0`, `r: ℝⁿ → ℝⁿ`.
//!
//! ```text
//! iteration k      T(x_k) Δx_k = −r(x_k)                      T = ∂r/∂x, the tangent (LU, partial pivoting)
//! step limit       Δx_k ← Δx_k · min(1, s_max / ‖Δx_k‖_s)     ‖·‖_s the problem's step norm
//! backtracking     x_{k+1} = x_k + α Δx_k,  α = 1, ½, ¼, …     first α with ‖r(x_{k+1})‖₂ < ‖r(x_k)‖₂
//!                                                               (or ≤ tolerance)
//! stop             ‖r(x_k)‖₂ ≤ tolerance,   or  ‖Δx_k‖_s ≤ step_tolerance (the step has reached round-off)
//! ```
//!
//! Near a regular root the full step is always accepted and the residual falls quadratically. The users in this
//! workspace differ only by parameters (see [`NewtonParams`]):
//!
//! * the arm equilibrium under a tip load (`isocomp::equilibrium`): exact tangent, residual tolerance,
//!   backtracking, no step limit;
//! * the workpiece equilibrium of the 3-RPR closed loop (`hybrid3rpr::closed_loop`): central-difference
//!   tangent, backtracking, stopping when the step reaches round-off;
//! * the forward-kinematics polish of the 3-RPR wrist (`hybrid3rpr`): no backtracking (`max_backtracks = 0`:
//!   the leg equations are quadratics, a full step is taken), the step limited to the wrist size, and the
//!   caller accepts the final iterate on its own measure (leg-length error), also after
//!   [`NewtonError::NoConvergence`] (linear convergence at a singular pose).
//!
//! The problem gives the residual and the tangent into caller buffers ([`NewtonProblem`]); with fixed-size
//! vectors (`nalgebra::Vector3`, `U3`) or a preallocated [`NewtonWorkspace`] for `Dyn`, a solve allocates
//! nothing (the condition number of a singular tangent is computed on the error path only).
//!
//! ```
//! use nalgebra::{Matrix2, Vector2, U2};
//! use screw_core::newton::{solve, NewtonError, NewtonParams, NewtonProblem, NewtonWorkspace};
//! // The circle x² + y² = 4 meets the line x = y at (√2, √2).
//! struct Circle;
//! impl NewtonProblem<U2> for Circle {
//!     type Error = NewtonError;
//!     fn residual(&mut self, x: &Vector2<f64>, r: &mut Vector2<f64>) -> Result<(), NewtonError> {
//!         *r = Vector2::new(x.norm_squared() - 4.0, x.x - x.y);
//!         Ok(())
//!     }
//!     fn tangent(&mut self, x: &Vector2<f64>, t: &mut Matrix2<f64>) -> Result<(), NewtonError> {
//!         *t = Matrix2::new(2.0 * x.x, 2.0 * x.y, 1.0, -1.0);
//!         Ok(())
//!     }
//! }
//! let mut x = Vector2::new(1.0, 2.0);
//! let mut ws = NewtonWorkspace::new_fixed();
//! let report = solve(&mut Circle, &mut x, &mut ws, &NewtonParams::default()).unwrap();
//! assert!((x - Vector2::repeat(2f64.sqrt())).amax() < 1e-14);
//! assert!(report.iterations <= 6 && report.residual <= 1e-12);
//! ```

use nalgebra::allocator::Allocator;
use nalgebra::{DMatrix, DefaultAllocator, Dim, DimName, Dyn, OMatrix, OVector};
use thiserror::Error;

/// How [`solve`] fails.
///
/// ```
/// use screw_core::newton::NewtonError;
/// let e = NewtonError::SingularTangent { iteration: 1, cond: f64::INFINITY };
/// assert_eq!(e.to_string(), "singular Newton tangent at iteration 1 (condition number inf)");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Error)]
#[non_exhaustive]
pub enum NewtonError {
    /// The tangent `T(x_k)` has a pivot below `n ε max|T|` (numerically singular): a limit point of the
    /// problem, or a null direction of its stiffness.
    #[error("singular Newton tangent at iteration {iteration} (condition number {cond:e})")]
    SingularTangent {
        /// The iteration at which it happened (1 = the first).
        iteration: usize,
        /// The 2-norm condition number `σ_max / σ_min` of the tangent (infinite if exactly singular).
        cond: f64,
    },
    /// The tolerance was not reached within [`NewtonParams::max_iterations`], or no step length along the
    /// Newton direction reduced the residual. The iterate is left at the last accepted point.
    #[error("no convergence after {iterations} Newton iterations (residual {residual:e}, tolerance {tolerance:e})")]
    NoConvergence {
        /// Iterations performed.
        iterations: usize,
        /// The last residual norm `‖r(x)‖₂`.
        residual: f64,
        /// The tolerance it had to meet.
        tolerance: f64,
    },
    /// The residual at the start point, a Newton step, or (without backtracking) the residual after a step is
    /// NaN or infinite.
    #[error("non-finite Newton residual or step at iteration {iteration}")]
    NonFinite {
        /// The iteration (0 = the start point).
        iteration: usize,
    },
    /// A [`NewtonParams`] field is out of range.
    #[error("Newton parameter {what} is invalid: {reason}")]
    InvalidParameter {
        /// Which field.
        what: &'static str,
        /// What is required of it.
        reason: &'static str,
    },
}

/// Settings of [`solve`].
///
/// ```
/// use screw_core::newton::NewtonParams;
/// let p = NewtonParams { max_iterations: 10, ..Default::default() };
/// assert_eq!((p.tolerance, p.max_backtracks), (1e-12, 30));
/// assert!(p.max_step.is_infinite() && p.step_tolerance == 0.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonParams {
    /// Converged when `‖r(x)‖₂ ≤ tolerance` (the residual's units). Default `1e-12`.
    pub tolerance: f64,
    /// Newton iterations allowed. Default 50.
    pub max_iterations: usize,
    /// Largest step, in the problem's [`NewtonProblem::step_norm`]: a longer Newton step is scaled down to it.
    /// Default `∞` (no limit).
    pub max_step: f64,
    /// Converged when the (limited) Newton step is at most this long, in the step norm: the step has reached
    /// the round-off of `x`. Default 0 (off: only the residual decides).
    pub step_tolerance: f64,
    /// Step halvings tried per iteration before [`NewtonError::NoConvergence`] (`2⁻³⁰ ≈ 1e-9` of the step by
    /// default). 0 takes every step in full without checking that the residual decreases.
    pub max_backtracks: usize,
}

impl Default for NewtonParams {
    fn default() -> Self {
        Self {
            tolerance: 1e-12,
            max_iterations: 50,
            max_step: f64::INFINITY,
            step_tolerance: 0.0,
            max_backtracks: 30,
        }
    }
}

impl NewtonParams {
    fn check(&self) -> Result<(), NewtonError> {
        let invalid = |what, reason| Err(NewtonError::InvalidParameter { what, reason });
        let finite_non_negative = |v: f64| v.is_finite() && v >= 0.0;
        if !finite_non_negative(self.tolerance) {
            return invalid("tolerance", "must be finite and ≥ 0");
        }
        if !finite_non_negative(self.step_tolerance) {
            return invalid("step_tolerance", "must be finite and ≥ 0");
        }
        if self.max_step.is_nan() || self.max_step <= 0.0 {
            return invalid("max_step", "must be > 0 (∞ for no limit)");
        }
        Ok(())
    }
}

/// A square system `r(x) = 0` for [`solve`], of dimension `D` (`U3`, …, or `Dyn`).
///
/// The solver calls [`tangent`](Self::tangent) only at the point of its most recent
/// [`residual`](Self::residual) call, so a problem may cache quantities of that evaluation (a Jacobian) for
/// the tangent.
///
/// ```
/// use nalgebra::{Matrix1, Vector1, U1};
/// use screw_core::newton::{solve, NewtonError, NewtonParams, NewtonProblem, NewtonWorkspace};
/// // cos x = x (the Dottie number).
/// struct Dottie;
/// impl NewtonProblem<U1> for Dottie {
///     type Error = NewtonError;
///     fn residual(&mut self, x: &Vector1<f64>, r: &mut Vector1<f64>) -> Result<(), NewtonError> {
///         r[0] = x[0].cos() - x[0];
///         Ok(())
///     }
///     fn tangent(&mut self, x: &Vector1<f64>, t: &mut Matrix1<f64>) -> Result<(), NewtonError> {
///         t[0] = -x[0].sin() - 1.0;
///         Ok(())
///     }
/// }
/// let mut x = Vector1::new(1.0);
/// solve(&mut Dottie, &mut x, &mut NewtonWorkspace::new_fixed(), &NewtonParams::default()).unwrap();
/// assert!((x[0] - 0.739_085_133_215_160_6).abs() < 1e-15);
/// ```
pub trait NewtonProblem<D: Dim>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    /// The problem's error type; the solver's own failures convert into it.
    type Error: From<NewtonError>;

    /// `r(x)` into `r`. A non-finite value at a trial point rejects that step length; at the start point it
    /// is [`NewtonError::NonFinite`].
    ///
    /// # Errors
    /// Whatever the problem cannot evaluate; it ends the solve.
    fn residual(&mut self, x: &OVector<f64, D>, r: &mut OVector<f64, D>)
        -> Result<(), Self::Error>;

    /// The tangent `T = ∂r/∂x` at `x` into `t` (called at the point of the last [`residual`](Self::residual)).
    ///
    /// # Errors
    /// Whatever the problem cannot evaluate; it ends the solve.
    fn tangent(
        &mut self,
        x: &OVector<f64, D>,
        t: &mut OMatrix<f64, D, D>,
    ) -> Result<(), Self::Error>;

    /// The length of a step, for [`NewtonParams::max_step`] and [`NewtonParams::step_tolerance`]; the
    /// largest component `‖Δx‖_∞` unless the problem weighs its coordinates (lengths against angles).
    fn step_norm(&self, dx: &OVector<f64, D>) -> f64 {
        dx.amax()
    }
}

/// The buffers of [`solve`]: residuals, step, trial point and tangent.
///
/// ```
/// use screw_core::newton::NewtonWorkspace;
/// let ws = NewtonWorkspace::new(6); // for nalgebra::Dyn problems of 6 unknowns
/// assert_eq!(ws.dim(), 6);
/// let fixed = NewtonWorkspace::<nalgebra::U3>::new_fixed();
/// assert_eq!(fixed.dim(), 3);
/// ```
#[derive(Debug, Clone)]
pub struct NewtonWorkspace<D: Dim>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    residual: OVector<f64, D>,
    trial_residual: OVector<f64, D>,
    step: OVector<f64, D>,
    trial: OVector<f64, D>,
    tangent: OMatrix<f64, D, D>,
}

impl<D: Dim> NewtonWorkspace<D>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    fn generic(d: D) -> Self {
        Self {
            residual: OVector::zeros_generic(d, nalgebra::U1),
            trial_residual: OVector::zeros_generic(d, nalgebra::U1),
            step: OVector::zeros_generic(d, nalgebra::U1),
            trial: OVector::zeros_generic(d, nalgebra::U1),
            tangent: OMatrix::zeros_generic(d, d),
        }
    }

    /// The number of unknowns these buffers are sized for.
    pub fn dim(&self) -> usize {
        self.residual.len()
    }

    /// The residual `r(x)` at the last accepted iterate (after [`solve`] returns, at the solution).
    ///
    /// ```
    /// let ws = screw_core::newton::NewtonWorkspace::new(2);
    /// assert_eq!(ws.residual().len(), 2);
    /// ```
    pub fn residual(&self) -> &OVector<f64, D> {
        &self.residual
    }
}

impl NewtonWorkspace<Dyn> {
    /// Buffers for a problem of `n` unknowns of dynamic size.
    pub fn new(n: usize) -> Self {
        Self::generic(Dyn(n))
    }
}

impl<D: DimName> NewtonWorkspace<D>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    /// Buffers for a problem of fixed size `D` (on the stack).
    pub fn new_fixed() -> Self {
        Self::generic(D::name())
    }
}

/// What a converged [`solve`] did.
///
/// ```
/// let r = screw_core::newton::NewtonReport { iterations: 3, residual: 1e-15 };
/// assert_eq!(r.iterations, 3);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonReport {
    /// Newton iterations performed (tangent solves).
    pub iterations: usize,
    /// The final residual norm `‖r(x)‖₂`.
    pub residual: f64,
}

/// Solve `r(x) = 0` from the start point in `x` by damped Newton (formulas in the [module docs](self)); `x`
/// holds the solution on success and the last accepted iterate on failure.
///
/// # Errors
/// [`NewtonError::InvalidParameter`] for bad [`NewtonParams`] or a workspace of the wrong size;
/// [`NewtonError::NonFinite`] for a non-finite start residual or Newton step;
/// [`NewtonError::SingularTangent`]; [`NewtonError::NoConvergence`]; the problem's own errors. All are
/// returned as `P::Error`.
///
/// ```
/// use nalgebra::{DMatrix, DVector, Dyn};
/// use screw_core::newton::{solve, NewtonError, NewtonParams, NewtonProblem, NewtonWorkspace};
/// // xᵢ³ = i + 1 for i = 0..4, dynamic size.
/// struct Cubes;
/// impl NewtonProblem<Dyn> for Cubes {
///     type Error = NewtonError;
///     fn residual(&mut self, x: &DVector<f64>, r: &mut DVector<f64>) -> Result<(), NewtonError> {
///         for i in 0..x.len() { r[i] = x[i].powi(3) - (i + 1) as f64; }
///         Ok(())
///     }
///     fn tangent(&mut self, x: &DVector<f64>, t: &mut DMatrix<f64>) -> Result<(), NewtonError> {
///         t.fill(0.0);
///         for i in 0..x.len() { t[(i, i)] = 3.0 * x[i] * x[i]; }
///         Ok(())
///     }
/// }
/// let mut x = DVector::from_element(4, 1.0);
/// solve(&mut Cubes, &mut x, &mut NewtonWorkspace::new(4), &NewtonParams::default()).unwrap();
/// assert!((x[3] - 4f64.cbrt()).abs() < 1e-14);
/// ```
pub fn solve<D: Dim, P: NewtonProblem<D>>(
    problem: &mut P,
    x: &mut OVector<f64, D>,
    ws: &mut NewtonWorkspace<D>,
    params: &NewtonParams,
) -> Result<NewtonReport, P::Error>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    params.check()?;
    if ws.dim() != x.len() {
        return Err(NewtonError::InvalidParameter {
            what: "workspace",
            reason: "must be sized for the unknowns",
        }
        .into());
    }
    problem.residual(x, &mut ws.residual)?;
    let mut norm = ws.residual.norm();
    if !norm.is_finite() {
        return Err(NewtonError::NonFinite { iteration: 0 }.into());
    }
    let mut iterations = 0usize;
    loop {
        if norm <= params.tolerance {
            return Ok(NewtonReport {
                iterations,
                residual: norm,
            });
        }
        if iterations >= params.max_iterations {
            return Err(no_convergence(iterations, norm, params).into());
        }
        iterations += 1;
        problem.tangent(x, &mut ws.tangent)?;
        ws.step.copy_from(&ws.residual);
        ws.step.neg_mut();
        if !lu_solve_in_place(&mut ws.tangent, &mut ws.step) {
            problem.tangent(x, &mut ws.tangent)?;
            return Err(NewtonError::SingularTangent {
                iteration: iterations,
                cond: condition_number(&ws.tangent),
            }
            .into());
        }
        let mut length = problem.step_norm(&ws.step);
        if !length.is_finite() {
            return Err(NewtonError::NonFinite {
                iteration: iterations,
            }
            .into());
        }
        if length > params.max_step {
            ws.step *= params.max_step / length;
            length = params.max_step;
        }
        let accepted = if params.max_backtracks == 0 {
            *x += &ws.step;
            problem.residual(x, &mut ws.residual)?;
            norm = ws.residual.norm();
            if !norm.is_finite() {
                return Err(NewtonError::NonFinite {
                    iteration: iterations,
                }
                .into());
            }
            true
        } else {
            let mut alpha = 1.0;
            let mut accepted = false;
            for _ in 0..params.max_backtracks {
                ws.trial.copy_from(x);
                ws.trial.axpy(alpha, &ws.step, 1.0);
                problem.residual(&ws.trial, &mut ws.trial_residual)?;
                let trial = ws.trial_residual.norm();
                if trial.is_finite() && (trial < norm || trial <= params.tolerance) {
                    x.copy_from(&ws.trial);
                    std::mem::swap(&mut ws.residual, &mut ws.trial_residual);
                    norm = trial;
                    accepted = true;
                    break;
                }
                alpha *= 0.5;
            }
            accepted
        };
        if length <= params.step_tolerance {
            // The step is at the round-off of x: nothing more to gain.
            return Ok(NewtonReport {
                iterations,
                residual: norm,
            });
        }
        if !accepted {
            return Err(no_convergence(iterations, norm, params).into());
        }
    }
}

fn no_convergence(iterations: usize, residual: f64, params: &NewtonParams) -> NewtonError {
    NewtonError::NoConvergence {
        iterations,
        residual,
        tolerance: params.tolerance,
    }
}

/// Solve `a x = b` in place (`b` becomes `x`, `a` is destroyed) by Gaussian elimination with partial
/// pivoting, allocation-free for any dimension. Returns `false` when a pivot is at most `n ε max|a|`
/// (numerically singular) or `a` is not finite.
///
/// ```
/// use nalgebra::{Matrix2, Vector2};
/// let mut a = Matrix2::new(0.0, 2.0, 1.0, 1.0);
/// let mut b = Vector2::new(4.0, 3.0);
/// assert!(screw_core::newton::lu_solve_in_place(&mut a, &mut b));
/// assert_eq!(b, Vector2::new(1.0, 2.0));
/// let mut singular = Matrix2::new(1.0, 2.0, 2.0, 4.0);
/// assert!(!screw_core::newton::lu_solve_in_place(&mut singular, &mut Vector2::new(1.0, 1.0)));
/// ```
pub fn lu_solve_in_place<D: Dim>(a: &mut OMatrix<f64, D, D>, b: &mut OVector<f64, D>) -> bool
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    let n = a.nrows();
    let scale = a.iter().fold(0.0f64, |s, x| s.max(x.abs()));
    if !scale.is_finite() {
        return false;
    }
    if scale == 0.0 {
        return n == 0;
    }
    let threshold = n as f64 * f64::EPSILON * scale;
    for col in 0..n {
        let mut piv = col;
        for r in col + 1..n {
            if a[(r, col)].abs() > a[(piv, col)].abs() {
                piv = r;
            }
        }
        if a[(piv, col)].abs() <= threshold {
            return false;
        }
        if piv != col {
            a.swap_rows(piv, col);
            b.swap_rows(piv, col);
        }
        let d = a[(col, col)];
        for r in col + 1..n {
            let factor = a[(r, col)] / d;
            if factor != 0.0 {
                for c in col..n {
                    a[(r, c)] -= factor * a[(col, c)];
                }
                b[r] -= factor * b[col];
            }
        }
    }
    for r in (0..n).rev() {
        let mut s = b[r];
        for c in r + 1..n {
            s -= a[(r, c)] * b[c];
        }
        b[r] = s / a[(r, r)];
    }
    true
}

/// 2-norm condition number `σ_max / σ_min` (infinite for a singular or non-finite matrix); allocates, for error
/// paths.
///
/// ```
/// let m = nalgebra::Matrix2::new(2.0, 0.0, 0.0, 0.5);
/// assert!((screw_core::newton::condition_number(&m) - 4.0).abs() < 1e-12);
/// ```
pub fn condition_number<D: Dim>(a: &OMatrix<f64, D, D>) -> f64
where
    DefaultAllocator: Allocator<D, D>,
{
    if !a.iter().all(|v| v.is_finite()) {
        return f64::INFINITY;
    }
    let d = DMatrix::from_iterator(a.nrows(), a.ncols(), a.iter().copied());
    let s = d.singular_values();
    let max = s.iter().fold(0.0f64, |m, x| m.max(*x));
    let min = s.iter().fold(f64::INFINITY, |m, x| m.min(*x));
    if min > 0.0 {
        max / min
    } else {
        f64::INFINITY
    }
}
