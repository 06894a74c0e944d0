//! Shared proptest strategies for the hybrid3rpr integration tests.
#![allow(dead_code)]

use hybrid3rpr::{PlanarPose, Wrist3RPR};
use nalgebra::Vector2;
use proptest::prelude::*;

/// A point at polar radius in `[r_lo, r_hi]`, any angle.
pub fn polar_point(r_lo: f64, r_hi: f64) -> impl Strategy<Value = Vector2<f64>> {
    (r_lo..r_hi, -std::f64::consts::PI..std::f64::consts::PI)
        .prop_map(|(r, a)| Vector2::new(r * a.cos(), r * a.sin()))
}

/// A random wrist geometry (base radius ≈ 0.1, platform radius ≈ 0.05) with a random platform pose below the
/// base and rest lengths = leg lengths at that pose scaled by factors in `[0.7, 1.3]` (random preloads).
pub fn wrist_and_pose() -> impl Strategy<Value = (Wrist3RPR, PlanarPose)> {
    (
        prop::array::uniform3(polar_point(0.05, 0.15)),
        prop::array::uniform3(polar_point(0.02, 0.08)),
        prop::array::uniform3(500.0..5000.0f64),
        prop::array::uniform3(0.7..1.3f64),
        (-0.05..0.05f64, -0.2..-0.08f64, -0.6..0.6f64),
    )
        .prop_filter_map("regular geometry", |(b, c, k, rho, (x, y, phi))| {
            let pose = PlanarPose::new(x, y, phi);
            let probe = Wrist3RPR::new(b, c, k, [0.0; 3]).ok()?;
            let legs = probe.inverse_kinematics(&pose).ok()?;
            if legs.lengths.min() < 0.02 {
                return None;
            }
            let l0 = [
                legs.lengths[0] * rho[0],
                legs.lengths[1] * rho[1],
                legs.lengths[2] * rho[2],
            ];
            let w = Wrist3RPR::new(b, c, k, l0).ok()?;
            // Keep away from singular poses, where FD and root finding are ill-conditioned by nature.
            (w.singularity(&pose) < 1e4).then_some((w, pose))
        })
}
