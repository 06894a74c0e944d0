//! Property tests of the classification (Verotti et al. 2016 §4–8): the analytic twist axis of the local compliance
//! (eq. 22–27), the particular case of §6.3, the hierarchy of the verdicts, and invariance of the axis
//! verdicts under a change of reference point.

use isocomp::classify::{classify, local_form, ClassifyParams};
use isocomp::synthesis::{resolve_target, IsotropyKind, SynthesisParams, Target};
use nalgebra::{Matrix6, Point3, Vector3, Vector6};
use proptest::prelude::*;
use screw_core::strategies::{compliance, point3, unit_vector3, vector3, wrench};
use screw_core::{Compliance, Wrench};

fn local(cd: f64, cr: f64, at: Point3<f64>) -> Compliance {
    Compliance::new(
        Matrix6::from_diagonal(&Vector6::new(cd, cd, cd, cr, cr, cr)),
        at,
    )
}

/// ĵ, î ⊥ ĵ, φ, λ, p > 0 and a point P: the wrench of §4, `f = φ ĵ`, `m = φ (λ ĵ + p î × ĵ)`.
fn paper_wrench() -> impl Strategy<Value = (Vector3<f64>, Vector3<f64>, f64, f64, f64, Point3<f64>)>
{
    (
        unit_vector3(),
        unit_vector3(),
        0.1..10.0f64,
        -0.5..0.5f64,
        0.01..0.5f64,
        point3(),
    )
        .prop_filter("î not along ĵ", |(j, i, ..)| j.cross(i).norm() > 0.1)
        .prop_map(|(j, i, phi, lambda, p, at)| {
            let i = (i - j * j.dot(&i)).normalize();
            (j, i, phi, lambda, p, at)
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    /// eq. 22: ĥ = (λ ĵ + p î × ĵ)/√(λ² + p²); eq. 27: r = −(c_d/c_r) p/(λ² + p²) î; local holds, screw does
    /// not (the axes are skew, §8) unless p = 0.
    #[test]
    fn local_twist_axis_is_eq_22_to_27(
        (j, i, phi, lambda, p, at) in paper_wrench(),
        cd in 1e-4..1e-2f64,
        cr in 1e-4..1e-2f64,
    ) {
        let c = local(cd, cr, at);
        let w = Wrench::new(j * phi, (j * lambda + i.cross(&j) * p) * phi, at);
        let v = classify(&c, &w, &ClassifyParams::default()).unwrap();
        prop_assert!(v.e3 && v.local);
        let h = (j * lambda + i.cross(&j) * p) / (lambda * lambda + p * p).sqrt();
        let t = v.twist;
        let h_got = t.angular.normalize();
        prop_assert!((h_got - h).norm() < 1e-12 || (h_got + h).norm() < 1e-12);
        let r = t.angular.cross(&t.linear) / t.angular.norm_squared();
        let r_want = i * (-(cd / cr) * p / (lambda * lambda + p * p));
        prop_assert!((r - r_want).norm() <= 1e-10 * (1.0 + r_want.norm()), "{r:?} vs {r_want:?}");
        prop_assert!((v.twist_axis_distance.unwrap() - r_want.norm()).abs() <= 1e-10 * (1.0 + r_want.norm()));
        // The axes are skew: the angle between ĥ and ĵ is atan(p/|λ|) > 0.
        let skew = (p / lambda.abs()).atan().to_degrees();
        prop_assert!((v.axes_deg.unwrap() - skew).abs() < 1e-8);
        prop_assert!(!v.screw);
    }

    /// §6.3: with p = 0 (moment along the force) the local compliance gives screw-B.
    #[test]
    fn local_with_p_zero_is_screw_b(
        (j, _i, phi, lambda, _p, at) in paper_wrench(),
        cd in 1e-4..1e-2f64,
        cr in 1e-4..1e-2f64,
    ) {
        prop_assume!(lambda.abs() > 1e-3);
        let v = classify(&local(cd, cr, at), &Wrench::new(j * phi, j * (phi * lambda), at), &ClassifyParams::default()).unwrap();
        prop_assert!(v.local && v.screw && v.screw_a && v.screw_b, "{v:?}");
        prop_assert!((v.twist_pitch.unwrap() - cd / (cr * lambda)).abs() <= 1e-9 * (cd / (cr * lambda)).abs());
    }

    /// screw-B ⇒ screw-A ⇒ screw and local ⇒ E(3), for any compliance and wrench. The draws are a random
    /// compliance and wrench (where no verdict holds in general) and, so that each premise is exercised, the
    /// compliance of a synthesis target of each kind (Verotti et al. 2016 eq. 20, 39–49) with a wrench of its
    /// class, where that kind's verdict must hold.
    #[test]
    fn verdict_hierarchy(
        case in 0usize..5,
        c in compliance(),
        w in wrench(),
        at in point3(),
        u in unit_vector3(),
        lambda in prop_oneof![0.01..0.5f64, -0.5..-0.01f64],
        p in vector3(0.3),
        r in vector3(0.3),
        cd in 1e-4..1e-2f64,
        cr in 1e-4..1e-2f64,
    ) {
        let perp = |v: Vector3<f64>| v - u * u.dot(&v);
        let (p, r) = (perp(p), perp(r));
        // A wrench of pitch λ along u with its axis through `at + p`, referred to `at`.
        let class = |p: Vector3<f64>| Wrench::new(u, u * lambda + p.cross(&u), at);
        let resolved = |t: Target| resolve_target(&t, at, &SynthesisParams::default()).unwrap().compliance;
        let (c, w, kind) = match case {
            0 => (c, w, None),
            1 => (local(cd, cr, at), w.at(at), Some(IsotropyKind::Local)),
            2 => (resolved(Target::screw(cd, cr, class(p), r)), class(p), Some(IsotropyKind::Screw)),
            3 => (resolved(Target::screw_a(cd, cr, class(p))), class(p), Some(IsotropyKind::ScrewA)),
            _ => {
                let b = class(Vector3::zeros());
                (resolved(Target::screw_b(cd, cr, b)), b, Some(IsotropyKind::ScrewB))
            }
        };
        let v = classify(&c, &w, &ClassifyParams::default()).unwrap();
        if let Some(kind) = kind {
            prop_assert!(v.holds(kind), "{kind:?} target, class wrench: {v:?}");
        }
        prop_assert!(!v.screw_b || v.screw_a);
        prop_assert!(!v.screw_a || v.screw);
        prop_assert!(!v.local || v.e3);
        for kind in IsotropyKind::ALL {
            let expected = match kind {
                IsotropyKind::Local => v.local,
                IsotropyKind::Screw => v.screw,
                IsotropyKind::ScrewA => v.screw_a,
                IsotropyKind::ScrewB => v.screw_b,
            };
            prop_assert_eq!(v.holds(kind), expected);
        }
        if let Some(a) = v.axes_deg { prop_assert!((0.0..=90.0).contains(&a)); }
    }

    /// Axis geometry does not depend on the reference point: moving the compliance (and the wrench) to Q keeps
    /// the pitches, the angle and the distance between the axes, hence the screw and screw-A verdicts.
    #[test]
    fn axis_geometry_is_point_independent(c in compliance(), w in wrench(), q in point3()) {
        let p = ClassifyParams::default();
        let a = classify(&c, &w, &p).unwrap();
        let b = classify(&c.at(q), &w, &p).unwrap();
        let close = |x: Option<f64>, y: Option<f64>| match (x, y) {
            (Some(x), Some(y)) => (x - y).abs() <= 1e-7 * (1.0 + x.abs()),
            (None, None) => true,
            _ => false,
        };
        prop_assert!(close(a.wrench_pitch, b.wrench_pitch));
        prop_assert!(close(a.twist_pitch, b.twist_pitch), "{:?} {:?}", a.twist_pitch, b.twist_pitch);
        prop_assert!(close(a.axes_deg, b.axes_deg));
        prop_assert!(close(a.axes_distance, b.axes_distance));
        // The twist is the same motion, seen at another point.
        prop_assert!((a.twist.at(q).to_vector() - b.twist.to_vector()).norm() <= 1e-9 * (1.0 + a.twist.to_vector().norm()));
    }

    /// local_form recognises diag(c_d I, c_r I) in any posture of the numbers and nothing with coupling.
    #[test]
    fn local_form_recognition(cd in 1e-5..1.0f64, cr in 1e-5..1.0f64, c in compliance(), e in vector3(1.0)) {
        let m = local(cd, cr, Point3::origin()).matrix;
        let (a, b) = local_form(&m).unwrap();
        prop_assert!((a - cd).abs() <= 1e-15 * cd && (b - cr).abs() <= 1e-15 * cr);
        prop_assert!(local_form(&c.matrix).is_none());
        // Any off-diagonal coupling above the tolerance breaks the form.
        let mut coupled = m;
        coupled[(0, 4)] = 1e-3 * (cd * cr).sqrt() * (1.0 + e.norm());
        prop_assert!(local_form(&coupled).is_none());
        // A local compliance seen from another point is no longer local (the coupling −S(d) appears).
        prop_assume!(e.norm() > 1e-2);
        prop_assert!(local_form(&local(cd, cr, Point3::origin()).at(Point3::from(e)).matrix).is_none());
    }
}
