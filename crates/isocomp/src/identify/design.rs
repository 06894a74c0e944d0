//! Greedy D-optimal choice of measurement postures for [`super::identify_joint_stiffness`].

use super::IdentifyError;
use nalgebra::{DMatrix, Matrix6xX, Point3, Vector6};
use screw_core::SerialChain;

/// Settings of [`design_postures`].
///
/// ```
/// use isocomp::identify::DesignOptions;
/// let o = DesignOptions::default();
/// assert_eq!(o.loads.len(), 3); // unit forces along x, y, z
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct DesignOptions {
    /// The tool point in tip-frame coordinates (the tip origin by default).
    pub tool_point: Point3<f64>,
    /// The wrenches `[f; m]` (base axes, about the tool point) applied at every posture; default unit forces
    /// along x, y and z.
    pub loads: Vec<Vector6<f64>>,
    /// Weight of a rotation row relative to a translation row, m/rad: the ratio of the tracker's position
    /// noise to its orientation noise (1 m/rad by default; 0 designs for a position-only tracker).
    pub angular_weight: f64,
    /// Nominal joint stiffnesses (for example the data sheet's): when given, translation and rotation rows are
    /// weighted as [`super::identify_joint_stiffness`] weighs them (by the inverse RMS deflection of their
    /// kind, predicted over the candidates), and `angular_weight` is not used.
    pub nominal_k: Option<Vec<f64>>,
}

impl Default for DesignOptions {
    fn default() -> Self {
        let unit = |i| Vector6::from_fn(|r, _| if r == i { 1.0 } else { 0.0 });
        Self {
            tool_point: Point3::origin(),
            loads: vec![unit(0), unit(1), unit(2)],
            angular_weight: 1.0,
            nominal_k: None,
        }
    }
}

/// The postures [`design_postures`] chose.
///
/// ```
/// use nalgebra::DMatrix;
/// use isocomp::identify::PostureDesign;
/// let d = PostureDesign { indices: vec![3, 0], log_det: vec![-1.0, 2.0], information: DMatrix::identity(2, 2) };
/// assert_eq!(d.indices.len(), d.log_det.len());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PostureDesign {
    /// Row indices into the candidates, in the order chosen.
    pub indices: Vec<usize>,
    /// `log det M` of the relative-compliance information matrix after each choice (increasing).
    pub log_det: Vec<f64>,
    /// The information matrix `M = Σ Aᵀ A` of the chosen postures (n × n), in relative compliances
    /// `c_j / c_j⁰` with the nominal `k⁰ = 1`: its inverse times the noise variance is the covariance.
    pub information: DMatrix<f64>,
}

/// Choose `count` of the candidate postures (rows of `candidates`, `N × n`) for a joint-stiffness
/// calibration, greedily maximising the determinant of the information matrix of the regression
/// `δx = Σ_j c_j J_j (J_jᵀ w)` (D-optimality: the smallest volume of the confidence ellipsoid of `c`).
///
/// The design does not depend on the unknown stiffnesses: scaling the compliances scales `det M` by a
/// constant. Each step adds the candidate with the largest `log det(M + M_q + δ I)` (`δ` a tiny ridge, so
/// the first choices are ranked even while `M` is singular). The greedy choice is within a factor `1 − 1/e`
/// of the best subset for this submodular objective (`log det` is submodular in the chosen set).
///
/// # Errors
/// [`IdentifyError::DimensionMismatch`] for candidates that do not have one column per joint,
/// [`IdentifyError::NonFinite`] for NaN/inf, [`IdentifyError::InvalidParameter`] for `count` of 0 or more
/// than the candidates, no loads, or a negative `angular_weight`.
///
/// ```
/// use nalgebra::DMatrix;
/// use isocomp::identify::{design_postures, DesignOptions};
/// use screw_core::SerialChain;
/// let arm = SerialChain::from_dh(&[0.0, 0.0], &[1.0, 0.8], &[0.0, 0.0]).unwrap();
/// // Candidates: the elbow from nearly straight to bent.
/// let cands = DMatrix::from_fn(20, 2, |i, j| if j == 1 { 0.05 + 0.15 * i as f64 } else { 0.0 });
/// let design = design_postures(&arm, &cands, 3, &DesignOptions::default()).unwrap();
/// assert_eq!(design.indices.len(), 3);
/// assert!(design.log_det.windows(2).all(|w| w[1] >= w[0]));
/// ```
pub fn design_postures(
    chain: &SerialChain,
    candidates: &DMatrix<f64>,
    count: usize,
    options: &DesignOptions,
) -> Result<PostureDesign, IdentifyError> {
    let n = chain.dof();
    if candidates.ncols() != n {
        return Err(IdentifyError::DimensionMismatch {
            what: "candidate columns",
            expected: n,
            found: candidates.ncols(),
        });
    }
    if !candidates.iter().all(|x| x.is_finite()) {
        return Err(IdentifyError::NonFinite { what: "candidates" });
    }
    if count == 0 || count > candidates.nrows() {
        return Err(IdentifyError::InvalidParameter {
            what: "count",
            reason: "must be between 1 and the number of candidates",
        });
    }
    if options.loads.is_empty() {
        return Err(IdentifyError::InvalidParameter {
            what: "loads",
            reason: "at least one load is needed",
        });
    }
    if !options
        .loads
        .iter()
        .flat_map(|l| l.iter())
        .chain(options.tool_point.coords.iter())
        .all(|x| x.is_finite())
    {
        return Err(IdentifyError::NonFinite {
            what: "loads or tool_point",
        });
    }
    if !(options.angular_weight.is_finite() && options.angular_weight >= 0.0) {
        return Err(IdentifyError::InvalidParameter {
            what: "angular_weight",
            reason: "must be finite and ≥ 0",
        });
    }
    if let Some(k) = &options.nominal_k {
        if k.len() != n {
            return Err(IdentifyError::DimensionMismatch {
                what: "nominal_k",
                expected: n,
                found: k.len(),
            });
        }
        if !k.iter().all(|x| x.is_finite() && *x > 0.0) {
            return Err(IdentifyError::InvalidParameter {
                what: "nominal_k",
                reason: "must be finite and > 0",
            });
        }
    }
    // The regressors A (6 × n, columns J_j (J_jᵀ w)) of every candidate and load.
    let mut blocks = Vec::with_capacity(candidates.nrows());
    let mut j = Matrix6xX::zeros(n);
    let mut posture = vec![0.0; n];
    for i in 0..candidates.nrows() {
        for (c, p) in posture.iter_mut().enumerate() {
            *p = candidates[(i, c)];
        }
        chain.jacobian_into(&posture, &options.tool_point, &mut j)?;
        let mut per_load = Vec::with_capacity(options.loads.len());
        for load in &options.loads {
            let mut a = DMatrix::zeros(6, n);
            for (c, col) in j.column_iter().enumerate() {
                let tau = col.dot(load);
                for r in 0..6 {
                    a[(r, c)] = col[r] * tau;
                }
            }
            per_load.push(a);
        }
        blocks.push(per_load);
    }
    // Row weights: as the fit weighs them (predicted RMS deflection per kind) or by `angular_weight`.
    let (w_lin, w_ang) = match &options.nominal_k {
        Some(k) => {
            let c = nalgebra::DVector::from_iterator(n, k.iter().map(|x| 1.0 / x));
            let (mut sl, mut sa, mut count) = (0.0, 0.0, 0.0);
            for a in blocks.iter().flatten() {
                let d = a * &c;
                sl += d.rows(0, 3).norm_squared();
                sa += d.rows(3, 3).norm_squared();
                count += 1.0;
            }
            let inv = |s: f64| if s > 0.0 { (count / s).sqrt() } else { 0.0 };
            (inv(sl), inv(sa))
        }
        None => (1.0, options.angular_weight),
    };
    let infos: Vec<DMatrix<f64>> = blocks
        .iter()
        .map(|per_load| {
            let mut info = DMatrix::zeros(n, n);
            for a in per_load {
                let mut weighted = a.clone();
                for r in 0..6 {
                    let wgt = if r < 3 { w_lin } else { w_ang };
                    weighted.row_mut(r).scale_mut(wgt);
                }
                info += weighted.tr_mul(&weighted);
            }
            info
        })
        .collect();
    let scale = infos
        .iter()
        .map(|m| m.trace())
        .fold(0.0f64, f64::max)
        .max(f64::MIN_POSITIVE);
    let ridge = DMatrix::identity(n, n) * (1e-9 * scale / n as f64);
    let log_det = |m: &DMatrix<f64>| -> f64 {
        match (m + &ridge).cholesky() {
            Some(ch) => 2.0 * ch.l().diagonal().iter().map(|x| x.ln()).sum::<f64>(),
            None => f64::NEG_INFINITY,
        }
    };
    let mut chosen = vec![false; candidates.nrows()];
    let mut total = DMatrix::zeros(n, n);
    let mut indices = Vec::with_capacity(count);
    let mut log_dets = Vec::with_capacity(count);
    for _ in 0..count {
        let mut best: Option<(usize, f64)> = None;
        for (i, info) in infos.iter().enumerate() {
            if chosen[i] {
                continue;
            }
            let v = log_det(&(&total + info));
            if best.is_none_or(|(_, b)| v > b) {
                best = Some((i, v));
            }
        }
        let Some((i, v)) = best else { break };
        chosen[i] = true;
        total += &infos[i];
        indices.push(i);
        log_dets.push(v);
    }
    Ok(PostureDesign {
        indices,
        log_det: log_dets,
        information: total,
    })
}
