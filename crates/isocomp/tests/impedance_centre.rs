//! The centre of compliance (§VI): the coupling block is symmetric there, a stiffness built with a known
//! centre returns it, the spatial compliance family at `H_v` has its centre at `p_v` with principal axes `R_t`
//! and `R_v`, and the degenerate cases are typed errors.

use isocomp::impedance::{centre_of_compliance, ImpedanceError, SpatialCompliance};
use nalgebra::{Isometry3, Matrix3, Matrix6, Point3, Rotation3, Vector3};
use proptest::prelude::*;
use screw_core::{strategies, Stiffness, Wrench};

fn spd3(scale: f64) -> impl Strategy<Value = Matrix3<f64>> {
    (strategies::pose(), prop::array::uniform3(0.5..5.0f64)).prop_map(move |(p, e)| {
        let r = p.rotation.to_rotation_matrix().into_inner();
        r * Matrix3::from_diagonal(&Vector3::from(e)) * r.transpose() * scale
    })
}

fn sym3(scale: f64) -> impl Strategy<Value = Matrix3<f64>> {
    prop::array::uniform6(-scale..scale)
        .prop_map(|v| Matrix3::new(v[0], v[1], v[2], v[1], v[3], v[4], v[2], v[4], v[5]))
}

/// A positive definite stiffness `[[A, B], [B, C]]` with symmetric coupling `B` (so its centre is its point).
fn stiffness_with_centre() -> impl Strategy<Value = Matrix6<f64>> {
    (spd3(100.0), spd3(1.0), sym3(3.0)).prop_map(|(a, c, b)| {
        let mut k = Matrix6::zeros();
        k.fixed_view_mut::<3, 3>(0, 0).copy_from(&a);
        k.fixed_view_mut::<3, 3>(3, 3).copy_from(&c);
        k.fixed_view_mut::<3, 3>(0, 3).copy_from(&b);
        k.fixed_view_mut::<3, 3>(3, 0).copy_from(&b);
        k
    })
}

fn coupling_asymmetry(k: &Matrix6<f64>) -> f64 {
    let b = k.fixed_view::<3, 3>(0, 3);
    (b - b.transpose()).norm()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// A stiffness built with a known centre c (symmetric coupling there), seen from another point, returns c;
    /// the coupling block is symmetric at the computed point (checked through screw-core's own transport).
    #[test]
    fn known_centre_is_recovered(k_c in stiffness_with_centre(), c in strategies::point3(), p in strategies::point3()) {
        let seen = Stiffness::new(k_c, c).at(p);
        let cc = centre_of_compliance(&seen).unwrap();
        prop_assert!((cc.point - c).norm() < 1e-8, "{} vs {}", cc.point, c);
        let at = Stiffness::new(seen.matrix, p).at(cc.point);
        prop_assert!(coupling_asymmetry(&at.matrix) < 1e-9 * at.matrix.norm());
        prop_assert!((cc.coupling - k_c.fixed_view::<3, 3>(0, 3)).norm() < 1e-8 * k_c.norm());
    }

    /// For an arbitrary symmetric stiffness with positive definite translational block, the centre exists and
    /// the coupling there is symmetric; the principal axes diagonalise the compliance blocks there, so a force
    /// along a translational axis translates the reference point along that axis.
    #[test]
    fn coupling_is_symmetric_at_centre(k_c in stiffness_with_centre(), skew_part in strategies::vector3(5.0), p in strategies::point3()) {
        // Add an antisymmetric part to the coupling: the centre moves away from p.
        let mut k = k_c;
        let s = screw_core::skew(&skew_part);
        let b = k.fixed_view::<3, 3>(0, 3) + s;
        k.fixed_view_mut::<3, 3>(0, 3).copy_from(&b);
        k.fixed_view_mut::<3, 3>(3, 0).copy_from(&b.transpose());
        let cc = centre_of_compliance(&Stiffness::new(k, p)).unwrap();
        let at = Stiffness::new(k, p).at(cc.point);
        prop_assert!(coupling_asymmetry(&at.matrix) < 1e-9 * at.matrix.norm());
        let comp = at.try_inverse().unwrap();
        for i in 0..3 {
            let axis: Vector3<f64> = cc.translational_axes.column(i).into();
            let t = comp.twist(&Wrench::new(axis, Vector3::zeros(), cc.point));
            prop_assert!(t.linear.cross(&axis).norm() < 1e-9 * t.linear.norm());
            prop_assert!((t.linear.dot(&axis) - cc.translational_compliances[i]).abs() < 1e-9);
            let axis: Vector3<f64> = cc.rotational_axes.column(i).into();
            let t = comp.twist(&Wrench::new(Vector3::zeros(), axis, cc.point));
            prop_assert!(t.angular.cross(&axis).norm() < 1e-9 * t.angular.norm());
        }
        prop_assert!((cc.translational_axes.determinant() - 1.0).abs() < 1e-9);
    }
}

/// §VI applied to the family of eq. 15: at `H_v` the centre of compliance is `p_v`, the principal axes of
/// translational compliance are the columns of `R_t` (compliances `1/γ_it`), those of rotational compliance
/// the columns of `R_v` (compliances `1/(λ_j + λ_k)`).
#[test]
fn family_at_virtual_frame_has_centre_p_v() {
    let r_t = Rotation3::from_euler_angles(0.3, -0.4, 1.1);
    let c = SpatialCompliance::new(
        r_t,
        Vector3::new(100.0, 200.0, 400.0),
        Vector3::new(5.0, 3.0, 1.0),
    )
    .unwrap();
    let h_v = Isometry3::new(Vector3::new(0.4, -0.1, 0.7), Vector3::new(-0.2, 0.5, 0.3));
    let k = c
        .stiffness(&h_v, &h_v)
        .unwrap()
        .at(Point3::new(-1.0, 2.0, 0.5));
    let cc = centre_of_compliance(&k).unwrap();
    assert!((cc.point.coords - h_v.translation.vector).norm() < 1e-10);
    assert!(cc.coupling.norm() < 1e-9);
    // Ascending compliance = descending stiffness: 1/400, 1/200, 1/100 along e_3t, e_2t, e_1t.
    assert!(
        (cc.translational_compliances - Vector3::new(1.0 / 400.0, 1.0 / 200.0, 1.0 / 100.0)).norm()
            < 1e-12
    );
    let rt = r_t.matrix();
    for (k_axis, t_col) in [(0usize, 2usize), (1, 1), (2, 0)] {
        let dot = cc
            .translational_axes
            .column(k_axis)
            .dot(&rt.column(t_col))
            .abs();
        assert!((dot - 1.0).abs() < 1e-9);
    }
    // Rotational stiffnesses (λ2+λ3, λ3+λ1, λ1+λ2) = (4, 6, 8) about e_1v, e_2v, e_3v.
    assert!(
        (cc.rotational_compliances - Vector3::new(1.0 / 8.0, 1.0 / 6.0, 1.0 / 4.0)).norm() < 1e-12
    );
    let rv = h_v.rotation.to_rotation_matrix().into_inner();
    for (k_axis, v_col) in [(0usize, 2usize), (1, 1), (2, 0)] {
        let dot = cc
            .rotational_axes
            .column(k_axis)
            .dot(&rv.column(v_col))
            .abs();
        assert!((dot - 1.0).abs() < 1e-9);
    }
}

#[test]
fn degenerate_stiffnesses_are_typed_errors() {
    // tr(A) = 1 is an eigenvalue of A = diag(1, 0, 0): the centre is not unique.
    let mut k = Matrix6::identity();
    k[(1, 1)] = 0.0;
    k[(2, 2)] = 0.0;
    k[(0, 4)] = 0.3;
    k[(4, 0)] = 0.3;
    assert_eq!(
        centre_of_compliance(&Stiffness::new(k, Point3::origin())),
        Err(ImpedanceError::NoUniqueCentre {
            trace: 1.0,
            eigenvalue: 1.0
        })
    );
    // Indefinite A = diag(1, −1, 0): tr = 0 = eigenvalue.
    let k = Matrix6::from_diagonal(&nalgebra::Vector6::new(1.0, -1.0, 0.0, 1.0, 1.0, 1.0));
    assert!(matches!(
        centre_of_compliance(&Stiffness::new(k, Point3::origin())),
        Err(ImpedanceError::NoUniqueCentre { .. })
    ));
    // The zero stiffness.
    assert!(matches!(
        centre_of_compliance(&Stiffness::new(Matrix6::zeros(), Point3::origin())),
        Err(ImpedanceError::NoUniqueCentre { .. })
    ));
    // Not symmetric.
    let mut k = Matrix6::identity();
    k[(0, 5)] = 1.0;
    assert!(matches!(
        centre_of_compliance(&Stiffness::new(k, Point3::origin())),
        Err(ImpedanceError::NotSymmetric { .. })
    ));
    // A centre exists but there is no compliance (rotational block zero).
    let k = Matrix6::from_diagonal(&nalgebra::Vector6::new(1.0, 2.0, 3.0, 0.0, 0.0, 0.0));
    assert!(matches!(
        centre_of_compliance(&Stiffness::new(k, Point3::origin())),
        Err(ImpedanceError::Singular {
            what: "stiffness",
            ..
        })
    ));
    // Non-finite.
    let mut k = Matrix6::identity();
    k[(2, 2)] = f64::NAN;
    assert_eq!(
        centre_of_compliance(&Stiffness::new(k, Point3::origin())),
        Err(ImpedanceError::NonFinite { what: "stiffness" })
    );
}
