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

use crate::{DhOptions, JointKind, Line, SerialChain, Twist, Wrench};
use nalgebra::{Isometry3, Point3, Vector3};
use proptest::prelude::*;

/// A vector with components in `[-scale, scale]`.
pub fn vector3(scale: f64) -> impl Strategy<Value = Vector3<f64>> {
    prop::array::uniform3(-scale..=scale).prop_map(Vector3::from)
}

/// A unit vector (uniform enough for testing; never near zero before normalising).
pub fn unit_vector3() -> impl Strategy<Value = Vector3<f64>> {
    vector3(1.0)
        .prop_filter("not near zero", |v| v.norm() > 0.1)
        .prop_map(|v| v.normalize())
}

/// A point with coordinates in `[-2, 2]`.
pub fn point3() -> impl Strategy<Value = Point3<f64>> {
    vector3(2.0).prop_map(Point3::from)
}

/// A rigid pose: translation in `[-2, 2]³`, any rotation (axis-angle with angle up to π).
pub fn pose() -> impl Strategy<Value = Isometry3<f64>> {
    (vector3(2.0), unit_vector3(), 0.0..std::f64::consts::PI)
        .prop_map(|(t, axis, angle)| Isometry3::new(t, axis * angle))
}

/// A twist with components in `[-1, 1]` referred to a random point.
pub fn twist() -> impl Strategy<Value = Twist> {
    (vector3(1.0), vector3(1.0), point3()).prop_map(|(v, w, p)| Twist::new(v, w, p))
}

/// A wrench with components in `[-10, 10]` referred to a random point.
pub fn wrench() -> impl Strategy<Value = Wrench> {
    (vector3(10.0), vector3(10.0), point3()).prop_map(|(f, m, p)| Wrench::new(f, m, p))
}

/// A line with a unit direction through a random point.
pub fn line() -> impl Strategy<Value = Line> {
    (unit_vector3(), point3())
        .prop_map(|(d, p)| Line::try_new(d, p).expect("unit direction, finite point"))
}

/// A random DH chain of `n` joints (standard or modified, revolute or prismatic), link lengths in `[-0.6, 0.6]`.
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
/// such that the 6×n Jacobian at the tip has condition number below `max_cond` (rank 6 for `n ≥ 6`).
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
