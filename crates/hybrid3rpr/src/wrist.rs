//! The 3-RPR spring wrist: geometry, inverse kinematics, leg lines, spring wrench and rigidity (Module 5 §5.3).
//!
//! ```text
//! legs         C_i = X·c_i,  l_i = |C_i − B_i|,  θ_i = atan2(C_i − B_i)
//! lines        ŝ_i  = [cos θ_i, sin θ_i, OB_i sin(θ_i − α_i)]      (leg line, base → platform)
//!              ŝ_iB = [−sin θ_i, cos θ_i, OB_i cos(θ_i − α_i)]     (⊥ leg through B_i, appendix D)
//!              ŝ_iC = the line ⊥ leg through C_i
//! wrench       ŵ = Σ k_i (l_i − l_0i) ŝ_i                           (eq. 5.6)
//! rigidity     K = j k jᵀ + B k(1−ρ) Cᵀ,  ρ_i = l_0i / l_i           (eq. 5.7–5.8),  δŵ = K δD
//! ```
//! `ŵ` is the wrench that must act on the platform (from outside: the environment, through the workpiece) to
//! hold it against the springs; `δD` is the platform's displacement relative to the base, referred to the
//! origin of the frame the points are expressed in. The formulas are coordinate-free: evaluating them on points
//! expressed in another frame gives `K'' = Eᵀ K E` (§5.4).

use crate::linalg::cond1;
use crate::{HybridError, PlanarPose, SINGULAR_COND};
use nalgebra::{Matrix3, Vector2, Vector3};
use screw_core::planar::PlanarWrench;

/// A planar 3-RPR wrist whose prismatic joints are linear springs (Module 5 Fig. 5.7).
///
/// Base pivots `B_i` are given in the wrist-base frame, platform pivots `c_i` in the platform frame; a platform
/// pose `X = (x, y, φ)` places `C_i = X·c_i` in the wrist-base frame.
///
/// ```
/// use hybrid3rpr::{PlanarPose, Wrist3RPR};
/// use nalgebra::Vector2;
/// let wrist = Wrist3RPR::example();
/// let pose = PlanarPose::new(0.01, -0.12, 0.05);
/// let k = wrist.rigidity(&pose).unwrap();
/// let w = wrist.wrench(&pose).unwrap();
/// assert!(k.iter().all(|v| v.is_finite()) && w.iter().all(|v| v.is_finite()));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Wrist3RPR {
    base: [Vector2<f64>; 3],
    platform: [Vector2<f64>; 3],
    k: Vector3<f64>,
    l0: Vector3<f64>,
    scale: f64,
}

/// The legs of the wrist at one pose: pivots, lengths and unit directions, all in one frame.
///
/// ```
/// use hybrid3rpr::{PlanarPose, Wrist3RPR};
/// let wrist = Wrist3RPR::example();
/// let legs = wrist.inverse_kinematics(&PlanarPose::new(0.0, -0.12, 0.0)).unwrap();
/// assert!(legs.lengths.iter().all(|&l| l > 0.0));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Legs {
    /// Base pivots `B_i`.
    pub base: [Vector2<f64>; 3],
    /// Platform pivots `C_i` (same frame as `base`).
    pub platform: [Vector2<f64>; 3],
    /// Leg lengths `l_i = |C_i − B_i|`.
    pub lengths: Vector3<f64>,
    /// Unit leg directions `u_i = (C_i − B_i)/l_i = [cos θ_i, sin θ_i]` (kept instead of the angles so that the
    /// lines need no trigonometry).
    pub directions: [Vector2<f64>; 3],
}

/// The three matrices of lines of Module 5 §5.3, as columns: `j = [ŝ_i]`, `B = [ŝ_iB]`, `C = [ŝ_iC]`.
///
/// `δl = jᵀ δD` and `[l_i δθ_i] = Cᵀ δD` (appendix B).
///
/// ```
/// use hybrid3rpr::{PlanarPose, Wrist3RPR};
/// let lines = Wrist3RPR::example().inverse_kinematics(&PlanarPose::new(0.0, -0.12, 0.0)).unwrap().lines();
/// // ŝ_iB and ŝ_iC are both ⊥ to the leg: their force parts agree.
/// assert!((lines.b.fixed_rows::<2>(0) - lines.c.fixed_rows::<2>(0)).norm() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegLines {
    /// `j = [ŝ_1 ŝ_2 ŝ_3]`: the leg lines.
    pub j: Matrix3<f64>,
    /// `B = [ŝ_1B ŝ_2B ŝ_3B]`: lines ⊥ the legs through `B_i`.
    pub b: Matrix3<f64>,
    /// `C = [ŝ_1C ŝ_2C ŝ_3C]`: lines ⊥ the legs through `C_i`.
    pub c: Matrix3<f64>,
}

impl Legs {
    /// Leg angles `θ_i = atan2(u_i)` of `C_i − B_i` from the x axis.
    ///
    /// ```
    /// use hybrid3rpr::{PlanarPose, Wrist3RPR};
    /// let legs = Wrist3RPR::example().inverse_kinematics(&PlanarPose::new(0.0, -0.12, 0.0)).unwrap();
    /// let th = legs.angles();
    /// assert!((th[0].cos() - legs.directions[0].x).abs() < 1e-15);
    /// ```
    pub fn angles(&self) -> Vector3<f64> {
        Vector3::from_fn(|i, _| self.directions[i].y.atan2(self.directions[i].x))
    }

    /// The leg lines `j`, `B`, `C` (moments about the origin of the frame of the pivots):
    /// `ŝ_i = [u_i; B_i × u_i]`, `ŝ_iB = [u_i⊥; B_i · u_i]`, `ŝ_iC = [u_i⊥; C_i · u_i]` with `u_i⊥ = [−s, c]`,
    /// i.e. appendix D's `[cos θ, sin θ, OB sin(θ − α)]` and `[−sin θ, cos θ, OB cos(θ − α)]`.
    ///
    /// ```
    /// use hybrid3rpr::{PlanarPose, Wrist3RPR};
    /// let legs = Wrist3RPR::example().inverse_kinematics(&PlanarPose::new(0.0, -0.12, 0.1)).unwrap();
    /// let l = legs.lines();
    /// // ŝ_i through B_i and through C_i is the same line (screw_core::planar::line through C_i).
    /// let s_c = screw_core::planar::line(&legs.platform[0], legs.angles()[0]);
    /// assert!((l.j.column(0) - s_c).norm() < 1e-14);
    /// let perp = legs.angles()[0] + std::f64::consts::FRAC_PI_2;
    /// assert!((l.b.column(0) - screw_core::planar::line(&legs.base[0], perp)).norm() < 1e-14);
    /// ```
    pub fn lines(&self) -> LegLines {
        let mut j = Matrix3::zeros();
        let mut b = Matrix3::zeros();
        let mut c = Matrix3::zeros();
        for i in 0..3 {
            let u = self.directions[i];
            let (bp, cp) = (self.base[i], self.platform[i]);
            j.set_column(i, &Vector3::new(u.x, u.y, bp.x * u.y - bp.y * u.x));
            b.set_column(i, &Vector3::new(-u.y, u.x, bp.dot(&u)));
            c.set_column(i, &Vector3::new(-u.y, u.x, cp.dot(&u)));
        }
        LegLines { j, b, c }
    }
}

/// `m`, or [`HybridError::NonFinite`] when finite poses far away overflowed the spring forces `k (l − l₀)`.
fn finite<R: nalgebra::Dim, C: nalgebra::Dim, S: nalgebra::RawStorage<f64, R, C>>(
    m: nalgebra::Matrix<f64, R, C, S>,
    what: &'static str,
) -> Result<nalgebra::Matrix<f64, R, C, S>, HybridError> {
    if m.iter().all(|x| x.is_finite()) {
        Ok(m)
    } else {
        Err(HybridError::NonFinite { what })
    }
}

impl Wrist3RPR {
    /// A wrist from its base pivots `B_i` (wrist-base frame), platform pivots `c_i` (platform frame), spring
    /// constants `k_i > 0` and rest lengths `l_0i ≥ 0`.
    ///
    /// # Errors
    /// [`HybridError::NonFinite`] for non-finite input, [`HybridError::InvalidParameter`] for `k_i ≤ 0` or
    /// `l_0i < 0`.
    ///
    /// ```
    /// use hybrid3rpr::Wrist3RPR;
    /// use nalgebra::Vector2;
    /// let b = [Vector2::new(-0.1, 0.0), Vector2::new(0.1, 0.0), Vector2::new(0.0, 0.1)];
    /// let c = [Vector2::new(-0.05, 0.0), Vector2::new(0.05, 0.0), Vector2::new(0.0, 0.05)];
    /// let w = Wrist3RPR::new(b, c, [1000.0; 3], [0.1; 3]).unwrap();
    /// assert_eq!(w.spring_constants()[0], 1000.0);
    /// ```
    pub fn new(
        base_points: [Vector2<f64>; 3],
        platform_points: [Vector2<f64>; 3],
        k: [f64; 3],
        l0: [f64; 3],
    ) -> Result<Self, HybridError> {
        if !base_points.iter().all(|p| p.iter().all(|v| v.is_finite())) {
            return Err(HybridError::NonFinite {
                what: "base points",
            });
        }
        if !platform_points
            .iter()
            .all(|p| p.iter().all(|v| v.is_finite()))
        {
            return Err(HybridError::NonFinite {
                what: "platform points",
            });
        }
        for &ki in &k {
            if !ki.is_finite() {
                return Err(HybridError::NonFinite {
                    what: "spring constant k",
                });
            }
            if ki <= 0.0 {
                return Err(HybridError::InvalidParameter {
                    what: "spring constant k",
                    value: ki,
                });
            }
        }
        for &li in &l0 {
            if !li.is_finite() {
                return Err(HybridError::NonFinite {
                    what: "rest length l0",
                });
            }
            if li < 0.0 {
                return Err(HybridError::InvalidParameter {
                    what: "rest length l0",
                    value: li,
                });
            }
        }
        let scale = base_points
            .iter()
            .chain(platform_points.iter())
            // `hypot` neither overflows nor underflows where |p|² would (wrists in any unit).
            .map(|p| p.x.hypot(p.y))
            .fold(0.0_f64, f64::max)
            .max(f64::MIN_POSITIVE);
        Ok(Self {
            base: base_points,
            platform: platform_points,
            k: Vector3::from(k),
            l0: Vector3::from(l0),
            scale,
        })
    }

    /// The wrist used throughout the examples and the closed-loop scenario: a ring 0.12 m below the wrist-base
    /// origin (the arm's flange). Base pivots on a circle of radius 0.10 m about `(0, −0.12)` at 90°, 210°, 330°;
    /// platform pivots on a circle of radius 0.05 m about the platform origin at 150°, 270°, 30° (60° ahead of
    /// their base pivots, so the legs are tangential and resist rotation); `k = [2000, 2500, 3000]` N/m; rest
    /// lengths = leg lengths at the pose `(0, −0.12, 0)` (the platform centred in the ring), so that pose is
    /// unloaded. Rotating the platform by −60° makes the legs radial: a singular pose.
    ///
    /// ```
    /// use hybrid3rpr::{PlanarPose, Wrist3RPR};
    /// let w = Wrist3RPR::example().wrench(&PlanarPose::new(0.0, -0.12, 0.0)).unwrap();
    /// assert!(w.norm() < 1e-12);
    /// ```
    pub fn example() -> Self {
        let polar = |r: f64, deg: f64| {
            let a = deg.to_radians();
            Vector2::new(r * a.cos(), r * a.sin())
        };
        let centre = Vector2::new(0.0, -0.12);
        let base = [
            centre + polar(0.10, 90.0),
            centre + polar(0.10, 210.0),
            centre + polar(0.10, 330.0),
        ];
        let platform = [polar(0.05, 150.0), polar(0.05, 270.0), polar(0.05, 30.0)];
        let rest = PlanarPose::new(0.0, -0.12, 0.0);
        let mut l0 = [0.0; 3];
        for i in 0..3 {
            l0[i] = (rest.transform_point(&platform[i]) - base[i]).norm();
        }
        // The data above are finite, k > 0 and l0 ≥ 0, so construction cannot fail; fall back to a trivially
        // valid wrist rather than panic to keep library code panic-free.
        Self::new(base, platform, [2000.0, 2500.0, 3000.0], l0).unwrap_or_else(|_| Self {
            base,
            platform,
            k: Vector3::new(2000.0, 2500.0, 3000.0),
            l0: Vector3::from(l0),
            scale: 0.1,
        })
    }

    /// Base pivots `B_i` in the wrist-base frame.
    ///
    /// ```
    /// assert_eq!(hybrid3rpr::Wrist3RPR::example().base_points().len(), 3);
    /// ```
    pub fn base_points(&self) -> &[Vector2<f64>; 3] {
        &self.base
    }

    /// Platform pivots `c_i` in the platform frame.
    ///
    /// ```
    /// assert_eq!(hybrid3rpr::Wrist3RPR::example().platform_points().len(), 3);
    /// ```
    pub fn platform_points(&self) -> &[Vector2<f64>; 3] {
        &self.platform
    }

    /// Spring constants `k_i`.
    ///
    /// ```
    /// assert_eq!(hybrid3rpr::Wrist3RPR::example().spring_constants()[2], 3000.0);
    /// ```
    pub fn spring_constants(&self) -> &Vector3<f64> {
        &self.k
    }

    /// Rest lengths `l_0i`.
    ///
    /// ```
    /// assert!(hybrid3rpr::Wrist3RPR::example().rest_lengths()[0] > 0.0);
    /// ```
    pub fn rest_lengths(&self) -> &Vector3<f64> {
        &self.l0
    }

    /// The characteristic length `L = max(|B_i|, |c_i|)` that scales the moment row of `j` in
    /// [`Wrist3RPR::singularity`].
    ///
    /// ```
    /// let b0 = hybrid3rpr::Wrist3RPR::example().base_points()[1];
    /// assert!((hybrid3rpr::Wrist3RPR::example().scale() - b0.norm()).abs() < 1e-15);
    /// ```
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// The same wrist in units of the length `unit`: every length divided by `unit`, the spring constants
    /// (force per length) multiplied by it. Exact when `unit` is a power of two, so the kinematics of the copy
    /// is the kinematics of `self` with every length scaled, bit for bit.
    pub(crate) fn in_units_of(&self, unit: f64) -> Self {
        let inv = 1.0 / unit;
        Self {
            base: self.base.map(|p| p * inv),
            platform: self.platform.map(|p| p * inv),
            // Not used by the kinematics; saturate rather than overflow to keep the copy finite.
            k: self
                .k
                .map(|k| (k * unit).clamp(f64::MIN_POSITIVE, f64::MAX)),
            l0: self.l0 * inv,
            scale: (self.scale * inv).max(f64::MIN_POSITIVE),
        }
    }

    /// Inverse kinematics: the legs at platform pose `pose` (wrist-base frame).
    ///
    /// # Errors
    /// [`HybridError::NonFinite`] for a non-finite pose, [`HybridError::DegenerateLeg`] if some `C_i = B_i`.
    ///
    /// ```
    /// use hybrid3rpr::{PlanarPose, Wrist3RPR};
    /// let w = Wrist3RPR::example();
    /// let legs = w.inverse_kinematics(&PlanarPose::new(0.0, -0.12, 0.0)).unwrap();
    /// assert!((legs.lengths - w.rest_lengths()).norm() < 1e-15);
    /// ```
    pub fn inverse_kinematics(&self, pose: &PlanarPose) -> Result<Legs, HybridError> {
        self.legs_in(&PlanarPose::identity(), pose)
    }

    /// The legs with the wrist base at `base_pose` and the platform at `platform_pose`, both relative to a
    /// common frame (e.g. the ground); everything returned is in that frame's coordinates.
    ///
    /// # Errors
    /// As [`Wrist3RPR::inverse_kinematics`].
    ///
    /// ```
    /// use hybrid3rpr::{PlanarPose, Wrist3RPR};
    /// let w = Wrist3RPR::example();
    /// let g = PlanarPose::new(0.5, 0.3, 0.4);
    /// let rel = PlanarPose::new(0.01, -0.11, 0.02);
    /// let a = w.legs_in(&g, &g.compose(&rel)).unwrap();
    /// let b = w.inverse_kinematics(&rel).unwrap();
    /// assert!((a.lengths - b.lengths).norm() < 1e-14);
    /// ```
    pub fn legs_in(
        &self,
        base_pose: &PlanarPose,
        platform_pose: &PlanarPose,
    ) -> Result<Legs, HybridError> {
        base_pose.check_finite("base pose")?;
        platform_pose.check_finite("platform pose")?;
        let mut legs = Legs {
            base: [Vector2::zeros(); 3],
            platform: [Vector2::zeros(); 3],
            lengths: Vector3::zeros(),
            directions: [Vector2::zeros(); 3],
        };
        for i in 0..3 {
            let b = base_pose.transform_point(&self.base[i]);
            let c = platform_pose.transform_point(&self.platform[i]);
            let d = c - b;
            let l = d.norm();
            // Finite poses near f64::MAX overflow the pivot positions or |d|: refuse rather than return inf.
            if !l.is_finite() || !c.iter().chain(b.iter()).all(|v| v.is_finite()) {
                return Err(HybridError::NonFinite {
                    what: "leg lengths (overflow)",
                });
            }
            // A zero-length leg has no direction and ρ = l0/l is undefined; relative to the wrist size it is a
            // collision of pivots, a value the caller must hear about.
            if l <= 1e-12 * self.scale {
                return Err(HybridError::DegenerateLeg { leg: i });
            }
            legs.base[i] = b;
            legs.platform[i] = c;
            legs.lengths[i] = l;
            legs.directions[i] = d / l;
        }
        Ok(legs)
    }

    /// Leg forces `f_i = k_i (l_i − l_0i)` (eq. 5.5), positive when stretched.
    ///
    /// ```
    /// use hybrid3rpr::{PlanarPose, Wrist3RPR};
    /// let w = Wrist3RPR::example();
    /// let legs = w.inverse_kinematics(&PlanarPose::new(0.0, -0.12, 0.0)).unwrap();
    /// assert!(w.leg_forces(&legs).norm() < 1e-12);
    /// ```
    pub fn leg_forces(&self, legs: &Legs) -> Vector3<f64> {
        self.k.component_mul(&(legs.lengths - self.l0))
    }

    /// The wrench `ŵ = Σ k_i (l_i − l_0i) ŝ_i` (eq. 5.6) of given legs, in the legs' frame.
    ///
    /// ```
    /// use hybrid3rpr::{PlanarPose, Wrist3RPR};
    /// let w = Wrist3RPR::example();
    /// let legs = w.inverse_kinematics(&PlanarPose::new(0.0, -0.11, 0.0)).unwrap();
    /// // Pushed 1 cm towards the base the springs are compressed: holding the platform needs an upward force.
    /// assert!(w.wrench_of(&legs)[1] > 0.0);
    /// ```
    pub fn wrench_of(&self, legs: &Legs) -> PlanarWrench {
        legs.lines().j * self.leg_forces(legs)
    }

    /// The rigidity `K = j k jᵀ + B k(1−ρ) Cᵀ` (eq. 5.7–5.8) of given legs, in the legs' frame.
    ///
    /// ```
    /// use hybrid3rpr::{PlanarPose, Wrist3RPR};
    /// let w = Wrist3RPR::example();
    /// let legs = w.inverse_kinematics(&PlanarPose::new(0.0, -0.12, 0.0)).unwrap();
    /// let k = w.rigidity_of(&legs);
    /// assert!((k - k.transpose()).norm() < 1e-9 * k.norm()); // unloaded (ρ = 1): symmetric
    /// ```
    pub fn rigidity_of(&self, legs: &Legs) -> Matrix3<f64> {
        let lines = legs.lines();
        let k = Matrix3::from_diagonal(&self.k);
        let mut k_rho = Vector3::zeros();
        for i in 0..3 {
            k_rho[i] = self.k[i] * (1.0 - self.l0[i] / legs.lengths[i]);
        }
        lines.j * k * lines.j.transpose()
            + lines.b * Matrix3::from_diagonal(&k_rho) * lines.c.transpose()
    }

    /// The wrench (eq. 5.6) at platform pose `pose`, wrist-base coordinates, moment about the base origin.
    ///
    /// # Errors
    /// As [`Wrist3RPR::inverse_kinematics`].
    ///
    /// ```
    /// use hybrid3rpr::{PlanarPose, Wrist3RPR};
    /// let w = Wrist3RPR::example().wrench(&PlanarPose::new(0.0, -0.12, 0.0)).unwrap();
    /// assert!(w.norm() < 1e-12);
    /// ```
    pub fn wrench(&self, pose: &PlanarPose) -> Result<PlanarWrench, HybridError> {
        finite(
            self.wrench_of(&self.inverse_kinematics(pose)?),
            "wrench (overflow)",
        )
    }

    /// The rigidity `K` (eq. 5.8) at platform pose `pose`, wrist-base coordinates: `δŵ = K δD`.
    ///
    /// # Errors
    /// As [`Wrist3RPR::inverse_kinematics`].
    ///
    /// ```
    /// use hybrid3rpr::{PlanarPose, Wrist3RPR};
    /// let k = Wrist3RPR::example().rigidity(&PlanarPose::new(0.0, -0.10, 0.1)).unwrap();
    /// assert!((k - k.transpose()).norm() > 1.0); // preloaded: not symmetric
    /// ```
    pub fn rigidity(&self, pose: &PlanarPose) -> Result<Matrix3<f64>, HybridError> {
        finite(
            self.rigidity_of(&self.inverse_kinematics(pose)?),
            "rigidity (overflow)",
        )
    }

    /// The wrench in the coordinates of a common parent frame (see [`Wrist3RPR::legs_in`]).
    ///
    /// # Errors
    /// As [`Wrist3RPR::inverse_kinematics`].
    ///
    /// ```
    /// use hybrid3rpr::{PlanarPose, Wrist3RPR};
    /// let w = Wrist3RPR::example();
    /// let g = PlanarPose::new(0.5, 0.3, 0.4);
    /// let rel = PlanarPose::new(0.01, -0.11, 0.02);
    /// let direct = w.wrench_in(&g, &g.compose(&rel)).unwrap();
    /// let moved = g.wrench_to_parent(&w.wrench(&rel).unwrap());
    /// assert!((direct - moved).norm() < 1e-10);
    /// ```
    pub fn wrench_in(
        &self,
        base_pose: &PlanarPose,
        platform_pose: &PlanarPose,
    ) -> Result<PlanarWrench, HybridError> {
        finite(
            self.wrench_of(&self.legs_in(base_pose, platform_pose)?),
            "wrench (overflow)",
        )
    }

    /// The rigidity in the coordinates of a common parent frame (see [`Wrist3RPR::legs_in`]).
    ///
    /// # Errors
    /// As [`Wrist3RPR::inverse_kinematics`].
    ///
    /// ```
    /// use hybrid3rpr::{PlanarPose, Wrist3RPR};
    /// let w = Wrist3RPR::example();
    /// let g = PlanarPose::new(0.5, 0.3, 0.4);
    /// let rel = PlanarPose::new(0.01, -0.11, 0.02);
    /// let direct = w.rigidity_in(&g, &g.compose(&rel)).unwrap();
    /// let moved = g.stiffness_to_parent(&w.rigidity(&rel).unwrap());
    /// assert!((direct - moved).norm() < 1e-9 * direct.norm());
    /// ```
    pub fn rigidity_in(
        &self,
        base_pose: &PlanarPose,
        platform_pose: &PlanarPose,
    ) -> Result<Matrix3<f64>, HybridError> {
        finite(
            self.rigidity_of(&self.legs_in(base_pose, platform_pose)?),
            "rigidity (overflow)",
        )
    }

    /// The singularity measure of a pose: the 1-norm condition number of `diag(1, 1, 1/L) j` (`L` =
    /// [`Wrist3RPR::scale`], which makes the moment row dimensionless). `f64::INFINITY` for an exactly singular
    /// `j` (the three leg lines concurrent or parallel) or a degenerate leg.
    ///
    /// ```
    /// use hybrid3rpr::{PlanarPose, Wrist3RPR};
    /// let w = Wrist3RPR::example();
    /// assert!(w.singularity(&PlanarPose::new(0.0, -0.12, 0.0)) < 100.0);
    /// ```
    pub fn singularity(&self, pose: &PlanarPose) -> f64 {
        match self.inverse_kinematics(pose) {
            Ok(legs) => self.singularity_of(&legs),
            Err(_) => f64::INFINITY,
        }
    }

    /// [`Wrist3RPR::singularity`] of given legs (moments about the origin of their frame).
    ///
    /// ```
    /// use hybrid3rpr::{PlanarPose, Wrist3RPR};
    /// let w = Wrist3RPR::example();
    /// let legs = w.inverse_kinematics(&PlanarPose::new(0.0, -0.12, 0.0)).unwrap();
    /// assert!(w.singularity_of(&legs).is_finite());
    /// ```
    pub fn singularity_of(&self, legs: &Legs) -> f64 {
        let mut j = legs.lines().j;
        let inv_l = 1.0 / self.scale;
        for c in 0..3 {
            j[(2, c)] *= inv_l;
        }
        cond1(&j)
    }

    /// `Ok(cond)` if the pose is regular, else [`HybridError::Singular`] with `what = "leg-line matrix j"`:
    /// singular means [`Wrist3RPR::singularity`] `>` [`SINGULAR_COND`].
    ///
    /// # Errors
    /// [`HybridError::Singular`], or the errors of [`Wrist3RPR::inverse_kinematics`].
    ///
    /// ```
    /// use hybrid3rpr::{HybridError, PlanarPose, Wrist3RPR};
    /// use nalgebra::Vector2;
    /// // All three legs through the platform origin: concurrent lines, a singular pose.
    /// let b = [Vector2::new(-0.1, 0.0), Vector2::new(0.1, 0.0), Vector2::new(0.0, 0.1)];
    /// let w = Wrist3RPR::new(b, [Vector2::zeros(); 3], [1.0; 3], [0.1; 3]).unwrap();
    /// let err = w.check_regular(&PlanarPose::new(0.0, -0.1, 0.0)).unwrap_err();
    /// assert!(matches!(err, HybridError::Singular { what: "leg-line matrix j", .. }));
    /// ```
    pub fn check_regular(&self, pose: &PlanarPose) -> Result<f64, HybridError> {
        let legs = self.inverse_kinematics(pose)?;
        let cond = self.singularity_of(&legs);
        if cond > SINGULAR_COND {
            Err(HybridError::Singular {
                what: "leg-line matrix j",
                cond,
            })
        } else {
            Ok(cond)
        }
    }
}
