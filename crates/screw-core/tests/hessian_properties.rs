//! The kinematic Hessian `H[:, i, j] = ∂J_i/∂q_j`: central finite differences of the Jacobian on random chains
//! (DH and arbitrary axes, prismatic joints, tool offsets and points), its invariants (the linear rows are the
//! symmetric second derivative of the tool point, the angular rows carry the Lie bracket of the joint axes),
//! and its refusals.
use nalgebra::{Matrix6xX, Point3};
use proptest::prelude::*;
use screw_core::strategies::chain_posture_point;
use screw_core::{hessian_column, JointKind, ScrewError, SerialChain};

fn puma() -> SerialChain {
    let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
    let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
    let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
    SerialChain::from_dh(&d, &a, &alpha).unwrap()
}

/// `∂J/∂q_j` by central differences of the analytic Jacobian, step `h`.
fn fd_hessian(arm: &SerialChain, q: &[f64], p: &Point3<f64>, h: f64) -> Vec<Matrix6xX<f64>> {
    (0..q.len())
        .map(|j| {
            let (mut qp, mut qm) = (q.to_vec(), q.to_vec());
            qp[j] += h;
            qm[j] -= h;
            (arm.jacobian(&qp, p).unwrap() - arm.jacobian(&qm, p).unwrap()) / (2.0 * h)
        })
        .collect()
}

/// `max |a − b| / max(1, max |b|)` over all matrices.
fn rel_err(a: &[Matrix6xX<f64>], b: &[Matrix6xX<f64>]) -> f64 {
    let scale = b.iter().fold(1.0f64, |s, m| s.max(m.amax()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |e, (x, y)| e.max((x - y).amax()))
        / scale
}

#[test]
fn puma_hessian_matches_central_differences_at_the_paper_posture() {
    let arm = puma();
    let q = [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians);
    for p in [Point3::origin(), Point3::new(0.05, -0.02, 0.1)] {
        let h = arm.jacobian_hessian(&q, &p).unwrap();
        let fd = fd_hessian(&arm, &q, &p, 1e-5);
        let e = rel_err(&h, &fd);
        assert!(e <= 1e-7, "relative error {e:e}");
        // The step halves, the (second-order) difference error quarters: the check can fail.
        let fd2 = fd_hessian(&arm, &q, &p, 2e-3);
        assert!(
            rel_err(&h, &fd2) > 1e-7,
            "a coarse step must show its truncation error"
        );
    }
}

#[test]
fn a_prismatic_joint_has_no_hessian_entries_of_its_own() {
    // PRP chain: the Jacobian column of a prismatic joint depends only on the upstream rotations.
    let arm = SerialChain::from_dh_with(
        &[0.1, 0.2, 0.3],
        &[0.4, 0.0, 0.2],
        &[0.3, -0.7, 0.2],
        &screw_core::DhOptions {
            joint_kinds: Some(vec![
                JointKind::Prismatic,
                JointKind::Revolute,
                JointKind::Prismatic,
            ]),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(arm.joints()[0].kind, JointKind::Prismatic);
    let q = [0.2, 0.9, 0.1];
    let h = arm
        .jacobian_hessian(&q, &Point3::new(0.0, 0.1, 0.0))
        .unwrap();
    for (j, hj) in h.iter().enumerate() {
        for i in 0..3 {
            let prismatic = |k: usize| k != 1;
            // A prismatic joint j translates everything downstream of it: columns i > j do not change …
            // … and a prismatic column [z_i; 0] turns only with upstream rotations (j < i).
            if (prismatic(j) && i > j) || (prismatic(i) && j >= i) {
                assert_eq!(hj.column(i).amax(), 0.0, "dJ_{i}/dq_{j}");
            }
        }
    }
    // But the prismatic joint 2 moves the tool point, so the revolute column 1 changes with it.
    assert!(h[2].column(1).amax() > 0.1);
    assert!(h[1].column(2).amax() > 0.1);
    assert!(rel_err(&h, &fd_hessian(&arm, &q, &Point3::new(0.0, 0.1, 0.0), 1e-5)) < 1e-7);
}

#[test]
fn bad_buffers_and_postures_are_refused() {
    let arm = puma();
    let q = [0.1; 6];
    let p = Point3::origin();
    let mut j = Matrix6xX::zeros(6);
    let mut h = vec![Matrix6xX::zeros(6); 5];
    assert_eq!(
        arm.jacobian_hessian_into(&q, &p, &mut j, &mut h),
        Err(ScrewError::DimensionMismatch {
            what: "hessian matrices",
            expected: 6,
            found: 5
        })
    );
    let mut h = vec![Matrix6xX::zeros(6); 6];
    h[3] = Matrix6xX::zeros(4);
    assert_eq!(
        arm.jacobian_hessian_into(&q, &p, &mut j, &mut h),
        Err(ScrewError::DimensionMismatch {
            what: "hessian columns",
            expected: 6,
            found: 4
        })
    );
    assert_eq!(
        arm.jacobian_hessian(&[f64::NAN; 6], &p),
        Err(ScrewError::NonFinite { what: "q" })
    );
    assert!(matches!(
        arm.jacobian_hessian(&q[..5], &p),
        Err(ScrewError::DimensionMismatch { what: "q", .. })
    ));
    assert_eq!(
        arm.jacobian_hessian(&q, &Point3::new(f64::INFINITY, 0.0, 0.0)),
        Err(ScrewError::NonFinite { what: "point" })
    );
    // Finite Jacobian entries whose cross products overflow are refused, not returned as inf.
    let mut big = Matrix6xX::zeros(1);
    big.set_column(
        0,
        &nalgebra::Vector6::new(f64::MAX, -f64::MAX, f64::MAX, 1.0, 1.0, 1.0),
    );
    let mut hb = vec![Matrix6xX::zeros(1)];
    assert_eq!(
        screw_core::hessian_from_jacobian_into(&big, &mut hb),
        Err(ScrewError::NonFinite {
            what: "hessian (overflow)"
        })
    );
    // Out-of-range indices of the one-column formula are zero, not a panic.
    let jac = arm.jacobian(&q, &p).unwrap();
    assert_eq!(hessian_column(&jac, 6, 0).amax(), 0.0);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// ≤ 1e-7 relative to central differences of the Jacobian, on random chains of up to 7 joints.
    #[test]
    fn hessian_matches_central_differences((arm, q, p) in chain_posture_point(7)) {
        let h = arm.jacobian_hessian(&q, &p).unwrap();
        let e = rel_err(&h, &fd_hessian(&arm, &q, &p, 1e-5));
        prop_assert!(e <= 1e-7, "relative error {:e}", e);
    }

    /// The linear rows are `∂²P/∂q_i∂q_j`: symmetric in `(i, j)`. The angular rows are zero for `j ≥ i` and
    /// `∂b_i/∂q_j − ∂b_j/∂q_i = b_j × b_i` for `j < i` (the Lie bracket of the joint axes).
    #[test]
    fn linear_rows_are_symmetric_and_angular_rows_are_the_bracket((arm, q, p) in chain_posture_point(7)) {
        let h = arm.jacobian_hessian(&q, &p).unwrap();
        let jac = arm.jacobian(&q, &p).unwrap();
        let n = q.len();
        let scale = h.iter().fold(1.0f64, |s, m| s.max(m.amax()));
        for i in 0..n {
            for j in 0..n {
                let hij = h[j].column(i);
                let hji = h[i].column(j);
                let lin = (hij.fixed_rows::<3>(0) - hji.fixed_rows::<3>(0)).amax();
                prop_assert!(lin <= 1e-12 * scale, "linear rows not symmetric at ({}, {}): {:e}", i, j, lin);
                if j >= i {
                    prop_assert_eq!(hij.fixed_rows::<3>(3).amax(), 0.0);
                } else {
                    let b_i = jac.fixed_view::<3, 1>(3, i);
                    let b_j = jac.fixed_view::<3, 1>(3, j);
                    let bracket = b_j.cross(&b_i);
                    let d = (hij.fixed_rows::<3>(3) - hji.fixed_rows::<3>(3) - bracket).amax();
                    prop_assert!(d <= 1e-12 * scale, "bracket at ({}, {}): {:e}", i, j, d);
                }
            }
        }
    }
}
