//! Fuzz bodies for `hybrid3rpr`: the 3-RPR forward kinematics (arbitrary leg lengths and geometry), the wrist
//! wrench and rigidity, contact models and the hybrid step, the 3R arm.
//!
//! Each body asserts: no panic, and every `Ok` result is finite (forward kinematics: every mode reproduces the
//! leg lengths). Included with `#[path]` by `fuzz/fuzz_targets/*.rs` and
//! `crates/hybrid3rpr/tests/robustness_*.rs`.

use crate::bytes::{all_finite, Bytes};
use hybrid3rpr::{
    Arm3R, ContactModel, Elbow, HybridController, OutsidePolicy, PlanarPose, Wrist3RPR,
};
use screw_core::nalgebra::{Vector2, Vector3};

fn point(b: &mut Bytes<'_>) -> Vector2<f64> {
    Vector2::new(b.f64(), b.f64())
}

/// The example wrist, or one with arbitrary pivots, springs and rest lengths (perturbations of the example
/// or raw values).
fn wrist(b: &mut Bytes<'_>) -> Option<Wrist3RPR> {
    let ex = Wrist3RPR::example();
    match b.index(3) {
        0 => Some(ex),
        1 => {
            // Small perturbations of the example: regular and nearly singular geometry.
            let eps = 0.05 * b.f64().clamp(-1.0, 1.0);
            let mut base = *ex.base_points();
            let mut plat = *ex.platform_points();
            base[b.index(3)] += Vector2::new(eps, -eps * b.f64().clamp(-1.0, 1.0));
            plat[b.index(3)] *= 1.0 + eps;
            Wrist3RPR::new(
                base,
                plat,
                (*ex.spring_constants()).into(),
                (*ex.rest_lengths()).into(),
            )
            .ok()
        }
        _ => Wrist3RPR::new(
            [point(b), point(b), point(b)],
            [point(b), point(b), point(b)],
            b.f64s::<3>(),
            b.f64s::<3>(),
        )
        .ok(),
    }
}

fn check_pose(p: &PlanarPose) {
    assert!(
        all_finite([p.x, p.y, p.phi].iter()),
        "Ok pose is not finite: {p:?}"
    );
}

/// Forward kinematics for arbitrary leg lengths (raw, or lengths of an arbitrary pose): every mode is finite
/// and reproduces the leg lengths; the tracker gives a finite pose or a typed error.
pub fn forward_kinematics(data: &[u8]) {
    let mut b = Bytes::new(data);
    let Some(w) = wrist(&mut b) else { return };
    let l = if b.flag() {
        Vector3::from(b.f64s::<3>())
    } else {
        let pose = PlanarPose::new(
            0.05 * b.f64().clamp(-1.0, 1.0),
            -0.11 + 0.05 * b.f64().clamp(-1.0, 1.0),
            b.f64().clamp(-3.2, 3.2),
        );
        match w.inverse_kinematics(&pose) {
            Ok(legs) => legs.lengths,
            Err(_) => return,
        }
    };
    match w.forward_kinematics(&l) {
        Ok(modes) => {
            // At most 6 regular modes (the direct problem is solved in dimensionless form and an excess regular
            // pair is merged); the degree-8 polynomial in t = tan((φ − φ₀)/2) can still leave near-duplicate
            // *singular* modes (a double root split by rounding, cond > SINGULAR_COND, `is_singular()`): they
            // are flagged, not merged.
            let regular = modes.iter().filter(|m| !m.is_singular()).count();
            assert!(
                regular <= 6,
                "a 3-RPR has at most 6 regular assembly modes, got {regular}"
            );
            assert!(modes.len() <= 8, "more modes than roots: {}", modes.len());
            for m in &modes {
                check_pose(&m.pose);
                assert!(!m.cond.is_nan(), "{m:?}");
                if let Ok(back) = w.inverse_kinematics(&m.pose) {
                    let scale = w.scale() + l.amax();
                    assert!(
                        (back.lengths - l).amax() <= 1e-6 * scale,
                        "mode {m:?} gives legs {:?}, asked {l:?}",
                        back.lengths
                    );
                }
            }
        }
        Err(e) => assert!(!e.to_string().is_empty()),
    }
    let previous = PlanarPose::new(b.f64(), b.f64(), b.f64());
    match w.forward_kinematics_near(&l, &previous) {
        Ok(p) => check_pose(&p),
        Err(e) => assert!(!e.to_string().is_empty()),
    }
    if let Ok((p, wr)) = w.measured_wrench(&l, &previous) {
        check_pose(&p);
        assert!(all_finite(wr.iter()), "{wr:?}");
    }
}

/// Wrench, rigidity and singularity of the wrist at arbitrary poses; contact models and the hybrid step.
pub fn wrist_and_control(data: &[u8]) {
    let mut b = Bytes::new(data);
    let Some(w) = wrist(&mut b) else { return };
    let pose = PlanarPose::new(b.f64(), b.f64(), b.f64());
    if let Ok(legs) = w.inverse_kinematics(&pose) {
        assert!(
            all_finite(legs.lengths.iter()),
            "Ok leg lengths are not finite: {legs:?}"
        );
    }
    if let Ok(wr) = w.wrench(&pose) {
        assert!(all_finite(wr.iter()), "{wr:?}");
    }
    let k = w.rigidity(&pose);
    if let Ok(k) = &k {
        assert!(all_finite(k.iter()), "{k}");
    }
    let _ = w.singularity(&pose);
    let _ = w.check_regular(&pose);
    let at = point(&mut b);
    let angle = b.f64();
    let contact = match b.index(6) {
        0 => ContactModel::frictionless_point(&at, angle),
        1 => ContactModel::point_with_friction(&at, angle),
        2 => ContactModel::frictionless_planar(&at, angle),
        3 => ContactModel::anchored(),
        4 => ContactModel::free(),
        _ => match ContactModel::from_twists(&[
            Vector3::from(b.f64s::<3>()),
            Vector3::from(b.f64s::<3>()),
        ]) {
            Ok(c) => c,
            Err(_) => return,
        },
    };
    let k = match k {
        Ok(k) if b.flag() => k,
        _ => screw_core::nalgebra::Matrix3::from_iterator(b.f64_vec(9)),
    };
    // The per-tick step without a controller, on arbitrary coordinates (any lengths).
    let (nm, ne) = (b.index(4), b.index(4));
    let (mu, eps) = (b.f64_vec(nm), b.f64_vec(ne));
    if let Ok(step) = hybrid3rpr::control::hybrid_step(&k, &contact, &mu, &eps) {
        let s = format!("{step:?}");
        assert!(
            !s.contains("NaN") && !s.contains("inf"),
            "Ok hybrid_step is not finite: {s}"
        );
    }
    let Ok(ctl) = HybridController::new(&k, &contact) else {
        return;
    };
    let policy = if b.flag() {
        OutsidePolicy::Reject
    } else {
        OutsidePolicy::Project
    };
    let dw = Vector3::from(b.f64s::<3>());
    let dd = Vector3::from(b.f64s::<3>());
    if let Ok(step) = ctl.step(&dw, &dd, policy) {
        let s = format!("{step:?}");
        assert!(
            !s.contains("NaN") && !s.contains("inf"),
            "Ok step is not finite: {s}"
        );
    }
    let dg = Vector3::from(b.f64s::<3>());
    if let Ok(d) = ctl.decompose(&dg) {
        let s = format!("{d:?}");
        assert!(
            !s.contains("NaN") && !s.contains("inf"),
            "Ok decomposition is not finite: {s}"
        );
    }
    // The 3R arm.
    let Ok(arm) = Arm3R::new(
        point(&mut b),
        b.f64s::<3>(),
        PlanarPose::new(b.f64(), b.f64(), b.f64()),
    ) else {
        return;
    };
    let psi = Vector3::from(b.f64s::<3>());
    if let Ok(dpsi) = arm.joint_increments(&psi, &dg) {
        assert!(all_finite(dpsi.iter()), "{dpsi:?}");
    }
    let target = PlanarPose::new(b.f64(), b.f64(), b.f64());
    for elbow in [Elbow::Up, Elbow::Down] {
        if let Ok(q) = arm.inverse_kinematics(&target, elbow) {
            assert!(all_finite(q.iter()), "{q:?}");
        }
    }
}
