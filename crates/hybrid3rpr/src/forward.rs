//! Forward (direct) kinematics of the 3-RPR wrist: all assembly modes from three leg lengths, and a Newton
//! tracker of the mode nearest a previous pose.
//!
//! ```text
//! unknowns      u = C_1 − B_1 (|u| = l_1) and φ;   C_i = B_1 + u + R(φ) d_i,  d_i = c_i − c_1
//! legs 2, 3     |u + g_i|² = l_i²,  g_i(φ) = B_1 − B_i + R(φ) d_i   ⇒   g_iᵀ u = h_i = (l_i² − l_1² − |g_i|²)/2
//! linear in u   M(φ) u = h(φ),  M = [g_2ᵀ; g_3ᵀ]   ⇒   u = adj(M) h / det M
//! leg 1         P(φ) = |adj(M) h|² − l_1² det(M)² = 0,  a trigonometric polynomial of degree 4 in φ
//! half angle    φ = φ₀ + 2 atan t:  Q(t) = (1+t²)⁴ P(φ) is a real polynomial of degree 8 whose roots include
//!               the two spurious circular points t = ±i (the classical degree-6 direct problem)
//! ```
//! Roots of `Q` are the eigenvalues of its 8×8 companion matrix (nalgebra's real Schur form); every real or
//! nearly-real root is back-substituted, polished by Newton on the three leg equations, kept if it reproduces
//! the leg lengths to [`FK_TOLERANCE`] (relative to the characteristic length), and deduplicated. `φ₀` is chosen
//! so that `t = ∞` (`φ = φ₀ + π`) is far from a root, which keeps the leading coefficient of `Q` away from zero.
//!
//! Kinematics has no preferred unit. `P` has units length⁶, so the problem is solved in dimensionless form:
//! every length is divided by the characteristic length `L_c = 2^⌊log₂ max(L, max l_i)⌋` (`L` the wrist scale,
//! a power of two so the division is exact) and the modes are scaled back. A wrist written in micrometres,
//! metres or kilometres therefore gives the same modes, scaled, over the whole floating-point range. At most 6
//! regular modes are returned (the classical bound): should rounding split one root into two regular poses, the
//! closest pair is merged.

use crate::pose::wrap_angle;
use crate::{HybridError, PlanarPose, Wrist3RPR, SINGULAR_COND};
use nalgebra::{Complex, Matrix2, Matrix3, SMatrix, Vector2, Vector3, U3};
use screw_core::newton::{self, NewtonError, NewtonParams, NewtonProblem, NewtonWorkspace};

/// Leg-length tolerance of the direct kinematics, relative: every returned mode satisfies
/// `|l_i(pose) − l_i| ≤ FK_TOLERANCE · max(L, max_j l_j)` with `L` the wrist scale ([`Wrist3RPR::scale`]).
///
/// ```
/// use hybrid3rpr::{PlanarPose, Wrist3RPR, FK_TOLERANCE};
/// let w = Wrist3RPR::example();
/// let l = w.inverse_kinematics(&PlanarPose::new(0.01, -0.11, 0.1)).unwrap().lengths;
/// for m in &w.forward_kinematics(&l).unwrap() {
///     let back = w.inverse_kinematics(&m.pose).unwrap().lengths;
///     assert!((back - l).amax() <= FK_TOLERANCE * w.scale().max(l.amax()));
/// }
/// ```
pub const FK_TOLERANCE: f64 = 1e-9;

/// The most *regular* assembly modes a 3-RPR wrist has: the direct problem has degree 6.
///
/// ```
/// use hybrid3rpr::{PlanarPose, Wrist3RPR, MAX_REGULAR_MODES};
/// let w = Wrist3RPR::example();
/// let l = w.inverse_kinematics(&PlanarPose::new(0.0, -0.12, 0.0)).unwrap().lengths;
/// let modes = w.forward_kinematics(&l).unwrap();
/// assert!(modes.iter().filter(|m| !m.is_singular()).count() <= MAX_REGULAR_MODES);
/// ```
pub const MAX_REGULAR_MODES: usize = 6;

/// `2^⌊log₂ m⌋` for a positive finite `m` (`2^−1022` for a subnormal `m`): dividing by it is exact.
fn power_of_two_below(m: f64) -> f64 {
    let exponent = (m.to_bits() >> 52) & 0x7ff;
    if exponent == 0 {
        f64::MIN_POSITIVE
    } else {
        f64::from_bits(exponent << 52)
    }
}

/// The most assembly modes the direct problem can have (the classical bound is 6; 8 is the degree of the
/// half-angle polynomial and leaves room for a mode counted twice at a singularity before deduplication).
pub const MAX_MODES: usize = 8;

/// One assembly mode: a platform pose reproducing the leg lengths, with its singularity measure.
///
/// ```
/// use hybrid3rpr::{PlanarPose, Wrist3RPR};
/// let w = Wrist3RPR::example();
/// let l = w.inverse_kinematics(&PlanarPose::new(0.01, -0.11, 0.1)).unwrap().lengths;
/// let modes = w.forward_kinematics(&l).unwrap();
/// assert!(modes.iter().all(|m| m.cond >= 1.0));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AssemblyMode {
    /// The platform pose (wrist-base frame), `φ` wrapped into `(−π, π]`.
    pub pose: PlanarPose,
    /// [`Wrist3RPR::singularity`] at that pose; above [`SINGULAR_COND`] the mode is a singular pose.
    pub cond: f64,
}

impl AssemblyMode {
    /// `true` if the mode is a singular pose (`cond >` [`SINGULAR_COND`]).
    ///
    /// ```
    /// use hybrid3rpr::{AssemblyMode, PlanarPose};
    /// assert!(AssemblyMode { pose: PlanarPose::identity(), cond: f64::INFINITY }.is_singular());
    /// ```
    pub fn is_singular(&self) -> bool {
        self.cond > SINGULAR_COND
    }
}

/// All assembly modes for one set of leg lengths: a fixed-capacity list (no allocation), at most
/// [`MAX_MODES`] entries, sorted by `φ`.
///
/// ```
/// use hybrid3rpr::{PlanarPose, Wrist3RPR};
/// let w = Wrist3RPR::example();
/// let truth = PlanarPose::new(0.01, -0.11, 0.1);
/// let modes = w.forward_kinematics(&w.inverse_kinematics(&truth).unwrap().lengths).unwrap();
/// // Complex roots pair up, so a generic wrist has an even number of real modes: at least two here.
/// assert!(modes.len() >= 2 && modes.len() % 2 == 0);
/// assert!(modes.iter().any(|m| m.pose.distance(&truth, 1.0) < 1e-8));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AssemblyModes {
    modes: [AssemblyMode; MAX_MODES],
    len: usize,
}

impl AssemblyModes {
    fn empty() -> Self {
        Self {
            modes: [AssemblyMode {
                pose: PlanarPose::identity(),
                cond: f64::INFINITY,
            }; MAX_MODES],
            len: 0,
        }
    }

    /// Number of modes found (0 if the leg lengths cannot be assembled).
    ///
    /// ```
    /// let w = hybrid3rpr::Wrist3RPR::example();
    /// // Legs far too short to reach: no assembly.
    /// assert_eq!(w.forward_kinematics(&nalgebra::Vector3::new(1e-3, 1e-3, 0.5)).unwrap().len(), 0);
    /// ```
    pub fn len(&self) -> usize {
        self.len
    }

    /// `true` if no mode was found.
    ///
    /// ```
    /// let w = hybrid3rpr::Wrist3RPR::example();
    /// assert!(w.forward_kinematics(&nalgebra::Vector3::new(1e-3, 1e-3, 0.5)).unwrap().is_empty());
    /// ```
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The modes as a slice.
    ///
    /// ```
    /// use hybrid3rpr::{PlanarPose, Wrist3RPR};
    /// let w = Wrist3RPR::example();
    /// let l = w.inverse_kinematics(&PlanarPose::new(0.0, -0.12, 0.0)).unwrap().lengths;
    /// assert!(!w.forward_kinematics(&l).unwrap().as_slice().is_empty());
    /// ```
    pub fn as_slice(&self) -> &[AssemblyMode] {
        &self.modes[..self.len]
    }

    /// Iterator over the modes.
    ///
    /// ```
    /// use hybrid3rpr::{PlanarPose, Wrist3RPR};
    /// let w = Wrist3RPR::example();
    /// let l = w.inverse_kinematics(&PlanarPose::new(0.0, -0.12, 0.0)).unwrap().lengths;
    /// assert!(w.forward_kinematics(&l).unwrap().iter().all(|m| m.pose.phi.is_finite()));
    /// ```
    pub fn iter(&self) -> std::slice::Iter<'_, AssemblyMode> {
        self.as_slice().iter()
    }

    /// The mode nearest `pose` in the metric of [`PlanarPose::distance`] with `scale`, if any.
    ///
    /// ```
    /// use hybrid3rpr::{PlanarPose, Wrist3RPR};
    /// let w = Wrist3RPR::example();
    /// let truth = PlanarPose::new(0.0, -0.11, 0.05);
    /// let modes = w.forward_kinematics(&w.inverse_kinematics(&truth).unwrap().lengths).unwrap();
    /// assert!(modes.nearest(&truth, 0.1).unwrap().pose.distance(&truth, 0.1) < 1e-9);
    /// ```
    pub fn nearest(&self, pose: &PlanarPose, scale: f64) -> Option<&AssemblyMode> {
        self.iter().min_by(|a, b| {
            a.pose
                .distance(pose, scale)
                .total_cmp(&b.pose.distance(pose, scale))
        })
    }

    /// Add `mode` unless it repeats one already found; `size` is the characteristic length of the problem.
    fn push_unique(&mut self, mode: AssemblyMode, scale: f64, size: f64) {
        // Two roots of Q can polish to the same pose (a double root at a singularity, or a nearly-real pair).
        let dup = self
            .as_slice()
            .iter()
            .any(|m| m.pose.distance(&mode.pose, scale) < 1e-7 * size);
        if !dup && self.len < MAX_MODES {
            self.modes[self.len] = mode;
            self.len += 1;
        }
    }

    /// Enforce the bound of [`MAX_REGULAR_MODES`]: while more regular modes remain, the closest pair of regular
    /// modes is one root split by rounding; keep the member with the smaller leg-length error.
    fn merge_excess_regular(&mut self, scale: f64, leg_error: impl Fn(&PlanarPose) -> f64) {
        while self.iter().filter(|m| !m.is_singular()).count() > MAX_REGULAR_MODES {
            let mut closest = (f64::INFINITY, 0, 0);
            for i in 0..self.len {
                for j in (i + 1)..self.len {
                    let (a, b) = (&self.modes[i], &self.modes[j]);
                    if a.is_singular() || b.is_singular() {
                        continue;
                    }
                    let d = a.pose.distance(&b.pose, scale);
                    if d < closest.0 {
                        closest = (d, i, j);
                    }
                }
            }
            let (_, i, j) = closest;
            let drop = if leg_error(&self.modes[i].pose) <= leg_error(&self.modes[j].pose) {
                j
            } else {
                i
            };
            self.modes.copy_within(drop + 1..self.len, drop);
            self.len -= 1;
        }
    }
}

impl<'a> IntoIterator for &'a AssemblyModes {
    type Item = &'a AssemblyMode;
    type IntoIter = std::slice::Iter<'a, AssemblyMode>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

/// Trigonometric polynomial of degree 4: `P(φ) = a₀ + Σ_{k=1..4} (a_k cos kφ + b_k sin kφ)`.
struct TrigPoly {
    a: [f64; 5],
    b: [f64; 5],
}

impl TrigPoly {
    fn eval(&self, phi: f64) -> f64 {
        let mut s = self.a[0];
        for k in 1..5 {
            let (sk, ck) = (k as f64 * phi).sin_cos();
            s += self.a[k] * ck + self.b[k] * sk;
        }
        s
    }

    fn max_coefficient(&self) -> f64 {
        self.a
            .iter()
            .chain(self.b.iter())
            .map(|v| v.abs())
            .fold(0.0, f64::max)
    }
}

fn cmul_poly(
    p: &[Complex<f64>; 9],
    q: Complex<f64>,
    shift_coeff: Complex<f64>,
) -> [Complex<f64>; 9] {
    // p · (q + shift_coeff·t), truncated to degree 8 (callers never exceed it).
    let mut out = [Complex::new(0.0, 0.0); 9];
    for i in 0..9 {
        out[i] += p[i] * q;
        if i + 1 < 9 {
            out[i + 1] += p[i] * shift_coeff;
        }
    }
    out
}

impl Wrist3RPR {
    /// `P(φ)` of the module docs for leg lengths `l`, with the back-substitution data.
    fn fk_linear_system(&self, l: &Vector3<f64>, phi: f64) -> (Matrix2<f64>, Vector2<f64>) {
        let rot = PlanarPose::new(0.0, 0.0, phi).rotation();
        let mut m = Matrix2::zeros();
        let mut h = Vector2::zeros();
        for (row, i) in [1usize, 2].into_iter().enumerate() {
            let g = self.base_points()[0] - self.base_points()[i]
                + rot * (self.platform_points()[i] - self.platform_points()[0]);
            m[(row, 0)] = g.x;
            m[(row, 1)] = g.y;
            h[row] = 0.5 * (l[i] * l[i] - l[0] * l[0] - g.norm_squared());
        }
        (m, h)
    }

    fn fk_residual(&self, l: &Vector3<f64>, phi: f64) -> f64 {
        let (m, h) = self.fk_linear_system(l, phi);
        let adj = Matrix2::new(m[(1, 1)], -m[(0, 1)], -m[(1, 0)], m[(0, 0)]);
        let det = m.determinant();
        (adj * h).norm_squared() - l[0] * l[0] * det * det
    }

    fn fk_trig_poly(&self, l: &Vector3<f64>) -> TrigPoly {
        // P is a trigonometric polynomial of degree 4, so 9 equispaced samples determine its Fourier
        // coefficients exactly (no aliasing): a discrete Fourier transform of the samples.
        const N: usize = 9;
        let mut a = [0.0; 5];
        let mut b = [0.0; 5];
        for j in 0..N {
            let phi = 2.0 * std::f64::consts::PI * j as f64 / N as f64;
            let p = self.fk_residual(l, phi);
            a[0] += p / N as f64;
            for k in 1..5 {
                let (s, c) = (k as f64 * phi).sin_cos();
                a[k] += 2.0 * p * c / N as f64;
                b[k] += 2.0 * p * s / N as f64;
            }
        }
        TrigPoly { a, b }
    }

    fn fk_equations(&self, l: &Vector3<f64>, p: &PlanarPose) -> (Vector3<f64>, Matrix3<f64>) {
        // F_i = (|C_i − B_i|² − l_i²)/2 and its Jacobian in (x, y, φ).
        let mut f = Vector3::zeros();
        let mut jac = Matrix3::zeros();
        let rot = p.rotation();
        for i in 0..3 {
            let rc = rot * self.platform_points()[i];
            let d = p.origin() + rc - self.base_points()[i];
            f[i] = 0.5 * (d.norm_squared() - l[i] * l[i]);
            jac[(i, 0)] = d.x;
            jac[(i, 1)] = d.y;
            jac[(i, 2)] = d.x * (-rc.y) + d.y * rc.x;
        }
        (f, jac)
    }

    fn leg_length_error(&self, l: &Vector3<f64>, p: &PlanarPose) -> f64 {
        let rot = p.rotation();
        (0..3)
            .map(|i| {
                ((p.origin() + rot * self.platform_points()[i] - self.base_points()[i]).norm()
                    - l[i])
                    .abs()
            })
            .fold(0.0, f64::max)
    }

    /// Newton ([`screw_core::newton`]) on the three leg equations from `start`; `None` if it does not reach
    /// [`FK_TOLERANCE`]. The leg equations are quadratics: every step is taken in full (no backtracking, which
    /// would stall at a singular pose), limited to the wrist size, until it reaches round-off or `max_iter`
    /// runs out; then the iterate is judged on its leg-length error, since a singular pose converges only
    /// linearly.
    fn fk_newton(
        &self,
        l: &Vector3<f64>,
        start: PlanarPose,
        max_iter: usize,
    ) -> Option<PlanarPose> {
        let tol = FK_TOLERANCE * self.scale().max(l.amax());
        let mut x = Vector3::new(start.x, start.y, start.phi);
        let params = NewtonParams {
            tolerance: 0.0,
            max_iterations: max_iter,
            // Far from the solution Newton on quadratics can overshoot.
            max_step: 2.0 * (self.scale() + l.amax()),
            step_tolerance: 1e-15 * (1.0 + self.scale()),
            max_backtracks: 0,
        };
        let mut problem = LegEquations {
            wrist: self,
            l,
            jacobian: Matrix3::zeros(),
        };
        match newton::solve(
            &mut problem,
            &mut x,
            &mut NewtonWorkspace::new_fixed(),
            &params,
        ) {
            Ok(_) | Err(NewtonError::NoConvergence { .. }) => {}
            Err(_) => return None,
        }
        let p = PlanarPose::new(x.x, x.y, x.z);
        (self.leg_length_error(l, &p) <= tol).then(|| PlanarPose::new(p.x, p.y, wrap_angle(p.phi)))
    }

    /// Path following in leg-length space from `(start, l_start)` to `l_goal`: Newton from `start`, accepted
    /// only if its first (linear-prediction) step is shorter than `4 L / cond(start)` and the converged pose stays
    /// within a quarter of that step of the prediction, i.e. Newton stayed in its quadratic basin rather than
    /// jumping to a nearby mode; otherwise the leg-length interval is halved (at most 2^12 pieces). `None` if the
    /// path cannot be followed (a singularity on the way).
    fn fk_continue(
        &self,
        l_goal: &Vector3<f64>,
        l_start: &Vector3<f64>,
        start: PlanarPose,
        depth: usize,
    ) -> Option<PlanarPose> {
        let (f, jac) = self.fk_equations(l_goal, &start);
        let first = jac.lu().solve(&(-f))?;
        let metric = |v: &Vector3<f64>| v.fixed_rows::<2>(0).norm() + self.scale() * v.z.abs();
        // Near a singularity two modes are about L/cond apart (they merge where cond = ∞): keep each piece of
        // the path well inside that distance.
        let reach = 4.0 * self.scale() / self.singularity(&start).max(1.0);
        if metric(&first) <= reach {
            if let Some(p) = self.fk_newton(l_goal, start, 30) {
                let total =
                    Vector3::new(p.x - start.x, p.y - start.y, wrap_angle(p.phi - start.phi));
                if metric(&(total - first)) <= 0.25 * metric(&first) + 1e-12 * self.scale() {
                    return Some(p);
                }
            }
        }
        if depth >= 12 {
            return None;
        }
        let l_mid = (l_start + l_goal) * 0.5;
        let mid = self.fk_continue(&l_mid, l_start, start, depth + 1)?;
        self.fk_continue(l_goal, &l_mid, mid, depth + 1)
    }

    /// All assembly modes for leg lengths `l` (forward kinematics), sorted by `φ`.
    ///
    /// Unreachable leg lengths give an **empty** list (not an error).
    ///
    /// # Errors
    /// [`HybridError::NonFinite`], [`HybridError::InvalidParameter`] for a non-positive length,
    /// [`HybridError::ContinuumOfSolutions`] if `P(φ) ≡ 0` (an architecturally singular wrist or a self-motion),
    /// [`HybridError::NoConvergence`] if the eigenvalue solver fails (not observed in practice).
    ///
    /// ```
    /// use hybrid3rpr::{PlanarPose, Wrist3RPR};
    /// let w = Wrist3RPR::example();
    /// let truth = PlanarPose::new(0.02, -0.1, -0.2);
    /// let l = w.inverse_kinematics(&truth).unwrap().lengths;
    /// let modes = w.forward_kinematics(&l).unwrap();
    /// for m in &modes {
    ///     let back = w.inverse_kinematics(&m.pose).unwrap().lengths;
    ///     assert!((back - l).amax() < 1e-9);
    /// }
    /// assert!(modes.nearest(&truth, 0.1).unwrap().pose.distance(&truth, 0.1) < 1e-9);
    /// ```
    pub fn forward_kinematics(&self, l: &Vector3<f64>) -> Result<AssemblyModes, HybridError> {
        check_leg_lengths(l)?;
        let unit = self.fk_unit(l);
        let mut modes = self.in_units_of(unit).fk_dimensionless(&(l / unit))?;
        for m in &mut modes.modes[..modes.len] {
            m.pose = PlanarPose::new(m.pose.x * unit, m.pose.y * unit, m.pose.phi);
            m.pose.check_finite("assembly mode (overflow)")?;
        }
        Ok(modes)
    }

    /// The characteristic length `L_c = 2^⌊log₂ max(L, max l_i)⌋` of the module docs.
    fn fk_unit(&self, l: &Vector3<f64>) -> f64 {
        power_of_two_below(self.scale().max(l.amax()))
    }

    /// [`Wrist3RPR::forward_kinematics`] for a wrist and legs already divided by their characteristic length.
    fn fk_dimensionless(&self, l: &Vector3<f64>) -> Result<AssemblyModes, HybridError> {
        let poly = self.fk_trig_poly(l);
        let size = self.scale().max(l.amax());
        let pmax = poly.max_coefficient();
        // P has units length⁶; relative to the problem size a vanishing P means every φ solves it.
        if pmax <= 1e-13 * size.powi(6) {
            return Err(HybridError::ContinuumOfSolutions);
        }
        // φ₀ such that φ₀ + π (t = ∞) is as far from a root as possible among a few candidates.
        let mut phi0 = 0.0;
        let mut best = -1.0;
        for j in 0..16 {
            let cand = 2.0 * std::f64::consts::PI * j as f64 / 16.0;
            let v = poly.eval(cand + std::f64::consts::PI).abs();
            if v > best {
                best = v;
                phi0 = cand;
            }
        }
        // Q(t) = Σ_k Re(A_k e^{ikφ₀} (1+it)^{4+k} (1−it)^{4−k}),  A_0 = a₀, A_k = a_k − i b_k.
        let one = Complex::new(1.0, 0.0);
        let it = Complex::new(0.0, 1.0);
        let mut q = [0.0; 9];
        for k in 0..5 {
            let ak = if k == 0 {
                Complex::new(poly.a[0], 0.0)
            } else {
                Complex::new(poly.a[k], -poly.b[k])
            };
            let rot = Complex::from_polar(1.0, k as f64 * phi0);
            let mut p = [Complex::new(0.0, 0.0); 9];
            p[0] = ak * rot;
            for _ in 0..(4 + k) {
                p = cmul_poly(&p, one, it);
            }
            for _ in 0..(4 - k) {
                p = cmul_poly(&p, one, -it);
            }
            for (qi, pi) in q.iter_mut().zip(p.iter()) {
                *qi += pi.re;
            }
        }
        let lead = q[8];
        let mut modes = AssemblyModes::empty();
        if lead.abs() <= 1e-300 || !lead.is_finite() {
            return Err(HybridError::ContinuumOfSolutions);
        }
        // Companion matrix of the monic Q: its eigenvalues are the roots.
        let mut comp = SMatrix::<f64, 8, 8>::zeros();
        for i in 1..8 {
            comp[(i, i - 1)] = 1.0;
        }
        for i in 0..8 {
            comp[(i, 7)] = -q[i] / lead;
        }
        let schur = nalgebra::linalg::Schur::try_new(comp, 1e-15, 10_000).ok_or(
            HybridError::NoConvergence {
                what: "companion-matrix eigenvalues",
                iterations: 10_000,
            },
        )?;
        let roots = schur.complex_eigenvalues();
        for r in roots.iter() {
            // Accept nearly-real roots generously: a double root at a singular pose splits into a complex pair
            // of size √ε; Newton below decides which candidates are true modes.
            if r.im.abs() > 1e-3 * (1.0 + r.re.abs()) {
                continue;
            }
            let phi = phi0 + 2.0 * r.re.atan();
            for start in self.fk_back_substitute(l, phi) {
                if let Some(p) = start.and_then(|s| self.fk_newton(l, s, 60)) {
                    let cond = self.singularity(&p);
                    modes.push_unique(AssemblyMode { pose: p, cond }, self.scale(), size);
                }
            }
        }
        modes.merge_excess_regular(self.scale(), |p| self.leg_length_error(l, p));
        modes.modes[..modes.len].sort_by(|a, b| a.pose.phi.total_cmp(&b.pose.phi));
        Ok(modes)
    }

    /// Candidate poses for a root `φ` of `P`: `u = M⁻¹ h` when `M` is regular; otherwise the two intersections of
    /// the circle `|u| = l_1` with the better-conditioned line `g_iᵀ u = h_i`.
    fn fk_back_substitute(&self, l: &Vector3<f64>, phi: f64) -> [Option<PlanarPose>; 2] {
        let (m, h) = self.fk_linear_system(l, phi);
        let rot = PlanarPose::new(0.0, 0.0, phi).rotation();
        let pose_from_u = |u: Vector2<f64>| {
            // C_1 = B_1 + u = origin + R c_1.
            let o = self.base_points()[0] + u - rot * self.platform_points()[0];
            PlanarPose::new(o.x, o.y, phi)
        };
        let det = m.determinant();
        let mnorm = m.norm_squared().max(f64::MIN_POSITIVE);
        if det.abs() > 1e-8 * mnorm {
            let u = Vector2::new(
                m[(1, 1)] * h[0] - m[(0, 1)] * h[1],
                -m[(1, 0)] * h[0] + m[(0, 0)] * h[1],
            ) / det;
            return [Some(pose_from_u(u)), None];
        }
        let row = if m.row(0).norm() >= m.row(1).norm() {
            0
        } else {
            1
        };
        let g = Vector2::new(m[(row, 0)], m[(row, 1)]);
        let gn = g.norm();
        if gn <= f64::MIN_POSITIVE {
            return [None, None];
        }
        let n = g / gn;
        let d = h[row] / gn;
        let rest = l[0] * l[0] - d * d;
        if rest < -1e-6 * l[0] * l[0] {
            return [None, None];
        }
        let s = rest.max(0.0).sqrt();
        let tangent = Vector2::new(-n.y, n.x);
        [
            Some(pose_from_u(n * d + tangent * s)),
            Some(pose_from_u(n * d - tangent * s)),
        ]
    }

    /// The assembly mode that continues a previous pose: Newton from `previous`, checked against its own linear
    /// prediction and refined by path following in leg-length space (halving the leg-length increment) so that it
    /// does not jump to a nearby mode (allocation-free: the per-tick sensor path). If the path cannot be followed
    /// (a singularity between the two), the nearest of all modes.
    ///
    /// # Errors
    /// As [`Wrist3RPR::forward_kinematics`], plus [`HybridError::NoAssembly`] if no mode exists and
    /// [`HybridError::Singular`] if the tracked pose is singular (`cond >` [`SINGULAR_COND`]): there, modes
    /// merge and tracking is ambiguous.
    ///
    /// ```
    /// use hybrid3rpr::{PlanarPose, Wrist3RPR};
    /// let w = Wrist3RPR::example();
    /// let truth = PlanarPose::new(0.003, -0.118, 0.02);
    /// let l = w.inverse_kinematics(&truth).unwrap().lengths;
    /// let found = w.forward_kinematics_near(&l, &PlanarPose::new(0.0, -0.12, 0.0)).unwrap();
    /// assert!(found.distance(&truth, 0.1) < 1e-10);
    /// ```
    pub fn forward_kinematics_near(
        &self,
        l: &Vector3<f64>,
        previous: &PlanarPose,
    ) -> Result<PlanarPose, HybridError> {
        check_leg_lengths(l)?;
        previous.check_finite("previous pose")?;
        // Solved in the dimensionless form of the module docs, like `forward_kinematics`.
        let unit = self.fk_unit(l);
        let w = self.in_units_of(unit);
        let previous_unit = PlanarPose::new(previous.x / unit, previous.y / unit, previous.phi);
        let pose = w.fk_near_dimensionless(&(l / unit), &previous_unit)?;
        let pose = PlanarPose::new(pose.x * unit, pose.y * unit, pose.phi);
        pose.check_finite("tracked pose (overflow)")
    }

    /// [`Wrist3RPR::forward_kinematics_near`] for a wrist, legs and pose already divided by the characteristic
    /// length.
    fn fk_near_dimensionless(
        &self,
        l: &Vector3<f64>,
        previous: &PlanarPose,
    ) -> Result<PlanarPose, HybridError> {
        let l_prev = self.inverse_kinematics(previous)?.lengths;
        let pose = match self.fk_continue(l, &l_prev, *previous, 0) {
            Some(p) => PlanarPose::new(p.x, p.y, previous.phi + wrap_angle(p.phi - previous.phi)),
            None => {
                let modes = self.fk_dimensionless(l)?;
                let m = modes
                    .nearest(previous, self.scale())
                    .ok_or(HybridError::NoAssembly)?;
                m.pose
            }
        };
        let cond = self.singularity(&pose);
        if cond > SINGULAR_COND {
            return Err(HybridError::Singular {
                what: "leg-line matrix j",
                cond,
            });
        }
        Ok(pose)
    }

    /// The wrench a sensorized wrist reports from measured leg lengths: forward kinematics (the mode nearest
    /// `previous`), then eq. 5.6. Returns the platform pose and the wrench, wrist-base coordinates.
    ///
    /// # Errors
    /// As [`Wrist3RPR::forward_kinematics_near`].
    ///
    /// ```
    /// use hybrid3rpr::{PlanarPose, Wrist3RPR};
    /// let w = Wrist3RPR::example();
    /// let truth = PlanarPose::new(0.004, -0.11, 0.03);
    /// let l = w.inverse_kinematics(&truth).unwrap().lengths;
    /// let (_, measured) = w.measured_wrench(&l, &PlanarPose::new(0.0, -0.12, 0.0)).unwrap();
    /// assert!((measured - w.wrench(&truth).unwrap()).norm() < 1e-6);
    /// ```
    pub fn measured_wrench(
        &self,
        l: &Vector3<f64>,
        previous: &PlanarPose,
    ) -> Result<(PlanarPose, screw_core::planar::PlanarWrench), HybridError> {
        let pose = self.forward_kinematics_near(l, previous)?;
        Ok((pose, self.wrench(&pose)?))
    }
}

/// Leg lengths must be finite and positive.
fn check_leg_lengths(l: &Vector3<f64>) -> Result<(), HybridError> {
    if !l.iter().all(|v| v.is_finite()) {
        return Err(HybridError::NonFinite {
            what: "leg lengths",
        });
    }
    if let Some(&bad) = l.iter().find(|&&v| v <= 0.0) {
        return Err(HybridError::InvalidParameter {
            what: "leg length",
            value: bad,
        });
    }
    Ok(())
}

/// The leg equations `F_i(x, y, φ) = (|C_i − B_i|² − l_i²) / 2` of a wrist for leg lengths `l`, as a Newton
/// problem; steps are measured as `‖δ[x, y]‖ + L |δφ|` (`L` the wrist size).
struct LegEquations<'a> {
    wrist: &'a Wrist3RPR,
    l: &'a Vector3<f64>,
    /// `∂F/∂(x, y, φ)` at the point of the last residual, which is where the solver asks for the tangent.
    jacobian: Matrix3<f64>,
}

impl NewtonProblem<U3> for LegEquations<'_> {
    type Error = NewtonError;

    fn residual(&mut self, x: &Vector3<f64>, r: &mut Vector3<f64>) -> Result<(), NewtonError> {
        (*r, self.jacobian) = self
            .wrist
            .fk_equations(self.l, &PlanarPose::new(x.x, x.y, x.z));
        Ok(())
    }

    fn tangent(&mut self, _x: &Vector3<f64>, t: &mut Matrix3<f64>) -> Result<(), NewtonError> {
        *t = self.jacobian;
        Ok(())
    }

    fn step_norm(&self, dx: &Vector3<f64>) -> f64 {
        dx.fixed_rows::<2>(0).norm() + self.wrist.scale() * dx.z.abs()
    }
}
