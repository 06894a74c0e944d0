//! The planar helpers and non-finite input: the plain forms pass NaN/inf through (documented), the `try_`
//! forms give `ScrewError::NonFinite`, for every input slot and for overflowing results; on finite input the
//! two forms agree bit for bit.

use nalgebra::{Matrix3, Vector2, Vector3};
use proptest::prelude::*;
use screw_core::planar::*;
use screw_core::ScrewError;

const BAD: [f64; 3] = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];

fn non_finite<T: std::fmt::Debug>(r: Result<T, ScrewError>) -> bool {
    matches!(r, Err(ScrewError::NonFinite { .. }))
}

#[test]
fn every_non_finite_slot_is_a_typed_error_and_the_plain_form_is_not_finite() {
    for bad in BAD {
        for slot in 0..3 {
            let mut v = [0.3, -0.2, 0.7];
            v[slot] = bad;
            let (a, b, phi) = (v[0], v[1], v[2]);
            assert!(non_finite(try_displacement_frame_change(a, b, phi)));
            assert!(non_finite(try_wrench_frame_change(a, b, phi)));
            assert!(non_finite(try_stiffness_in_frame(
                &Matrix3::identity(),
                a,
                b,
                phi
            )));
            assert!(displacement_frame_change(a, b, phi)
                .iter()
                .any(|x| !x.is_finite()));
            assert!(wrench_frame_change(a, b, phi)
                .iter()
                .any(|x| !x.is_finite()));
            let w = Vector3::from(v);
            assert!(non_finite(try_pairing(&w, &Vector3::new(1.0, 1.0, 1.0))));
            assert!(non_finite(try_pairing(&Vector3::new(1.0, 1.0, 1.0), &w)));
            assert!(!pairing(&w, &Vector3::new(1.0, 1.0, 1.0)).is_finite());
            let mut k = Matrix3::identity();
            k[(slot, 2 - slot)] = bad;
            assert!(non_finite(try_stiffness_in_frame(&k, 0.1, 0.2, 0.3)));
            assert!(stiffness_in_frame(&k, 0.1, 0.2, 0.3)
                .iter()
                .any(|x| !x.is_finite()));
        }
        for slot in 0..2 {
            let mut p = Vector2::new(0.5, -1.0);
            p[slot] = bad;
            assert!(non_finite(try_line(&p, 0.4)));
            assert!(line(&p, 0.4).iter().any(|x| !x.is_finite()));
            assert!(non_finite(try_revolute_column(&p)));
            assert!(revolute_column(&p).iter().any(|x| !x.is_finite()));
            assert!(non_finite(line_through(&p, &Vector2::new(2.0, 2.0))));
            assert!(non_finite(line_through(&Vector2::new(2.0, 2.0), &p)));
        }
        assert!(non_finite(try_line(&Vector2::new(0.5, -1.0), bad)));
        assert!(line(&Vector2::new(0.5, -1.0), bad)
            .iter()
            .any(|x| x.is_nan()));
    }
    // Finite input whose result overflows.
    assert!(non_finite(try_line(
        &Vector2::new(f64::MAX, -f64::MAX),
        1.0
    )));
    assert!(non_finite(try_pairing(
        &Vector3::new(f64::MAX, f64::MAX, 0.0),
        &Vector3::new(1.0, 1.0, 0.0)
    )));
    assert!(non_finite(try_stiffness_in_frame(
        &Matrix3::identity(),
        0.0,
        1e200,
        0.0
    )));
    // line_through of two points f64::MAX apart: the length overflows (it returned Ok with l = inf).
    assert!(non_finite(line_through(
        &Vector2::new(-f64::MAX, 0.0),
        &Vector2::new(f64::MAX, 0.0)
    )));
    // Far but representable: |d|² would overflow, the length does not.
    let (s, l) = line_through(&Vector2::new(0.0, 0.0), &Vector2::new(3e200, 4e200)).unwrap();
    assert!((l / 5e200 - 1.0).abs() < 1e-15, "{l}");
    assert!(s.iter().all(|x| x.is_finite()));
}

proptest! {
    #[test]
    fn on_finite_input_the_checked_forms_agree(
        a in -1e3..1e3f64, b in -1e3..1e3f64, phi in -10.0..10.0f64,
        k in prop::array::uniform9(-1e3..1e3f64),
    ) {
        let k = Matrix3::from_row_slice(&k);
        prop_assert_eq!(try_displacement_frame_change(a, b, phi).unwrap(), displacement_frame_change(a, b, phi));
        prop_assert_eq!(try_wrench_frame_change(a, b, phi).unwrap(), wrench_frame_change(a, b, phi));
        prop_assert_eq!(try_stiffness_in_frame(&k, a, b, phi).unwrap(), stiffness_in_frame(&k, a, b, phi));
        let p = Vector2::new(a, b);
        prop_assert_eq!(try_line(&p, phi).unwrap(), line(&p, phi));
        prop_assert_eq!(try_revolute_column(&p).unwrap(), revolute_column(&p));
        let (w, t) = (Vector3::new(a, b, phi), Vector3::new(phi, a, b));
        prop_assert_eq!(try_pairing(&w, &t).unwrap(), pairing(&w, &t));
    }
}
