//! Fuzz bodies for `screw-core`: the URDF loader (arbitrary text and structured documents with hostile
//! attributes), the screw decompositions of twists and wrenches, DH chains, forward kinematics and Jacobians.
//!
//! Each body asserts: no panic, and every `Ok` result is finite (and, where cheap, correct: round-trips).
//! Included with `#[path]` by `fuzz/fuzz_targets/*.rs` and `crates/screw-core/tests/robustness_*.rs`.

use crate::bytes::{all_finite, Bytes};
use screw_core::nalgebra::{Isometry3, Point3, Vector3};
use screw_core::{DhOptions, JointKind, Screw, ScrewError, SerialChain, Twist, Wrench};

fn check_pose(t: &Isometry3<f64>) {
    assert!(
        all_finite(t.translation.vector.iter().chain(t.rotation.coords.iter())),
        "Ok pose is not finite: {t:?}"
    );
}

/// Check a loaded chain: at least one joint, finite data, and FK / Jacobian at a few postures either finite or a
/// typed error.
fn check_chain(arm: &SerialChain, b: &mut Bytes<'_>) {
    assert!(arm.dof() >= 1);
    for j in arm.joints() {
        check_pose(&j.origin);
        assert!(all_finite(j.axis.iter()) && (j.axis.norm() - 1.0).abs() < 1e-12);
        assert!(j.offset.is_finite());
    }
    check_pose(arm.tip());
    let q = b.f64_vec(arm.dof());
    let point = Point3::from(b.f64s::<3>());
    match arm.base_from_tip(&q) {
        Ok(t) => check_pose(&t),
        Err(e) => assert!(!e.to_string().is_empty()),
    }
    match arm.jacobian(&q, &point) {
        Ok(j) => {
            assert!(all_finite(j.iter()), "Ok Jacobian is not finite: {j}");
            same_bits_as_the_pack(arm, &q, &point, &j);
        }
        Err(e) => assert!(!e.to_string().is_empty()),
    }
    if let Ok(jb) = arm.body_jacobian(&q) {
        assert!(all_finite(jb.iter()));
    }
    if let Ok(ts) = arm.base_from_joints(&q) {
        ts.iter().for_each(check_pose);
    }
}

/// The two forward kinematics of screw-core, one posture by columns (`jacobian`) and postures in the lanes
/// (`jacobian_lanes` on the portable `F64x4`), give the same bits, signs of zeros included.
fn same_bits_as_the_pack(
    arm: &SerialChain,
    q: &[f64],
    point: &Point3<f64>,
    j: &screw_core::nalgebra::Matrix6xX<f64>,
) {
    use screw_core::lanes::{F64x4, Lanes};
    let q4: Vec<F64x4> = q.iter().map(|&x| F64x4::splat(x)).collect();
    let mut cols = vec![[F64x4::splat(0.0); 6]; arm.dof()];
    arm.jacobian_lanes(&q4, point, &mut cols)
        .expect("checked dimensions and a finite point");
    for (c, col) in cols.iter().enumerate() {
        for (r, v) in col.iter().enumerate() {
            for l in 0..4 {
                assert_eq!(
                    v.lane(l).to_bits(),
                    j[(r, c)].to_bits(),
                    "entry ({r}, {c}), lane {l}"
                );
            }
        }
    }
}

/// Link names mentioned in a document, as `name="…"` attributes of `<link` elements (best effort).
fn link_names(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for part in text.split("<link").skip(1) {
        if let Some(start) = part.find("name=\"") {
            let rest = &part[start + 6..];
            if let Some(end) = rest.find('"') {
                out.push(rest[..end].to_owned());
            }
        }
    }
    out
}

/// The URDF loader on arbitrary text: never panics; `Ok` chains are finite.
pub fn urdf_text(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let names = link_names(&text);
    // The first and last links named in the document (a typical base and tip), else two fixed names.
    let (base, tip) = match (names.first(), names.last()) {
        (Some(b), Some(t)) if names.len() >= 2 => (b.clone(), t.clone()),
        _ => ("base".to_owned(), "tool".to_owned()),
    };
    let mut b = Bytes::new(data);
    if let Ok(arm) = SerialChain::from_urdf_str(&text, &base, &tip) {
        check_chain(&arm, &mut b);
    }
}

/// A float attribute as text: numbers (including NaN, inf, huge), garbage, or nothing.
fn number_text(b: &mut Bytes<'_>) -> String {
    match b.index(8) {
        0 => "nan".into(),
        1 => "-inf".into(),
        2 => "1e400".into(),
        3 => "x".into(),
        4 => String::new(),
        _ => format!("{}", b.f64()),
    }
}

fn triple(b: &mut Bytes<'_>) -> String {
    match b.index(10) {
        0 => format!("{} {}", number_text(b), number_text(b)),
        1 => format!(
            "{} {} {} {}",
            number_text(b),
            number_text(b),
            number_text(b),
            number_text(b)
        ),
        _ => format!("{} {} {}", number_text(b), number_text(b), number_text(b)),
    }
}

/// A structured URDF document: links `l0..`, joints with arbitrary parents/children (loops, two parents,
/// missing links, self loops), joint types (including unsupported and unknown ones), origins, axes, limits and
/// mimic multipliers with hostile numbers, mimic joints. Never panics; `Ok` chains are finite, their limits are
/// ranges and postures sampled inside them are inside.
pub fn urdf_structured(data: &[u8]) {
    const TYPES: [&str; 9] = [
        "revolute",
        "continuous",
        "prismatic",
        "fixed",
        "floating",
        "planar",
        "spherical",
        "bogus",
        "",
    ];
    let mut b = Bytes::new(data);
    let n_links = 1 + b.index(7);
    let n_joints = b.index(9);
    let mut xml = String::from("<robot name=\"fuzz\">");
    for i in 0..n_links {
        xml.push_str(&format!("<link name=\"l{i}\"/>"));
    }
    for j in 0..n_joints {
        let parent = b.index(n_links + 1);
        let child = b.index(n_links + 1);
        let kind = TYPES[b.index(TYPES.len())];
        xml.push_str(&format!("<joint name=\"j{j}\" type=\"{kind}\">"));
        xml.push_str(&format!(
            "<parent link=\"l{parent}\"/><child link=\"l{child}\"/>"
        ));
        if b.flag() {
            xml.push_str(&format!(
                "<origin xyz=\"{}\" rpy=\"{}\"/>",
                triple(&mut b),
                triple(&mut b)
            ));
        }
        if b.flag() {
            xml.push_str(&format!("<axis xyz=\"{}\"/>", triple(&mut b)));
        }
        if b.flag() {
            xml.push_str(&format!(
                "<limit lower=\"{}\" upper=\"{}\" effort=\"{}\" velocity=\"{}\"/>",
                number_text(&mut b),
                number_text(&mut b),
                number_text(&mut b),
                number_text(&mut b)
            ));
        }
        if b.index(4) == 0 {
            xml.push_str(&format!(
                "<mimic joint=\"j{}\" multiplier=\"{}\"/>",
                b.index(n_joints + 1),
                number_text(&mut b)
            ));
        }
        xml.push_str("</joint>");
    }
    xml.push_str("</robot>");
    let base = format!("l{}", b.index(n_links + 1));
    let tip = format!("l{}", b.index(n_links + 1));
    match SerialChain::from_urdf_str(&xml, &base, &tip) {
        Ok(arm) => {
            // Limits are valid ranges; postures sampled inside them give a finite pose or a typed error.
            let limits = arm.limits();
            assert!(limits.iter().all(|l| l.lower <= l.upper), "{limits:?}");
            if let Ok(q) = arm.sample_within_limits(4, 1) {
                for row in q.row_iter() {
                    let qi: Vec<f64> = row.iter().copied().collect();
                    assert!(
                        qi.iter().zip(&limits).all(|(x, l)| l.contains(*x)),
                        "{qi:?}"
                    );
                    if let Ok(t) = arm.base_from_tip(&qi) {
                        assert!(all_finite(t.translation.vector.iter()), "{t:?}");
                    }
                }
            }
            check_chain(&arm, &mut b)
        }
        Err(e) => assert!(!e.to_string().is_empty()),
    }
}

fn check_screw(s: &Screw) {
    match s {
        Screw::Zero => {}
        Screw::InfinitePitch {
            direction,
            magnitude,
        } => {
            assert!(all_finite(direction.iter()) && (direction.norm() - 1.0).abs() < 1e-12);
            assert!(magnitude.is_finite() && *magnitude > 0.0, "{s:?}");
        }
        Screw::Finite {
            axis,
            pitch,
            magnitude,
        } => {
            assert!(
                all_finite(axis.direction.iter()) && (axis.direction.norm() - 1.0).abs() < 1e-12
            );
            assert!(all_finite(axis.point.coords.iter()), "{s:?}");
            assert!(pitch.is_finite(), "{s:?}");
            assert!(magnitude.is_finite() && *magnitude > 0.0, "{s:?}");
        }
        _ => {}
    }
}

/// Whether the round trip screw → vector can be asked to reproduce the input: components and reference
/// point within `[1e-100, 1e100]` in magnitude (or zero), so that no intermediate product over- or underflows.
fn moderate(values: &[f64]) -> bool {
    values
        .iter()
        .all(|v| *v == 0.0 || (1e-100..=1e100).contains(&v.abs()))
}

/// Screw decomposition of arbitrary twists and wrenches: a typed error for non-finite input, otherwise a
/// finite screw that round-trips.
pub fn screws(data: &[u8]) {
    let mut b = Bytes::new(data);
    let [f0, f1, f2, m0, m1, m2, p0, p1, p2] = b.f64s::<9>();
    let (lin, ang, p) = (
        Vector3::new(f0, f1, f2),
        Vector3::new(m0, m1, m2),
        Point3::new(p0, p1, p2),
    );
    let finite = all_finite([f0, f1, f2, m0, m1, m2, p0, p1, p2].iter());
    let scale = lin.amax().max(ang.amax());
    let w = Wrench::new(lin, ang, p);
    let t = Twist::new(lin, ang, p);
    for (res, primary, secondary, is_wrench) in
        [(w.screw(), lin, ang, true), (t.screw(), ang, lin, false)]
    {
        match res {
            Ok(s) => {
                assert!(finite, "non-finite input gave Ok({s:?})");
                check_screw(&s);
                if moderate(&[f0, f1, f2, m0, m1, m2, p0, p1, p2]) {
                    let back = if is_wrench {
                        s.to_wrench(p).to_vector()
                    } else {
                        s.to_twist(p).to_vector()
                    };
                    let orig = if is_wrench {
                        w.to_vector()
                    } else {
                        t.to_vector()
                    };
                    // Rounding of the axis point relative to |P| enters the moment as ε |P| |primary|.
                    let tol = 1e-9 * (scale + p.coords.amax() * primary.amax()) + 1e-290;
                    assert!(
                        (back - orig).amax() <= tol,
                        "round trip: {orig:?} -> {s:?} -> {back:?}"
                    );
                    let _ = secondary;
                }
            }
            Err(ScrewError::NonFinite { .. }) => {}
            Err(e) => panic!("unexpected error {e:?} for finite={finite}"),
        }
    }
    // Reference-point shifts and the pairing: finite in, finite (or a documented overflow) out, no panic.
    let q = Point3::from(b.f64s::<3>());
    let _ = w.at(q);
    let _ = t.at(q);
    let _ = t.pairing(&w);
}

/// DH chains, FK and Jacobians from arbitrary rows, options, postures and tool points: typed errors, finite
/// `Ok` results.
pub fn dh_chain(data: &[u8]) {
    let mut b = Bytes::new(data);
    let n = b.index(8);
    let d = b.f64_vec(n);
    let extra = usize::from(b.byte() == 255); // sometimes a row too many: DimensionMismatch
    let a = b.f64_vec(n + extra);
    let alpha = b.f64_vec(n);
    let opts = DhOptions {
        offset: b.flag().then(|| b.f64_vec(n)),
        joint_kinds: b.flag().then(|| {
            (0..n)
                .map(|_| {
                    if b.flag() {
                        JointKind::Prismatic
                    } else {
                        JointKind::Revolute
                    }
                })
                .collect()
        }),
        modified: b.flag(),
    };
    match SerialChain::from_dh_with(&d, &a, &alpha, &opts) {
        Ok(arm) => {
            let arm = match arm.try_with_tool(Isometry3::translation(b.f64(), b.f64(), b.f64())) {
                Ok(t) => t,
                Err(_) => arm,
            };
            check_chain(&arm, &mut b)
        }
        Err(e) => assert!(!e.to_string().is_empty()),
    }
}
