//! Passive variable stiffness: compliance schedules interpolated on the SPD manifold, and an energy tank that
//! pays for the energy a stiffness change injects (Ferraguti, Secchi, Fantuzzi 2013, "A tank-based approach to
//! impedance control with variable stiffness").
//!
//! Changing the stiffness while the spring is stretched changes its stored energy `V = U − min U` without any
//! work being done on it: stiffening injects energy, and a controller that does it freely is not passive (the
//! bumps users see when gains change online). The tank holds energy `T ∈ [T_min, T_max]`:
//!
//! ```text
//! request ΔV > 0:  granted iff T − ΔV ≥ T_min, then T ← T − ΔV   (else the change waits)
//! request ΔV ≤ 0:  T ← min(T − ΔV, T_max)                        (the excess is dissipated)
//! dissipation P_d dt ≥ 0 from the damper:  T ← min(T + P_d dt, T_max)
//! ```
//!
//! so `T ≥ T_min ≥ 0` always, and with no external work the total `V + T` (plus the kinetic energy, which the
//! damper only removes) never increases.

use super::spd::{spd_interpolate, SpdInterpolation};
use super::{ImpedanceError, SpatialCompliance};
use nalgebra::{Isometry3, Matrix3, Rotation3, SymmetricEigen, Vector3};

/// An energy tank bounding the energy injected by stiffness changes (see the module docs).
///
/// ```
/// use isocomp::impedance::EnergyTank;
/// let mut tank = EnergyTank::new(1.0, 0.1, 2.0)?;
/// assert!(tank.request(0.5));          // stiffen: 0.5 J taken from the tank
/// assert!(!tank.request(0.5));         // only 0.4 J above T_min left: refused
/// assert!((tank.energy() - 0.5).abs() < 1e-12);
/// tank.dissipated(10.0);               // the damper refills it, up to T_max
/// assert_eq!(tank.energy(), 2.0);
/// # Ok::<(), isocomp::impedance::ImpedanceError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnergyTank {
    energy: f64,
    min: f64,
    max: f64,
}

impl EnergyTank {
    /// A tank holding `energy` J, bounded to `[min, max]` (`0 ≤ min ≤ energy ≤ max`).
    ///
    /// # Errors
    /// [`ImpedanceError::NonFinite`]; [`ImpedanceError::Negative`] for `min < 0`;
    /// [`ImpedanceError::OutOfRange`] unless `min ≤ energy ≤ max`.
    pub fn new(energy: f64, min: f64, max: f64) -> Result<Self, ImpedanceError> {
        for (what, v) in [("tank energy", energy), ("T_min", min), ("T_max", max)] {
            if !v.is_finite() {
                return Err(ImpedanceError::NonFinite { what });
            }
        }
        if min < 0.0 {
            return Err(ImpedanceError::Negative {
                what: "T_min",
                index: 0,
                value: min,
            });
        }
        if !(min <= energy && energy <= max) {
            return Err(ImpedanceError::OutOfRange {
                what: "tank energy",
                value: energy,
                min,
                max,
            });
        }
        Ok(Self { energy, min, max })
    }

    /// The energy in the tank, J.
    pub fn energy(&self) -> f64 {
        self.energy
    }

    /// `T_min`.
    pub fn min(&self) -> f64 {
        self.min
    }

    /// `T_max`.
    pub fn max(&self) -> f64 {
        self.max
    }

    /// Ask for a change of stored energy `delta` (J): `true` (and the tank pays, or absorbs `−delta` up to
    /// `T_max`) when it can be granted, `false` (tank unchanged) otherwise. A non-finite request is refused.
    pub fn request(&mut self, delta: f64) -> bool {
        if !delta.is_finite() {
            return false;
        }
        if delta > 0.0 {
            if self.energy - delta < self.min {
                return false;
            }
            self.energy -= delta;
        } else {
            self.energy = (self.energy - delta).min(self.max);
        }
        true
    }

    /// Refill with energy `dissipated` (J, `≥ 0`; negative or non-finite values are ignored) taken out by
    /// the damper, up to `T_max`.
    pub fn dissipated(&mut self, dissipated: f64) {
        if dissipated.is_finite() && dissipated > 0.0 {
            self.energy = (self.energy + dissipated).min(self.max);
        }
    }
}

impl SpatialCompliance {
    /// The stored energy `V = U − min U = U + λ1 + λ2 + λ3 ≥ 0` (eq. 18; zero at `H_r = H_v`): what a
    /// stiffness change at fixed poses adds or removes.
    ///
    /// # Errors
    /// As [`SpatialCompliance::potential`].
    ///
    /// ```
    /// use nalgebra::{Isometry3, Rotation3, Vector3};
    /// use isocomp::impedance::SpatialCompliance;
    /// let c = SpatialCompliance::new(Rotation3::identity(), Vector3::repeat(100.0), Vector3::new(3.0, 2.0, 1.0))?;
    /// let h = Isometry3::translation(0.1, 0.0, 0.0);
    /// assert!((c.stored_energy(&h, &Isometry3::identity())? - 0.5).abs() < 1e-12); // ½ · 100 · 0.1²
    /// # Ok::<(), isocomp::impedance::ImpedanceError>(())
    /// ```
    pub fn stored_energy(
        &self,
        h_r: &Isometry3<f64>,
        h_v: &Isometry3<f64>,
    ) -> Result<f64, ImpedanceError> {
        Ok((self.potential(h_r, h_v)? + self.co_stiffnesses().sum()).max(0.0))
    }

    /// The compliance a fraction `s` of the way from `self` to `other`: `K_t` along the SPD path `method`
    /// (principal directions and stiffnesses from its eigen-decomposition), the effective rotational
    /// stiffnesses `λ2+λ3, …` geometrically (the log-Euclidean path of the diagonal rotational block); `s = 0`
    /// and `s = 1` give back the end points.
    ///
    /// # Errors
    /// [`ImpedanceError::OutOfRange`] / [`ImpedanceError::NonFinite`] for `s`; as
    /// [`SpatialCompliance::co_stiffnesses_for`] when the interpolated rotational stiffnesses admit no
    /// co-stiffnesses.
    ///
    /// ```
    /// use nalgebra::{Rotation3, Vector3};
    /// use isocomp::impedance::{SpatialCompliance, SpdInterpolation};
    /// let soft = SpatialCompliance::new(Rotation3::identity(), Vector3::repeat(100.0), Vector3::new(3.0, 2.0, 1.0))?;
    /// let stiff = SpatialCompliance::new(Rotation3::identity(), Vector3::repeat(400.0), Vector3::new(12.0, 8.0, 4.0))?;
    /// let mid = soft.interpolate(&stiff, 0.5, SpdInterpolation::AffineInvariant)?;
    /// assert!((mid.translational_stiffness()[(0, 0)] - 200.0).abs() < 1e-9);
    /// assert!((mid.effective_rotational_stiffnesses() - Vector3::new(6.0, 8.0, 10.0)).norm() < 1e-9);
    /// # Ok::<(), isocomp::impedance::ImpedanceError>(())
    /// ```
    pub fn interpolate(
        &self,
        other: &SpatialCompliance,
        s: f64,
        method: SpdInterpolation,
    ) -> Result<SpatialCompliance, ImpedanceError> {
        let k_t = spd_interpolate(
            self.translational_stiffness(),
            other.translational_stiffness(),
            s,
            method,
        )?;
        let eig = SymmetricEigen::new(k_t);
        let mut r: Matrix3<f64> = eig.eigenvectors;
        if r.determinant() < 0.0 {
            r.column_mut(2).neg_mut();
        }
        let r_t = Rotation3::from_matrix_unchecked(r);
        let (a, b) = (
            self.effective_rotational_stiffnesses(),
            other.effective_rotational_stiffnesses(),
        );
        let k_r = Vector3::from_fn(|i, _| a[i].powf(1.0 - s) * b[i].powf(s));
        let lambda = SpatialCompliance::co_stiffnesses_for(&k_r)?;
        SpatialCompliance::new(r_t, eig.eigenvalues, lambda)
    }
}
