//! The contact charts: the workpiece's pose as coordinates `q` on the contact manifold of each contact kind.

use crate::{ContactModel, HybridError, PlanarPose};
use nalgebra::{Vector2, Vector3};
use screw_core::planar::PlanarWrench;

/// The contact between workpiece and ground in the simulated world.
///
/// ```
/// assert_eq!(hybrid3rpr::closed_loop::ContactKind::FrictionlessPoint.dim_t(), 2);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactKind {
    /// A workpiece vertex slides without friction on the ground line (chart `q = (s, φ)`: arc length of the
    /// contact point along the ground, workpiece angle).
    FrictionlessPoint,
    /// The vertex is pinned where it touches (no slip; chart `q = (φ)`).
    PointWithFriction,
    /// A flat face slides on the ground line (chart `q = (s)`, the angle is fixed).
    FrictionlessPlanar,
    /// The workpiece is anchored (§5.5.1): no motion, every wrench controllable (chart `q = ()`).
    Anchored,
}

impl ContactKind {
    /// `dim T` of the kind.
    ///
    /// ```
    /// assert_eq!(hybrid3rpr::closed_loop::ContactKind::Anchored.dim_t(), 0);
    /// ```
    pub fn dim_t(&self) -> usize {
        match self {
            ContactKind::FrictionlessPoint => 2,
            ContactKind::PointWithFriction | ContactKind::FrictionlessPlanar => 1,
            ContactKind::Anchored => 0,
        }
    }

    /// All kinds, in Table 1 order then the anchored case.
    ///
    /// ```
    /// assert_eq!(hybrid3rpr::closed_loop::ContactKind::ALL.len(), 4);
    /// ```
    pub const ALL: [ContactKind; 4] = [
        ContactKind::FrictionlessPoint,
        ContactKind::PointWithFriction,
        ContactKind::FrictionlessPlanar,
        ContactKind::Anchored,
    ];

    /// The name users write: `"frictionless-point"`, `"point-with-friction"`, `"frictionless-planar"`,
    /// `"anchored"`.
    ///
    /// ```
    /// use hybrid3rpr::closed_loop::ContactKind;
    /// assert_eq!(ContactKind::PointWithFriction.name(), "point-with-friction");
    /// assert_eq!("Frictionless_Point".parse(), Ok(ContactKind::FrictionlessPoint));
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            ContactKind::FrictionlessPoint => "frictionless-point",
            ContactKind::PointWithFriction => "point-with-friction",
            ContactKind::FrictionlessPlanar => "frictionless-planar",
            ContactKind::Anchored => "anchored",
        }
    }
}

impl std::fmt::Display for ContactKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for ContactKind {
    type Err = screw_core::names::UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        const NAMES: [&str; 4] = [
            "frictionless-point",
            "point-with-friction",
            "frictionless-planar",
            "anchored",
        ];
        let table = ContactKind::ALL.map(|k| (k.name(), k));
        screw_core::names::parse_name("contact", s, &table, &NAMES)
    }
}

/// The contact geometry: a ground line through `surface_point` with direction `tangent_angle` (normal, into the
/// workpiece side, at `tangent_angle + 90°`), the contact point `tip` on the workpiece (platform frame), and the
/// quantities the chart keeps fixed (pin point, face angle, anchored pose) taken from the initial pose.
///
/// ```
/// use hybrid3rpr::closed_loop::{ContactChart, ContactKind};
/// use hybrid3rpr::PlanarPose;
/// use nalgebra::{Vector2, Vector3};
/// let chart = ContactChart::new(ContactKind::FrictionlessPoint, Vector2::zeros(), 0.0,
///     Vector2::new(0.0, -0.08), &PlanarPose::new(0.5, 0.08, 0.0)).unwrap();
/// let q = chart.coordinates(&PlanarPose::new(0.5, 0.08, 0.0));
/// assert!((q[0] - 0.5).abs() < 1e-15 && q[1] == 0.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactChart {
    pub(super) kind: ContactKind,
    pub(super) surface_point: Vector2<f64>,
    pub(super) tangent_angle: f64,
    pub(super) tip: Vector2<f64>,
    /// Pin arc length (point with friction), face angle (planar), or the whole pose (anchored).
    pub(super) fixed: PlanarPose,
}

impl ContactChart {
    /// A chart; `initial` (the workpiece pose) is projected onto the contact manifold: its tip is moved onto the
    /// ground line along the normal.
    ///
    /// # Errors
    /// [`HybridError::NonFinite`].
    ///
    /// ```
    /// use hybrid3rpr::closed_loop::{ContactChart, ContactKind};
    /// use hybrid3rpr::PlanarPose;
    /// use nalgebra::Vector2;
    /// let chart = ContactChart::new(ContactKind::FrictionlessPlanar, Vector2::zeros(), 0.0,
    ///     Vector2::new(0.0, -0.08), &PlanarPose::new(0.5, 0.1, 0.0)).unwrap();
    /// // The tip lands on y = 0.
    /// let x = chart.pose(&nalgebra::Vector3::new(0.5, 0.0, 0.0));
    /// assert!((x.transform_point(&Vector2::new(0.0, -0.08)).y).abs() < 1e-15);
    /// ```
    pub fn new(
        kind: ContactKind,
        surface_point: Vector2<f64>,
        tangent_angle: f64,
        tip: Vector2<f64>,
        initial: &PlanarPose,
    ) -> Result<Self, HybridError> {
        initial.check_finite("initial workpiece pose")?;
        if !surface_point
            .iter()
            .chain(tip.iter())
            .chain(std::iter::once(&tangent_angle))
            .all(|v| v.is_finite())
        {
            return Err(HybridError::NonFinite {
                what: "contact geometry",
            });
        }
        let mut chart = Self {
            kind,
            surface_point,
            tangent_angle,
            tip,
            fixed: *initial,
        };
        let s = (initial.transform_point(&tip) - surface_point).dot(&chart.tangent());
        chart.fixed = PlanarPose::new(s, 0.0, initial.phi);
        if kind == ContactKind::Anchored {
            chart.fixed = chart.pose_from(s, initial.phi);
        }
        Ok(chart)
    }

    /// The contact kind.
    ///
    /// ```
    /// use hybrid3rpr::closed_loop::{ContactChart, ContactKind};
    /// let c = ContactChart::new(ContactKind::Anchored, Default::default(), 0.0, Default::default(),
    ///     &hybrid3rpr::PlanarPose::identity()).unwrap();
    /// assert_eq!(c.kind(), ContactKind::Anchored);
    /// ```
    pub fn kind(&self) -> ContactKind {
        self.kind
    }

    fn tangent(&self) -> Vector2<f64> {
        Vector2::new(self.tangent_angle.cos(), self.tangent_angle.sin())
    }

    fn normal(&self) -> Vector2<f64> {
        Vector2::new(-self.tangent_angle.sin(), self.tangent_angle.cos())
    }

    fn pose_from(&self, s: f64, phi: f64) -> PlanarPose {
        let p = self.surface_point + s * self.tangent();
        let o = p - PlanarPose::new(0.0, 0.0, phi).rotation() * self.tip;
        PlanarPose::new(o.x, o.y, phi)
    }

    /// The workpiece pose at chart coordinates `q` (first `dim T` entries used).
    ///
    /// ```
    /// use hybrid3rpr::closed_loop::{ContactChart, ContactKind};
    /// use hybrid3rpr::PlanarPose;
    /// use nalgebra::{Vector2, Vector3};
    /// let init = PlanarPose::new(0.5, 0.08, 0.1);
    /// let chart = ContactChart::new(ContactKind::PointWithFriction, Vector2::zeros(), 0.0, Vector2::new(0.0, -0.08), &init).unwrap();
    /// let q = chart.coordinates(&init);
    /// assert!(chart.pose(&q).distance(&chart.pose(&q), 1.0) == 0.0 && (q[0] - 0.1).abs() < 1e-15);
    /// ```
    pub fn pose(&self, q: &Vector3<f64>) -> PlanarPose {
        match self.kind {
            ContactKind::FrictionlessPoint => self.pose_from(q[0], q[1]),
            ContactKind::PointWithFriction => self.pose_from(self.fixed.x, q[0]),
            ContactKind::FrictionlessPlanar => self.pose_from(q[0], self.fixed.phi),
            ContactKind::Anchored => self.fixed,
        }
    }

    /// Chart coordinates of a workpiece pose (the camera reading): arc length of the contact point along the
    /// ground and/or the angle, as the kind uses them; unused entries zero.
    ///
    /// ```
    /// use hybrid3rpr::closed_loop::{ContactChart, ContactKind};
    /// use hybrid3rpr::PlanarPose;
    /// use nalgebra::{Vector2, Vector3};
    /// let chart = ContactChart::new(ContactKind::FrictionlessPoint, Vector2::zeros(), 0.0,
    ///     Vector2::new(0.0, -0.08), &PlanarPose::new(0.5, 0.08, 0.0)).unwrap();
    /// let q = Vector3::new(0.3, 0.2, 0.0);
    /// assert!((chart.coordinates(&chart.pose(&q)) - q).norm() < 1e-15);
    /// ```
    pub fn coordinates(&self, pose: &PlanarPose) -> Vector3<f64> {
        let s = (pose.transform_point(&self.tip) - self.surface_point).dot(&self.tangent());
        match self.kind {
            ContactKind::FrictionlessPoint => Vector3::new(s, pose.phi, 0.0),
            ContactKind::PointWithFriction => Vector3::new(pose.phi, 0.0, 0.0),
            ContactKind::FrictionlessPlanar => Vector3::new(s, 0.0, 0.0),
            ContactKind::Anchored => Vector3::zeros(),
        }
    }

    /// The contact model (ground coordinates) at `q`, placed at the current contact point with the ground's
    /// tangent: Table 1 for the three contacts; for the anchored workpiece `W = ℝ³` in the same contact frame
    /// (forces along tangent and normal, moment about the contact point). Its `T` columns are exactly
    /// `∂X/∂q_j` as twists, so `T(q)ᵀ ŵ_G` is the gradient of the spring energy on the manifold.
    ///
    /// ```
    /// use hybrid3rpr::closed_loop::{ContactChart, ContactKind};
    /// use hybrid3rpr::PlanarPose;
    /// use nalgebra::{Vector2, Vector3};
    /// let chart = ContactChart::new(ContactKind::FrictionlessPoint, Vector2::zeros(), 0.0,
    ///     Vector2::new(0.0, -0.08), &PlanarPose::new(0.5, 0.08, 0.0)).unwrap();
    /// let m = chart.model(&Vector3::new(0.5, 0.0, 0.0));
    /// assert!((m.twist(1) - Vector3::new(0.0, -0.5, 1.0)).norm() < 1e-15); // rotation about the tip (0.5, 0)
    /// ```
    pub fn model(&self, q: &Vector3<f64>) -> ContactModel {
        let p = self.pose(q).transform_point(&self.tip);
        match self.kind {
            ContactKind::FrictionlessPoint => {
                ContactModel::frictionless_point(&p, self.tangent_angle)
            }
            ContactKind::PointWithFriction => {
                ContactModel::point_with_friction(&p, self.tangent_angle)
            }
            ContactKind::FrictionlessPlanar => {
                ContactModel::frictionless_planar(&p, self.tangent_angle)
            }
            ContactKind::Anchored => {
                ContactModel::anchored().to_parent(&PlanarPose::new(p.x, p.y, self.tangent_angle))
            }
        }
    }

    /// The normal reaction `n̂ · f` of a ground-on-workpiece wrench (positive: the ground pushes).
    ///
    /// ```
    /// use hybrid3rpr::closed_loop::{ContactChart, ContactKind};
    /// let c = ContactChart::new(ContactKind::FrictionlessPoint, Default::default(), 0.0, Default::default(),
    ///     &hybrid3rpr::PlanarPose::identity()).unwrap();
    /// assert_eq!(c.normal_force(&nalgebra::Vector3::new(1.0, 5.0, 0.0)), 5.0);
    /// ```
    pub fn normal_force(&self, w: &PlanarWrench) -> f64 {
        self.normal().dot(&Vector2::new(w.x, w.y))
    }
}
