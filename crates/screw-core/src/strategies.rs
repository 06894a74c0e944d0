//! Public proptest strategies for downstream property tests (feature `proptest-support`).
//!
//! ```
//! use proptest::prelude::*;
//! use screw_core::strategies;
//! proptest!(|(t in strategies::twist(), pose in strategies::pose())| {
//!     let back = t.expressed_in(&pose).expressed_in(&pose.inverse());
//!     prop_assert!((back.to_vector() - t.to_vector()).norm() < 1e-9);
//! });
//! ```
#![allow(
    clippy::expect_used,
    reason = "test support: a strategy that draws an invalid value is a bug in the strategy, and proptest reports the panic"
)]

use crate::{Compliance, DhOptions, Joint, JointKind, Line, SerialChain, Stiffness, Twist, Wrench};
use nalgebra::{Isometry3, Matrix6, Point3, Unit, Vector3};
use proptest::prelude::*;

/// A vector with components in `[-scale, scale]`.
///
/// ```
/// use proptest::prelude::*;
/// proptest!(|(v in screw_core::strategies::vector3(2.0))| {
///     prop_assert!(v.amax() <= 2.0);
/// });
/// ```
pub fn vector3(scale: f64) -> impl Strategy<Value = Vector3<f64>> {
    prop::array::uniform3(-scale..=scale).prop_map(Vector3::from)
}

/// A unit vector (uniform enough for testing; never near zero before normalising).
///
/// ```
/// use proptest::prelude::*;
/// proptest!(|(v in screw_core::strategies::unit_vector3())| {
///     prop_assert!((v.norm() - 1.0).abs() < 1e-15);
/// });
/// ```
pub fn unit_vector3() -> impl Strategy<Value = Vector3<f64>> {
    vector3(1.0)
        .prop_filter("not near zero", |v| v.norm() > 0.1)
        .prop_map(|v| v.normalize())
}

/// A point with coordinates in `[-2, 2]`.
///
/// ```
/// use proptest::prelude::*;
/// proptest!(|(p in screw_core::strategies::point3())| {
///     prop_assert!(p.coords.amax() <= 2.0);
/// });
/// ```
pub fn point3() -> impl Strategy<Value = Point3<f64>> {
    vector3(2.0).prop_map(Point3::from)
}

/// A rigid pose: translation in `[-2, 2]³`, any rotation (axis-angle with angle up to π).
///
/// ```
/// use proptest::prelude::*;
/// proptest!(|(t in screw_core::strategies::pose())| {
///     let back = t * t.inverse();
///     prop_assert!(back.translation.vector.norm() < 1e-12 && back.rotation.angle() < 1e-12);
/// });
/// ```
pub fn pose() -> impl Strategy<Value = Isometry3<f64>> {
    (vector3(2.0), unit_vector3(), 0.0..std::f64::consts::PI)
        .prop_map(|(t, axis, angle)| Isometry3::new(t, axis * angle))
}

/// A twist with components in `[-1, 1]` referred to a random point.
///
/// ```
/// use proptest::prelude::*;
/// proptest!(|(t in screw_core::strategies::twist())| {
///     let back = t.screw().unwrap().to_twist(t.point);
///     prop_assert!((back.to_vector() - t.to_vector()).norm() < 1e-9);
/// });
/// ```
pub fn twist() -> impl Strategy<Value = Twist> {
    (vector3(1.0), vector3(1.0), point3()).prop_map(|(v, w, p)| Twist::new(v, w, p))
}

/// A wrench with components in `[-10, 10]` referred to a random point.
///
/// ```
/// use proptest::prelude::*;
/// use screw_core::strategies::{point3, wrench};
/// proptest!(|(w in wrench(), q in point3())| {
///     // Moving the reference point leaves the force unchanged.
///     prop_assert_eq!(w.at(q).linear, w.linear);
/// });
/// ```
pub fn wrench() -> impl Strategy<Value = Wrench> {
    (vector3(10.0), vector3(10.0), point3()).prop_map(|(f, m, p)| Wrench::new(f, m, p))
}

/// A line with a unit direction through a random point (stored by its point nearest the origin).
///
/// ```
/// use proptest::prelude::*;
/// proptest!(|(l in screw_core::strategies::line())| {
///     prop_assert!(l.point.coords.dot(&l.direction).abs() < 1e-12);
/// });
/// ```
pub fn line() -> impl Strategy<Value = Line> {
    (unit_vector3(), point3())
        .prop_map(|(d, p)| Line::try_new(d, p).expect("unit direction, finite point"))
}

/// A random DH chain of `n` joints (standard or modified, revolute or prismatic), link lengths in `[-0.6, 0.6]`,
/// twist angles and offsets in `[-3.1, 3.1]`, one joint in five prismatic. `n` must be at least 1.
///
/// ```
/// use proptest::prelude::*;
/// use screw_core::strategies::{dh_chain, posture};
/// proptest!(|(arm in dh_chain(3), q in posture(3))| {
///     prop_assert!(arm.base_from_tip(&q).is_ok());
/// });
/// ```
pub fn dh_chain(n: usize) -> impl Strategy<Value = SerialChain> {
    let row = (
        -0.6..0.6f64,
        -0.6..0.6f64,
        -3.1..3.1f64,
        -3.1..3.1f64,
        prop::bool::weighted(0.2),
    );
    (prop::collection::vec(row, n), any::<bool>()).prop_map(|(rows, modified)| {
        let d: Vec<f64> = rows.iter().map(|r| r.0).collect();
        let a: Vec<f64> = rows.iter().map(|r| r.1).collect();
        let alpha: Vec<f64> = rows.iter().map(|r| r.2).collect();
        let offset: Vec<f64> = rows.iter().map(|r| r.3).collect();
        let kinds = rows
            .iter()
            .map(|r| {
                if r.4 {
                    JointKind::Prismatic
                } else {
                    JointKind::Revolute
                }
            })
            .collect::<Vec<_>>();
        let opts = DhOptions {
            offset: Some(offset),
            joint_kinds: Some(kinds),
            modified,
        };
        SerialChain::from_dh_with(&d, &a, &alpha, &opts).expect("finite DH rows")
    })
}

/// A random all-revolute standard-DH chain of `n` joints with link lengths in `[0.1, 0.6]` and a posture,
/// such that the 6×n Jacobian at the tip has condition number below `max_cond` (rank 6). Only `n ≥ 6` can
/// pass the filter; proptest gives up (too many rejections) for smaller `n`.
///
/// ```
/// use proptest::prelude::*;
/// use screw_core::strategies::chain_and_posture_away_from_singularity;
/// proptest!(ProptestConfig::with_cases(16), |((arm, q) in chain_and_posture_away_from_singularity(6, 1e3))| {
///     let j = arm.jacobian(&q, &nalgebra::Point3::origin()).unwrap();
///     prop_assert_eq!(j.rank(1e-9), 6);
/// });
/// ```
pub fn chain_and_posture_away_from_singularity(
    n: usize,
    max_cond: f64,
) -> impl Strategy<Value = (SerialChain, Vec<f64>)> {
    let row = (0.1..0.6f64, 0.1..0.6f64, -3.1..3.1f64);
    (
        prop::collection::vec(row, n),
        prop::collection::vec(-3.1..3.1f64, n),
    )
        .prop_map(|(rows, q)| {
            let d: Vec<f64> = rows.iter().map(|r| r.0).collect();
            let a: Vec<f64> = rows.iter().map(|r| r.1).collect();
            let alpha: Vec<f64> = rows.iter().map(|r| r.2).collect();
            (
                SerialChain::from_dh(&d, &a, &alpha).expect("finite DH rows"),
                q,
            )
        })
        .prop_filter("away from singularity", move |(arm, q)| {
            let j = arm.jacobian(q, &Point3::origin()).expect("valid q");
            let sv = j.svd(false, false).singular_values;
            let (max, min) = (sv.max(), sv.min());
            sv.len() >= 6 && min > 0.0 && max / min < max_cond
        })
}

/// A joint-space posture of `n` coordinates in `[-π, π]` (radians for revolute joints, metres for prismatic).
///
/// ```
/// use proptest::prelude::*;
/// proptest!(|(q in screw_core::strategies::posture(3))| {
///     prop_assert_eq!(q.len(), 3);
///     prop_assert!(q.iter().all(|x| x.abs() <= std::f64::consts::PI));
/// });
/// ```
pub fn posture(n: usize) -> impl Strategy<Value = Vec<f64>> {
    use std::f64::consts::PI;
    prop::collection::vec(-PI..=PI, n)
}

/// A general serial chain of `n` joints: each joint origin is a random [`pose`], each axis a random
/// [`unit_vector3`] (not only `z`), one joint in five prismatic, random offsets, and a random tip pose.
///
/// DH chains ([`dh_chain`]) only ever rotate about local `z`; this strategy exercises arbitrary URDF-like axes.
///
/// ```
/// use proptest::prelude::*;
/// proptest!(|(arm in screw_core::strategies::joint_chain(4))| {
///     prop_assert_eq!(arm.dof(), 4);
/// });
/// ```
pub fn joint_chain(n: usize) -> impl Strategy<Value = SerialChain> {
    let joint = (
        pose(),
        unit_vector3(),
        prop::bool::weighted(0.2),
        -3.1..3.1f64,
    )
        .prop_map(|(origin, axis, prismatic, offset)| {
            let kind = if prismatic {
                JointKind::Prismatic
            } else {
                JointKind::Revolute
            };
            let mut j = Joint::new("j", kind, origin, Unit::new_normalize(axis));
            j.offset = offset;
            j
        });
    (prop::collection::vec(joint, n), pose()).prop_map(|(joints, tip)| {
        SerialChain::new(joints, tip).expect("at least one joint, finite poses")
    })
}

/// A chain of `1..=max_dof` joints — a [`dh_chain`] (standard or modified DH, some prismatic) or a
/// [`joint_chain`] (arbitrary axes) — with a random tool offset, a [`posture`] and a tool point in tip
/// coordinates (a [`point3`]). `max_dof` must be at least 1.
///
/// ```
/// use proptest::prelude::*;
/// proptest!(|((arm, q, p) in screw_core::strategies::chain_posture_point(6))| {
///     let j = arm.jacobian(&q, &p).unwrap();
///     prop_assert_eq!(j.ncols(), q.len());
/// });
/// ```
pub fn chain_posture_point(
    max_dof: usize,
) -> impl Strategy<Value = (SerialChain, Vec<f64>, Point3<f64>)> {
    (1..=max_dof.max(1), any::<bool>())
        .prop_flat_map(|(n, general)| {
            let chain = if general {
                joint_chain(n).boxed()
            } else {
                dh_chain(n).boxed()
            };
            (chain, pose(), posture(n), point3())
        })
        .prop_map(|(arm, tool, q, p)| (arm.with_tool(tool), q, p))
}

/// A symmetric positive-definite 6×6 matrix `A Aᵀ + 0.1 I`, entries of `A` in `[-1, 1]`.
///
/// ```
/// use proptest::prelude::*;
/// proptest!(|(m in screw_core::strategies::spd_matrix6())| {
///     prop_assert!(m.cholesky().is_some());
/// });
/// ```
pub fn spd_matrix6() -> impl Strategy<Value = Matrix6<f64>> {
    prop::collection::vec(-1.0..=1.0f64, 36).prop_map(|v| {
        let a = Matrix6::from_column_slice(&v);
        a * a.transpose() + Matrix6::identity() * 0.1
    })
}

/// A stiffness with an [`spd_matrix6`] matrix scaled to `[N/m, N/rad]`-like magnitudes (×1000), referred to a
/// random point.
///
/// ```
/// use proptest::prelude::*;
/// proptest!(|(k in screw_core::strategies::stiffness())| {
///     prop_assert!(k.try_inverse().is_some());
/// });
/// ```
pub fn stiffness() -> impl Strategy<Value = Stiffness> {
    (spd_matrix6(), point3()).prop_map(|(m, p)| Stiffness::new(m * 1000.0, p))
}

/// A compliance with an [`spd_matrix6`] matrix scaled by `1e-3`, referred to a random point.
///
/// ```
/// use proptest::prelude::*;
/// proptest!(|(c in screw_core::strategies::compliance())| {
///     prop_assert!(c.try_inverse().is_some());
/// });
/// ```
pub fn compliance() -> impl Strategy<Value = Compliance> {
    (spd_matrix6(), point3()).prop_map(|(m, p)| Compliance::new(m * 1e-3, p))
}
