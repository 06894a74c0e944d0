//! Calibration of the joint stiffnesses `k_j` of a serial arm from tool deflections under known loads.

use super::error::check_dim;
use super::lstsq::{least_squares, LeastSquares};
use super::IdentifyError;
use crate::equilibrium::{load_geometric_stiffness, solve_into, EquilibriumParams, Workspace};
use nalgebra::{DMatrix, DVector, Matrix6xX, Point3, Vector6};
use screw_core::{SerialChain, Wrench};

/// Settings of [`identify_joint_stiffness`].
///
/// ```
/// use isocomp::identify::JointFitOptions;
/// let o = JointFitOptions { robust: true, ..Default::default() };
/// assert!(!o.loaded && o.huber_threshold > 3.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointFitOptions {
    /// The tool point in tip-frame coordinates (the tip origin by default): where the loads act and whose
    /// deflection is measured.
    pub tool_point: Point3<f64>,
    /// Model the load's geometric stiffness (heavy loads): each measurement is predicted by the nonlinear
    /// equilibrium `k (q − q_e) = J(q)ᵀ w` of [`crate::equilibrium`], whose tangent is `k − G(q)` with `G`
    /// from [`load_geometric_stiffness`]. Off: the linear model `δx = J k⁻¹ Jᵀ w`.
    pub loaded: bool,
    /// Huber loss on the measurements (iteratively reweighted least squares) instead of plain least squares,
    /// for data with outliers.
    pub robust: bool,
    /// The Huber threshold in robust standard deviations of a measurement's residual norm; default 3.55
    /// (`√χ²₆(0.95)`: 95 % of clean measurements keep their full weight).
    pub huber_threshold: f64,
    /// Iteration budget of the reweighting and Gauss–Newton loops. Default 100.
    pub max_iterations: usize,
}

impl Default for JointFitOptions {
    fn default() -> Self {
        Self {
            tool_point: Point3::origin(),
            loaded: false,
            robust: false,
            huber_threshold: 12.592f64.sqrt(),
            max_iterations: 100,
        }
    }
}

/// The result of [`identify_joint_stiffness`].
///
/// ```
/// use nalgebra::{DMatrix, DVector};
/// use isocomp::identify::JointStiffnessFit;
/// let fit = JointStiffnessFit {
///     k: DVector::from_vec(vec![500.0]), stderr: DVector::from_vec(vec![1.0]), residual_rms: [1e-6, 0.0],
///     cond: 1.0, weights: DVector::from_element(3, 1.0), iterations: 1,
/// };
/// assert_eq!(fit.k.len(), fit.stderr.len());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct JointStiffnessFit {
    /// The joint stiffnesses `k_j`, N m/rad (N/m for prismatic joints).
    pub k: DVector<f64>,
    /// Their standard errors (from the Jacobian of the fit, `se(k_j) = k_j² se(c_j)`).
    pub stderr: DVector<f64>,
    /// RMS of the deflection residual: `[translation (m), rotation (rad)]` over components and measurements
    /// (0 for a group that was not measured).
    pub residual_rms: [f64; 2],
    /// 2-norm condition number of the regression in the compliances, its columns scaled to unit norm: how
    /// well the postures and loads separate the joints (1 is ideal; ≳ 10⁴ means poorly separated joints).
    pub cond: f64,
    /// Weight of each measurement in the final fit (all 1 unless `robust`; outliers get weights ≪ 1).
    pub weights: DVector<f64>,
    /// Reweighting / Gauss–Newton iterations (1 for the plain linear fit).
    pub iterations: usize,
}

/// Identify the joint stiffnesses `k` of `chain` from `m` measurements: at the posture `Q[i]` (the reference,
/// unloaded joint coordinates, `m × n`) the wrench `W[i] = [f; m]` (N, N m; base axes, about the undeformed
/// tool point `P(Q[i])`) deflected the tool by `D[i] = [δp; δθ]` (m, rad; `δp = P(q) − P(q_e)`, `δθ` the
/// rotation vector of `R(q) R(q_e)ᵀ`, base axes).
///
/// **Model.** `δx = J diag(c) Jᵀ w` with the compliances `c_j = 1/k_j`: linear in `c`,
/// `δx_i = Σ_j c_j J_j(q_i) (J_j(q_i)ᵀ w_i)`, so all postures stack into one tall linear least squares
/// (6 rows per measurement) solved by QR ([`least_squares`]). Rows are weighted by the inverse RMS
/// deflection of their kind (translation, rotation), which makes the fit independent of the units; a kind
/// whose deflections are all zero (e.g. a position-only tracker) is left out. With `loaded`, the model is
/// the nonlinear equilibrium of [`crate::equilibrium`] (the conservative congruence transformation
/// `K = k − G(q)` for the tangent, Chen & Kao 2000), fitted by Gauss–Newton from the linear solution.
/// With `robust`, a Huber loss on each measurement's weighted residual norm (iteratively reweighted, with a
/// median-based scale) bounds the pull of outliers.
///
/// # Errors
/// [`IdentifyError::DimensionMismatch`] / [`IdentifyError::NonFinite`] for bad shapes or values,
/// [`IdentifyError::InvalidParameter`] for a non-positive Huber threshold or a zero iteration budget,
/// [`IdentifyError::TooFewMeasurements`] when there are fewer scalar equations than joints or no deflection,
/// [`IdentifyError::NotIdentifiable`] when the data do not separate the joints,
/// [`IdentifyError::NonPositiveCompliance`] when a fitted compliance is ≤ 0,
/// [`IdentifyError::Equilibrium`] when a loaded equilibrium fails, [`IdentifyError::NoConvergence`].
///
/// ```
/// use nalgebra::{DMatrix, Point3};
/// use isocomp::identify::{identify_joint_stiffness, JointFitOptions};
/// use screw_core::SerialChain;
/// // A planar 2R arm, k = (300, 100) N m/rad, deflections from the linear model at three postures.
/// let arm = SerialChain::from_dh(&[0.0, 0.0], &[1.0, 0.8], &[0.0, 0.0]).unwrap();
/// let q = DMatrix::from_row_slice(3, 2, &[0.1, 0.5, 0.7, 1.2, -0.4, 2.0]);
/// let w = DMatrix::from_row_slice(3, 6, &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0,
///                                          1.0, 1.0, 0.0, 0.0, 0.0, 0.2]);
/// let mut d = DMatrix::zeros(3, 6);
/// for i in 0..3 {
///     let j = arm.jacobian(&[q[(i, 0)], q[(i, 1)]], &Point3::origin()).unwrap();
///     let c = nalgebra::DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0 / 300.0, 1.0 / 100.0]));
///     let t = &j * c * j.transpose() * w.row(i).transpose();
///     d.row_mut(i).copy_from(&t.transpose());
/// }
/// let fit = identify_joint_stiffness(&arm, &q, &w, &d, &JointFitOptions::default()).unwrap();
/// assert!((fit.k[0] - 300.0).abs() < 1e-9 && (fit.k[1] - 100.0).abs() < 1e-9);
/// ```
pub fn identify_joint_stiffness(
    chain: &SerialChain,
    q: &DMatrix<f64>,
    w: &DMatrix<f64>,
    d: &DMatrix<f64>,
    options: &JointFitOptions,
) -> Result<JointStiffnessFit, IdentifyError> {
    let n = chain.dof();
    let m = q.nrows();
    check_dim("Q columns", n, q.ncols())?;
    check_dim("W columns", 6, w.ncols())?;
    check_dim("D columns", 6, d.ncols())?;
    check_dim("W rows", m, w.nrows())?;
    check_dim("D rows", m, d.nrows())?;
    for (what, mat) in [("Q", q), ("W", w), ("D", d)] {
        if !mat.iter().all(|x| x.is_finite()) {
            return Err(IdentifyError::NonFinite { what });
        }
    }
    if !options.tool_point.coords.iter().all(|x| x.is_finite()) {
        return Err(IdentifyError::NonFinite { what: "tool_point" });
    }
    if !(options.huber_threshold.is_finite() && options.huber_threshold > 0.0) {
        return Err(IdentifyError::InvalidParameter {
            what: "huber_threshold",
            reason: "must be finite and > 0",
        });
    }
    if options.max_iterations == 0 {
        return Err(IdentifyError::InvalidParameter {
            what: "max_iterations",
            reason: "must be ≥ 1",
        });
    }

    // Row weights: the inverse RMS deflection of each kind; a kind never measured is left out.
    let rms =
        |c0: usize| (d.columns(c0, 3).iter().map(|x| x * x).sum::<f64>() / m.max(1) as f64).sqrt();
    let (rl, ra) = (rms(0), rms(3));
    let groups: Vec<(usize, f64)> = [(0usize, rl), (3usize, ra)]
        .into_iter()
        .filter(|(_, r)| *r > 0.0)
        .map(|(c0, r)| (c0, 1.0 / r))
        .collect();
    let rows_per = 3 * groups.len();
    if rows_per * m < n || groups.is_empty() {
        return Err(IdentifyError::TooFewMeasurements {
            needed: n,
            found: rows_per * m,
        });
    }

    // Jacobians at the reference postures and the linear regressors J_j (J_jᵀ w).
    let mut jac = Vec::with_capacity(m);
    let mut posture = vec![0.0; n];
    for i in 0..m {
        for (j, p) in posture.iter_mut().enumerate() {
            *p = q[(i, j)];
        }
        let mut ji = Matrix6xX::zeros(n);
        chain.jacobian_into(&posture, &options.tool_point, &mut ji)?;
        jac.push(ji);
    }
    let linear_block = |i: usize, out: &mut DMatrix<f64>| {
        let wi = Vector6::from_fn(|r, _| w[(i, r)]);
        for (j, col) in jac[i].column_iter().enumerate() {
            let tau = col.dot(&wi);
            for r in 0..6 {
                out[(r, j)] = col[r] * tau;
            }
        }
    };
    let system = Fit {
        m,
        n,
        rows_per,
        groups: &groups,
        d,
    };
    let mut weights = DVector::from_element(m, 1.0);
    let mut blocks = vec![DMatrix::zeros(6, n); m];
    let mut prediction = DMatrix::zeros(m, 6);
    let mut iterations = 0;

    // Stage 1: the linear model, exact in one solve; reweighted until the Huber weights settle when robust.
    for (i, b) in blocks.iter_mut().enumerate() {
        linear_block(i, b);
    }
    let (mut ls, mut c) = loop {
        iterations += 1;
        let ls = system.solve(&blocks, &prediction, &weights)?;
        let c = ls.x.clone();
        system.predict_linear(&blocks, &c, &mut prediction);
        if !options.robust {
            break (ls, c);
        }
        let new_w = huber_weights(
            &system.residuals(&prediction),
            rows_per,
            options.huber_threshold,
        );
        let change = (&new_w - &weights).amax();
        weights = new_w;
        if change < 1e-9 {
            break (ls, c);
        }
        if iterations >= options.max_iterations {
            return Err(IdentifyError::NoConvergence {
                iterations,
                step: change,
            });
        }
        // The next solve is for the absolute compliances again: no prediction to subtract.
        prediction.fill(0.0);
    };
    check_positive(&c)?;

    // Stage 2 (loaded): Gauss–Newton on the nonlinear equilibrium, from the linear solution.
    if options.loaded {
        let params = EquilibriumParams {
            tool_point: options.tool_point,
            ..Default::default()
        };
        let mut ws = Workspace::new(n);
        let mut q_eq = vec![0.0; n];
        loop {
            iterations += 1;
            for (i, b) in blocks.iter_mut().enumerate() {
                sensitivity_block(
                    chain,
                    q,
                    w,
                    i,
                    &c,
                    &params,
                    &mut ws,
                    &mut q_eq,
                    b,
                    &mut prediction,
                )?;
            }
            let mut reweighted = false;
            if options.robust {
                let new_w = huber_weights(
                    &system.residuals(&prediction),
                    rows_per,
                    options.huber_threshold,
                );
                reweighted = (&new_w - &weights).amax() > 1e-9;
                weights = new_w;
            }
            let step_ls = system.solve(&blocks, &prediction, &weights)?;
            // Damped so that every compliance stays positive.
            let mut alpha = 1.0;
            let mut trial = &c + &step_ls.x;
            while trial.iter().any(|x| *x <= 0.0) && alpha > 1e-6 {
                alpha *= 0.5;
                trial = &c + &step_ls.x * alpha;
            }
            let step = (&trial - &c).norm() / trial.norm().max(f64::MIN_POSITIVE);
            c = trial;
            ls = step_ls;
            if step < 1e-10 && !reweighted {
                break;
            }
            if iterations >= options.max_iterations {
                return Err(IdentifyError::NoConvergence { iterations, step });
            }
        }
        check_positive(&c)?;
        for i in 0..m {
            equilibrium_prediction(
                chain,
                q,
                w,
                i,
                &c,
                &params,
                &mut ws,
                &mut q_eq,
                &mut prediction,
            )?;
        }
    } else {
        system.predict_linear(&blocks, &c, &mut prediction);
    }

    // Standard errors: s² (AᵀWA)⁻¹ at the final weights, s² from the weighted residual.
    let residual = system.residuals(&prediction);
    let (mut rss, mut used) = (0.0, 0.0);
    for i in 0..m {
        rss += weights[i] * residual.row(i).norm_squared();
        used += weights[i];
    }
    let s2 = rss / (used * rows_per as f64 - n as f64).max(1.0);
    let k = c.map(|x| 1.0 / x);
    let stderr = DVector::from_fn(n, |j, _| {
        (ls.normal_inverse[(j, j)] * s2).max(0.0).sqrt() * k[j] * k[j]
    });
    // Unweighted RMS in physical units.
    let mut residual_rms = [0.0; 2];
    for (g, (c0, s)) in groups.iter().enumerate() {
        let sum: f64 = (0..m)
            .map(|i| {
                (0..3)
                    .map(|r| (residual[(i, 3 * g + r)] / s).powi(2))
                    .sum::<f64>()
            })
            .sum();
        residual_rms[c0 / 3] = (sum / (3 * m) as f64).sqrt();
    }
    Ok(JointStiffnessFit {
        k,
        stderr,
        residual_rms,
        cond: ls.cond,
        weights,
        iterations,
    })
}

fn check_positive(c: &DVector<f64>) -> Result<(), IdentifyError> {
    match c.iter().enumerate().find(|(_, v)| **v <= 0.0) {
        Some((joint, v)) => Err(IdentifyError::NonPositiveCompliance {
            joint,
            compliance: *v,
        }),
        None => Ok(()),
    }
}

/// The stacked, weighted regression over all measurements.
struct Fit<'a> {
    m: usize,
    n: usize,
    rows_per: usize,
    /// `(first column of the kind in D, 1 / RMS deflection of that kind)`.
    groups: &'a [(usize, f64)],
    d: &'a DMatrix<f64>,
}

impl Fit<'_> {
    /// `min Σ_i w_i ‖S (blocks_i x − (d_i − prediction_i))‖²`.
    fn solve(
        &self,
        blocks: &[DMatrix<f64>],
        prediction: &DMatrix<f64>,
        weights: &DVector<f64>,
    ) -> Result<LeastSquares, IdentifyError> {
        let mut a = DMatrix::zeros(self.rows_per * self.m, self.n);
        let mut b = DVector::zeros(self.rows_per * self.m);
        for (i, block) in blocks.iter().enumerate() {
            let sw = weights[i].sqrt();
            let mut row = i * self.rows_per;
            for (c0, s) in self.groups {
                for r in *c0..*c0 + 3 {
                    for j in 0..self.n {
                        a[(row, j)] = block[(r, j)] * s * sw;
                    }
                    b[row] = (self.d[(i, r)] - prediction[(i, r)]) * s * sw;
                    row += 1;
                }
            }
        }
        let ls = least_squares(&a, &b)?;
        if ls.rank < self.n {
            return Err(IdentifyError::NotIdentifiable {
                rank: ls.rank,
                needed: self.n,
                cond: ls.cond,
            });
        }
        Ok(ls)
    }

    fn predict_linear(
        &self,
        blocks: &[DMatrix<f64>],
        c: &DVector<f64>,
        prediction: &mut DMatrix<f64>,
    ) {
        for (i, block) in blocks.iter().enumerate() {
            let v = block * c;
            for r in 0..6 {
                prediction[(i, r)] = v[r];
            }
        }
    }

    /// Weighted residuals `(m × rows_per)` of the measured kinds.
    fn residuals(&self, prediction: &DMatrix<f64>) -> DMatrix<f64> {
        let mut out = DMatrix::zeros(self.m, self.rows_per);
        for i in 0..self.m {
            let mut col = 0;
            for (c0, s) in self.groups {
                for r in *c0..*c0 + 3 {
                    out[(i, col)] = (self.d[(i, r)] - prediction[(i, r)]) * s;
                    col += 1;
                }
            }
        }
        out
    }
}

/// Huber weights of the measurements from their weighted residual norms, with the scale
/// `median(‖r_i‖) / √χ²_p(0.5)` (consistent for Gaussian noise).
fn huber_weights(residual: &DMatrix<f64>, rows_per: usize, threshold: f64) -> DVector<f64> {
    let norms: Vec<f64> = residual.row_iter().map(|r| r.norm()).collect();
    let mut sorted = norms.clone();
    sorted.sort_by(f64::total_cmp);
    let median = if sorted.is_empty() {
        0.0
    } else if sorted.len() % 2 == 1 {
        sorted[sorted.len() / 2]
    } else {
        0.5 * (sorted[sorted.len() / 2 - 1] + sorted[sorted.len() / 2])
    };
    // Median of χ² with 3 and 6 degrees of freedom.
    let chi2_median = if rows_per == 3 { 2.366 } else { 5.348 };
    let scale = median / f64::sqrt(chi2_median);
    let cut = threshold * scale;
    DVector::from_iterator(
        norms.len(),
        norms
            .iter()
            .map(|e| if *e <= cut || *e == 0.0 { 1.0 } else { cut / e }),
    )
}

fn posture_of(q: &DMatrix<f64>, i: usize) -> Vec<f64> {
    q.row(i).iter().copied().collect()
}

/// The nonlinear equilibrium prediction of measurement `i` at compliances `c` into `pred.row(i)`;
/// leaves the equilibrium joint coordinates in `q_eq`.
#[allow(clippy::too_many_arguments)]
fn equilibrium_prediction(
    chain: &SerialChain,
    q: &DMatrix<f64>,
    w: &DMatrix<f64>,
    i: usize,
    c: &DVector<f64>,
    params: &EquilibriumParams,
    ws: &mut Workspace,
    q_eq: &mut [f64],
    pred: &mut DMatrix<f64>,
) -> Result<(), IdentifyError> {
    let q_e = posture_of(q, i);
    let k = DMatrix::from_diagonal(&c.map(|x| 1.0 / x));
    let p_e = chain.base_from_tip(&q_e)? * params.tool_point;
    let wi = Wrench::from_vector(&Vector6::from_fn(|r, _| w[(i, r)]), p_e);
    let r = solve_into(chain, &q_e, &k, &wi, params, ws, q_eq).map_err(|source| {
        IdentifyError::Equilibrium {
            measurement: i,
            source,
        }
    })?;
    for a in 0..3 {
        pred[(i, a)] = r.displacement[a];
        pred[(i, a + 3)] = r.rotation[a];
    }
    Ok(())
}

/// Gauss–Newton sensitivities `∂δx_i/∂c` (6 × n) of the loaded model at the current equilibrium:
/// `∂q/∂k_j = −(k − G(q))⁻¹ e_j (q − q_e)_j`, `∂/∂c_j = −k_j² ∂/∂k_j`, `∂δx/∂q ≈ J(q)`.
#[allow(clippy::too_many_arguments)]
fn sensitivity_block(
    chain: &SerialChain,
    q: &DMatrix<f64>,
    w: &DMatrix<f64>,
    i: usize,
    c: &DVector<f64>,
    params: &EquilibriumParams,
    ws: &mut Workspace,
    q_eq: &mut [f64],
    block: &mut DMatrix<f64>,
    pred: &mut DMatrix<f64>,
) -> Result<(), IdentifyError> {
    let n = chain.dof();
    equilibrium_prediction(chain, q, w, i, c, params, ws, q_eq, pred)?;
    let q_e = posture_of(q, i);
    let j_eq = chain.jacobian(q_eq, &params.tool_point)?;
    let p_e = chain.base_from_tip(&q_e)? * params.tool_point;
    // The dead load [f; m], m about the undeformed tool point: what the equilibrium solver applies.
    let load = Wrench::from_vector(&Vector6::from_fn(|r, _| w[(i, r)]), p_e).to_vector();
    let g = load_geometric_stiffness(chain, &j_eq, &load).map_err(|source| {
        IdentifyError::Equilibrium {
            measurement: i,
            source,
        }
    })?;
    let k = c.map(|x| 1.0 / x);
    let tangent = DMatrix::from_diagonal(&k) - g;
    let lu = tangent.lu();
    let mut rhs = DMatrix::zeros(n, n);
    for j in 0..n {
        rhs[(j, j)] = (q_eq[j] - q_e[j]) * k[j] * k[j];
    }
    let dq_dc = lu.solve(&rhs).ok_or(IdentifyError::Equilibrium {
        measurement: i,
        source: crate::equilibrium::EquilibriumError::SingularTangent {
            iteration: 0,
            cond: f64::INFINITY,
        },
    })?;
    let s = &j_eq * dq_dc;
    block.copy_from(&s);
    Ok(())
}
