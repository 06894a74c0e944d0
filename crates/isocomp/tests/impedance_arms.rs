//! The controller for real arms: null space (no tool wrench, no work along task motions), task-space inertia
//! and the damping designs, the three orientation laws (finite-difference stiffness, frame invariance), SPD
//! interpolation, the energy tank, and, at controller level, frame invariance and closed-loop passivity.

use isocomp::examples;
use isocomp::impedance::*;
use nalgebra::{
    DMatrix, DVector, Isometry3, Matrix3, Matrix6, Matrix6xX, Point3, Rotation3, Translation3,
    UnitQuaternion, Vector3, Vector6,
};
use proptest::prelude::*;
use screw_core::{strategies, Joint, SerialChain, Twist, Wrench};

fn rotation() -> impl Strategy<Value = Rotation3<f64>> {
    strategies::pose().prop_map(|p| p.rotation.to_rotation_matrix())
}

fn compliance() -> impl Strategy<Value = SpatialCompliance> {
    (
        rotation(),
        prop::array::uniform3(50.0..1000.0f64),
        prop::array::uniform3(1.0..30.0f64),
    )
        .prop_map(|(r, g, l)| {
            SpatialCompliance::new(r, Vector3::from(g), Vector3::from(l)).expect("valid")
        })
}

fn damping() -> impl Strategy<Value = SpatialDamping> {
    (
        rotation(),
        prop::array::uniform3(1.0..50.0f64),
        prop::array::uniform3(0.1..5.0f64),
    )
        .prop_map(|(r, g, l)| {
            SpatialDamping::new(r, Vector3::from(g), Vector3::from(l)).expect("valid")
        })
}

/// A random SPD `n × n` joint-space inertia `A Aᵀ + 0.1 I`.
fn inertia(n: usize) -> impl Strategy<Value = DMatrix<f64>> {
    prop::collection::vec(-1.0..1.0f64, n * n).prop_map(move |v| {
        let a = DMatrix::from_column_slice(n, n, &v);
        &a * a.transpose() + DMatrix::identity(n, n) * 0.1
    })
}

fn spd3() -> impl Strategy<Value = Matrix3<f64>> {
    prop::collection::vec(-1.0..1.0f64, 9).prop_map(|v| {
        let a = Matrix3::from_column_slice(&v);
        (a * a.transpose() + Matrix3::identity() * 0.2) * 10.0
    })
}

fn arm7() -> impl Strategy<Value = (SerialChain, Vec<f64>)> {
    strategies::chain_and_posture_away_from_singularity(7, 1e3)
}

fn input<'a>(q: &'a [f64], qdot: &'a [f64], v: MovingFrame) -> ControlInput<'a> {
    ControlInput {
        q,
        qdot,
        virtual_frame: v,
        sensed_wrench: Wrench::zero(Point3::origin()),
        gravity_compensation: None,
        friction_compensation: None,
    }
}

/// `J^{#ᵀ} = Λ J M⁻¹` (or `(J Jᵀ)⁻¹ J`), unregularised, computed independently with nalgebra's inverses.
fn jsharp_t(j: &Matrix6xX<f64>, m: Option<&DMatrix<f64>>) -> DMatrix<f64> {
    let jd = DMatrix::from_column_slice(6, j.ncols(), j.as_slice());
    let minv = m
        .map(|m| m.clone().try_inverse().unwrap())
        .unwrap_or_else(|| DMatrix::identity(j.ncols(), j.ncols()));
    let a = &jd * &minv * jd.transpose();
    a.try_inverse().unwrap() * jd * minv
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// The null-space torque exerts no tool wrench (`J^{#ᵀ} τ_ns = 0`) and does no work along task motions
    /// (`q̇ = J^# V`), for the kinematic and the dynamically consistent inverse.
    #[test]
    fn null_space_torque_is_invisible_to_the_task(
        (arm, q) in arm7(), m in inertia(7), c in compliance(),
        k in prop::collection::vec(0.0..100.0f64, 7), d in prop::collection::vec(0.0..10.0f64, 7),
        qdot in prop::collection::vec(-1.0..1.0f64, 7), v in prop::array::uniform6(-1.0..1.0f64),
        dq in prop::collection::vec(-0.5..0.5f64, 7),
    ) {
        let rest: Vec<f64> = q.iter().zip(&dq).map(|(a, b)| a + b).collect();
        let h_v = arm.base_from_tip(&q).unwrap();
        let base = ImpedanceController::new(arm.clone(), c, DampingLaw::None, 1.0).unwrap();
        let ns = NullSpaceTask::new(rest, k, d).unwrap();
        let ctl = ArmImpedanceController::new(base, Some(ns), None, 0.0).unwrap();
        let mut ws = ctl.workspace();
        let mut tau = [0.0; 7];
        for mm in [None, Some(&m)] {
            ctl.torque_into(&input(&q, &qdot, MovingFrame::at_rest(h_v)), mm, &mut ws, &mut tau).unwrap();
            let tns = ws.null_space_torque().clone();
            let jst = jsharp_t(ws.jacobian(), mm);
            let scale = 1.0 + tns.norm() * jst.norm();
            prop_assert!((&jst * &tns).norm() < 1e-9 * scale, "tool wrench {}", &jst * &tns);
            // A task motion q̇ = J^# V:
            let qd_task = jst.transpose() * DVector::from_column_slice(&v);
            prop_assert!(qd_task.dot(&tns).abs() < 1e-9 * scale * (1.0 + qd_task.norm()));
            // The projector function is the same map.
            let p = null_space_projector(ws.jacobian(), mm, 0.0).unwrap();
            let mut tau0 = DVector::zeros(7);
            for i in 0..7 {
                tau0[i] = -ctl.null_space().unwrap().stiffness()[i] * (q[i] - ctl.null_space().unwrap().rest()[i])
                    - ctl.null_space().unwrap().damping()[i] * qdot[i];
            }
            prop_assert!((p * tau0 - &tns).norm() < 1e-9 * (1.0 + tns.norm()));
        }
    }

    /// `Λ (J M⁻¹ Jᵀ) = I` with `ρ_rel = 0`; with `ρ_rel > 0` the eigenvalues of `Λ` are bounded by `1/min(P)`.
    #[test]
    fn task_space_inertia_inverts_and_is_bounded((arm, q) in arm7(), m in inertia(7), rho in 1e-6..1e-2f64) {
        let j = arm.jacobian(&q, &Point3::origin()).unwrap();
        let l = task_space_inertia(&j, &m, 0.0).unwrap();
        let jd = DMatrix::from_column_slice(6, 7, j.as_slice());
        let a = &jd * m.clone().try_inverse().unwrap() * jd.transpose();
        let a6 = Matrix6::from_column_slice(a.as_slice());
        prop_assert!((l * a6 - Matrix6::identity()).norm() < 1e-7 * (1.0 + (l.norm() * a6.norm())));
        let lr = task_space_inertia(&j, &m, rho).unwrap();
        let (tv, tw) = (a6.fixed_view::<3, 3>(0, 0).trace() / 3.0, a6.fixed_view::<3, 3>(3, 3).trace() / 3.0);
        let bound = 1.0 / (rho * tv.min(tw));
        prop_assert!(lr.symmetric_eigenvalues().max() <= bound * (1.0 + 1e-9));
        prop_assert!(lr.symmetric_eigenvalues().min() > 0.0);
    }

    /// Double diagonalisation: `Φᵀ Λ Φ = I`, `Φᵀ K Φ = diag(ω²)`, `Φᵀ D Φ = diag(2 ζ_i ω_i)`; the constant-ratio
    /// design is symmetric positive definite and equals it for commuting `K`, `Λ`.
    #[test]
    fn damping_designs_decouple(k in strategies::spd_matrix6(), l in strategies::spd_matrix6(),
                                z in prop::array::uniform6(0.2..2.0f64), zc in 0.2..2.0f64,
                                dk in prop::array::uniform6(1.0..100.0f64), dl in prop::array::uniform6(0.1..5.0f64)) {
        let k = k * 100.0;
        let zeta = Vector6::from(z);
        let d = damping_double_diagonalization(&k, &l, &zeta).unwrap();
        let phi = d.modes;
        let w = d.natural_frequencies;
        let tol = 1e-8;
        prop_assert!((phi.transpose() * l * phi - Matrix6::identity()).norm() < tol);
        prop_assert!((phi.transpose() * k * phi - Matrix6::from_diagonal(&w.map(|x| x * x))).norm() < tol * k.norm());
        let expect = Matrix6::from_diagonal(&Vector6::from_fn(|i, _| 2.0 * zeta[i] * w[i]));
        prop_assert!((phi.transpose() * d.matrix * phi - expect).norm() < tol * (1.0 + expect.norm()));
        for i in 1..6 { prop_assert!(w[i] >= w[i - 1]); }
        let c = damping_constant_ratio(&k, &l, zc).unwrap();
        prop_assert!(c.symmetric_eigenvalues().min() > 0.0);
        let (kd, ld) = (Matrix6::from_diagonal(&Vector6::from(dk)), Matrix6::from_diagonal(&Vector6::from(dl)));
        let a = damping_constant_ratio(&kd, &ld, zc).unwrap();
        let b = damping_double_diagonalization(&kd, &ld, &Vector6::repeat(zc)).unwrap().matrix;
        prop_assert!((a - b).norm() < 1e-9 * a.norm());
    }

    /// The three orientation laws: the closed-form stiffness is `−∂τ/∂δ` (central differences, bound by the
    /// difference of two step sizes), away from the cut locus `θ = π` of (b) and (c).
    #[test]
    fn orientation_stiffness_matches_finite_differences(
        r_v in rotation(), axis in strategies::unit_vector3(), theta in 0.0..3.0f64,
        l in prop::array::uniform3(1.0..10.0f64), k in spd3(),
    ) {
        let r_r = Rotation3::from_scaled_axis(axis * theta) * r_v;
        for law in [
            OrientationLaw::geometric(Vector3::from(l)).unwrap(),
            OrientationLaw::quaternion_vector(k).unwrap(),
            OrientationLaw::rotation_vector(k).unwrap(),
        ] {
            let s = law.stiffness(&r_r, &r_v).unwrap();
            let fd = |h: f64| Matrix3::from_fn(|i, j| {
                let e = Vector3::ith(j, h);
                let tp = law.restoring_torque(&(Rotation3::from_scaled_axis(e) * r_r), &r_v).unwrap();
                let tm = law.restoring_torque(&(Rotation3::from_scaled_axis(-e) * r_r), &r_v).unwrap();
                -(tp[i] - tm[i]) / (2.0 * h)
            });
            let (f1, f2) = (fd(1e-4), fd(2e-4));
            // Central differences err by O(h²): |fd(h) − exact| ≈ |fd(2h) − fd(h)| / 3; rounding adds ε|τ|/h.
            let tau = law.restoring_torque(&r_r, &r_v).unwrap().norm() + s.norm();
            let bound = (f2 - f1).norm() + 1e-10 * tau / 1e-4;
            prop_assert!((f1 - s).norm() <= bound, "{law:?}: analytic {s} fd {f1} bound {bound:e}");
        }
    }

    /// (a) is frame-invariant: moving both frames by a rotation `σ` rotates the torque by `σ`. (b) and (c) with
    /// an anisotropic base-axes `K` are not.
    #[test]
    fn geometric_orientation_spring_is_frame_invariant(
        r_v in rotation(), axis in strategies::unit_vector3(), theta in 0.1..3.0f64,
        sigma in rotation(), l in prop::array::uniform3(1.0..10.0f64),
    ) {
        let r_r = Rotation3::from_scaled_axis(axis * theta) * r_v;
        let a = OrientationLaw::geometric(Vector3::from(l)).unwrap();
        let t = a.restoring_torque(&r_r, &r_v).unwrap();
        let t2 = a.restoring_torque(&(sigma * r_r), &(sigma * r_v)).unwrap();
        prop_assert!((t2 - sigma * t).norm() < 1e-10 * (1.0 + t.norm()));
    }

    /// SPD interpolation: SPD for every `s`, the end points at `s = 0, 1`, `det K(s) = det K₀^(1−s) det K₁^s`;
    /// the affine-invariant path commutes with congruence `K ↦ A K Aᵀ`.
    #[test]
    fn spd_interpolation_properties(k0 in spd3(), k1 in spd3(), s in 0.0..1.0f64, a in spd3()) {
        for m in [SpdInterpolation::LogEuclidean, SpdInterpolation::AffineInvariant] {
            let ks = spd_interpolate(&k0, &k1, s, m).unwrap();
            prop_assert!(ks.symmetric_eigenvalues().min() > 0.0);
            let ld = (1.0 - s) * k0.determinant().ln() + s * k1.determinant().ln();
            prop_assert!((ks.determinant().ln() - ld).abs() < 1e-8 * (1.0 + ld.abs()));
            prop_assert!((spd_interpolate(&k0, &k1, 0.0, m).unwrap() - k0).norm() < 1e-9 * k0.norm());
            prop_assert!((spd_interpolate(&k0, &k1, 1.0, m).unwrap() - k1).norm() < 1e-9 * k1.norm());
        }
        let lhs = spd_interpolate(&(a * k0 * a.transpose()), &(a * k1 * a.transpose()), s, SpdInterpolation::AffineInvariant).unwrap();
        let rhs = a * spd_interpolate(&k0, &k1, s, SpdInterpolation::AffineInvariant).unwrap() * a.transpose();
        prop_assert!((lhs - rhs).norm() < 1e-8 * rhs.norm());
    }

    /// The tank never goes below `T_min ≥ 0`, and with no external work (fixed poses, stiffness changes only)
    /// the stored plus tank energy never increases.
    #[test]
    fn energy_tank_keeps_variable_stiffness_passive(
        h_r in strategies::pose(), h_v in strategies::pose(), cs in prop::collection::vec(compliance(), 2..12),
        t0 in 0.0..5.0f64, s in prop::collection::vec(0.0..1.0f64, 12),
    ) {
        let h_r = Isometry3::from_parts(Translation3::from(h_v.translation.vector + (h_r.translation.vector * 0.01)), h_r.rotation);
        let mut tank = EnergyTank::new(t0, 0.0, 10.0).unwrap();
        let mut current = cs[0];
        let mut total = current.stored_energy(&h_r, &h_v).unwrap() + tank.energy();
        for (next, s) in cs[1..].iter().zip(&s) {
            let target = current.interpolate(next, *s, SpdInterpolation::LogEuclidean);
            let Ok(target) = target else { continue };
            let dv = target.stored_energy(&h_r, &h_v).unwrap() - current.stored_energy(&h_r, &h_v).unwrap();
            if tank.request(dv) { current = target; }
            prop_assert!(tank.energy() >= 0.0);
            let now = current.stored_energy(&h_r, &h_v).unwrap() + tank.energy();
            prop_assert!(now <= total + 1e-9 * (1.0 + total.abs()), "{now} > {total}");
            total = now;
        }
    }

    /// Controller-level frame invariance: moving the base, `H_v`, and the spatial parameters by one rigid
    /// motion `σ` leaves every joint torque unchanged (eq. 41 with spatial damping, inertia-aware damping and
    /// the null space).
    #[test]
    fn controller_is_frame_invariant(
        (arm, q) in arm7(), m in inertia(7), c in compliance(), d in damping(), sigma in strategies::pose(),
        qdot in prop::collection::vec(-1.0..1.0f64, 7), off in strategies::pose(), w in strategies::wrench(),
    ) {
        let off = Isometry3::from_parts(Translation3::from(off.translation.vector * 0.05), UnitQuaternion::from_scaled_axis(off.rotation.scaled_axis() * 0.1));
        let h_v = arm.base_from_tip(&q).unwrap() * off;
        let v = MovingFrame::new(h_v, Twist::new(Vector3::new(0.1, 0.0, -0.2), Vector3::new(0.0, 0.3, 0.1), Point3::origin()));
        let make = |arm: SerialChain, c: SpatialCompliance, d: SpatialDamping| {
            let base = ImpedanceController::new(arm, c, DampingLaw::Spatial(d), 1.5).unwrap();
            let ns = NullSpaceTask::new(q.clone(), vec![20.0; 7], vec![2.0; 7]).unwrap();
            ArmImpedanceController::new(base, Some(ns), Some(TaskDamping::DoubleDiagonalization(Vector6::new(1.0, 0.9, 0.8, 1.1, 1.2, 0.7))), DEFAULT_REGULARISATION).unwrap()
        };
        let mut joints: Vec<Joint> = arm.joints().to_vec();
        joints[0].origin = sigma * joints[0].origin;
        let moved = SerialChain::new(joints, *arm.tip()).unwrap();
        let a = make(arm.clone(), c, d);
        let b = make(moved, c.moved_by(&sigma), d.moved_by(&sigma));
        let mut inp = input(&q, &qdot, v);
        inp.sensed_wrench = w;
        let ta = a.torque(&inp, Some(&m)).unwrap();
        let inp_b = ControlInput { virtual_frame: v.moved_by(&sigma), ..inp };
        let tb = b.torque(&inp_b, Some(&m)).unwrap();
        prop_assert!((&ta - &tb).norm() < 1e-7 * (1.0 + ta.norm()), "{ta} vs {tb}");
    }

    /// Closed-loop passivity: with `H_v` at rest, no external wrench and gravity compensated,
    /// `d(T + U)/dt = q̇ᵀ τ + dU/dt ≤ 0` (spatial damping, inertia-aware damping and a null-space damper),
    /// `dU/dt` by central differences of `U(L(q + t q̇))`.
    #[test]
    fn closed_loop_power_is_dissipative(
        (arm, q) in arm7(), m in inertia(7), c in compliance(), d in damping(),
        qdot in prop::collection::vec(-1.0..1.0f64, 7), off in strategies::pose(),
    ) {
        let off = Isometry3::from_parts(Translation3::from(off.translation.vector * 0.05), UnitQuaternion::from_scaled_axis(off.rotation.scaled_axis() * 0.2));
        let h_v = arm.base_from_tip(&q).unwrap() * off;
        let base = ImpedanceController::new(arm.clone(), c, DampingLaw::Spatial(d), 1.0).unwrap();
        let ns = NullSpaceTask::new(q.clone(), vec![0.0; 7], vec![3.0; 7]).unwrap();
        let ctl = ArmImpedanceController::new(base, Some(ns), Some(TaskDamping::ConstantRatio(0.8)), DEFAULT_REGULARISATION).unwrap();
        let tau = ctl.torque(&input(&q, &qdot, MovingFrame::at_rest(h_v)), Some(&m)).unwrap();
        let u = |t: f64| {
            let qt: Vec<f64> = q.iter().zip(&qdot).map(|(a, b)| a + t * b).collect();
            c.potential(&arm.base_from_tip(&qt).unwrap(), &h_v).unwrap()
        };
        let h = 1e-5;
        let du = (u(h) - u(-h)) / (2.0 * h);
        let err = ((u(2.0 * h) - u(-2.0 * h)) / (4.0 * h) - du).abs() + 1e-9 * (1.0 + u(0.0).abs()) / h;
        let power = DVector::from_column_slice(&qdot).dot(&tau) + du;
        prop_assert!(power <= err, "d(T + U)/dt = {power} > {err:e}");
    }
}

/// The measured discrepancies of the quaternion-vector law (b) at 30°, 90°, 150°: against the geometric spring
/// (a) and the rotation vector (c) with the same small-angle stiffness, and its frame dependence under a 90°
/// motion of the scene with an anisotropic base-axes `K`. Printed with `--nocapture`; the values are checked
/// against their closed forms.
#[test]
fn orientation_laws_compared_at_30_90_150_degrees() {
    let lambda = Vector3::new(6.0, 4.0, 2.0); // effective stiffnesses 6, 8, 10 N·m/rad
    let r_v = Rotation3::identity();
    let sigma = Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
    let a = OrientationLaw::matched(OrientationErrorKind::Geometric, lambda, &r_v).unwrap();
    let b = OrientationLaw::matched(OrientationErrorKind::QuaternionVector, lambda, &r_v).unwrap();
    let c = OrientationLaw::matched(OrientationErrorKind::RotationVector, lambda, &r_v).unwrap();
    let axis = Vector3::new(1.0, 1.0, 1.0).normalize();
    println!("angle  |tau_a|  |tau_b|  |tau_c|  |b-a|/|a|  frame discrepancy of b  of a");
    for deg in [30.0f64, 90.0, 150.0] {
        let th = deg.to_radians();
        // About a principal axis (z, stiffness 10): sin θ, 2 sin(θ/2), θ exactly.
        let r_z = Rotation3::from_axis_angle(&Vector3::z_axis(), th);
        let (ta, tb, tc) = (
            a.restoring_torque(&r_z, &r_v).unwrap(),
            b.restoring_torque(&r_z, &r_v).unwrap(),
            c.restoring_torque(&r_z, &r_v).unwrap(),
        );
        assert!((ta.norm() - 10.0 * th.sin()).abs() < 1e-12);
        assert!((tb.norm() - 20.0 * (th / 2.0).sin()).abs() < 1e-12);
        assert!((tc.norm() - 10.0 * th).abs() < 1e-12);
        // About a skew axis: frame dependence of (b) under σ, none for (a).
        let r_r = Rotation3::from_scaled_axis(axis * th);
        let t = b.restoring_torque(&r_r, &r_v).unwrap();
        let moved = b.restoring_torque(&(sigma * r_r), &(sigma * r_v)).unwrap();
        let disc_b = (moved - sigma * t).norm() / t.norm();
        let ta = a.restoring_torque(&r_r, &r_v).unwrap();
        let disc_a = (a.restoring_torque(&(sigma * r_r), &(sigma * r_v)).unwrap() - sigma * ta)
            .norm()
            / ta.norm();
        let vs_a = (t - ta).norm() / ta.norm();
        println!(
            "{deg:5.0}  {:7.3}  {:7.3}  {:7.3}  {vs_a:9.3}  {disc_b:22.3}  {disc_a:.1e}",
            ta.norm(),
            t.norm(),
            c.restoring_torque(&r_r, &r_v).unwrap().norm()
        );
        assert!(disc_a < 1e-12);
        assert!(
            disc_b > 0.05,
            "the base-axes K of (b) does not follow the scene"
        );
    }
}

/// Panda: the inertia-aware tick and the plain one agree with the documented formula assembled by hand.
#[test]
fn panda_tick_assembles_the_documented_terms() {
    let panda = examples::panda();
    let n = 7;
    let c = SpatialCompliance::new(
        Rotation3::identity(),
        Vector3::new(800.0, 700.0, 600.0),
        Vector3::new(20.0, 15.0, 10.0),
    )
    .unwrap();
    let base = ImpedanceController::new(panda.arm.clone(), c, DampingLaw::None, 1.0).unwrap();
    let zeta = Vector6::new(1.0, 0.9, 0.8, 1.1, 1.2, 0.7);
    let ns = NullSpaceTask::new(panda.q.clone(), vec![50.0; n], vec![5.0; n]).unwrap();
    let ctl = ArmImpedanceController::new(
        base.clone(),
        Some(ns),
        Some(TaskDamping::DoubleDiagonalization(zeta)),
        0.0,
    )
    .unwrap();
    let m = DMatrix::from_fn(n, n, |i, j| {
        if i == j {
            1.0 + 0.1 * i as f64
        } else {
            0.05 / (1.0 + (i + j) as f64)
        }
    });
    let mut q = panda.q.clone();
    q[2] += 0.2;
    q[0] -= 0.05;
    let qdot = [0.1, -0.2, 0.3, 0.0, 0.2, -0.1, 0.05];
    let h_v = panda.arm.base_from_tip(&panda.q).unwrap();
    let inp = input(&q, &qdot, MovingFrame::at_rest(h_v));
    let tau = ctl.torque(&inp, Some(&m)).unwrap();
    // By hand.
    let t41 = base.torque(&inp).unwrap();
    let j = panda.arm.jacobian(&q, &Point3::origin()).unwrap();
    let jd = DMatrix::from_column_slice(6, n, j.as_slice());
    let lam = task_space_inertia(&j, &m, 0.0).unwrap();
    let k0 = c.stiffness(&h_v, &h_v).unwrap().matrix;
    let d = damping_double_diagonalization(&k0, &lam, &zeta)
        .unwrap()
        .matrix;
    let v = &jd * DVector::from_column_slice(&qdot);
    let dd = DMatrix::from_column_slice(6, 6, d.as_slice());
    let tau0 = DVector::from_fn(n, |i, _| -50.0 * (q[i] - panda.q[i]) - 5.0 * qdot[i]);
    let proj = null_space_projector(&j, Some(&m), 0.0).unwrap();
    let expect = t41 - jd.transpose() * dd * v + proj * tau0;
    assert!(
        (&tau - &expect).norm() < 1e-9 * expect.norm(),
        "{tau} vs {expect}"
    );
}

#[test]
fn refusals() {
    let panda = examples::panda();
    let c = SpatialCompliance::new(
        Rotation3::identity(),
        Vector3::repeat(100.0),
        Vector3::new(3.0, 2.0, 1.0),
    )
    .unwrap();
    let base = ImpedanceController::new(panda.arm.clone(), c, DampingLaw::None, 1.0).unwrap();
    let td = Some(TaskDamping::ConstantRatio(1.0));
    assert_eq!(
        ArmImpedanceController::new(
            base.clone(),
            None,
            Some(TaskDamping::ConstantRatio(0.0)),
            1e-4
        )
        .unwrap_err(),
        ImpedanceError::NonPositive {
            what: "damping ratio",
            index: 0,
            value: 0.0
        }
    );
    assert!(matches!(
        ArmImpedanceController::new(base.clone(), None, None, -1.0),
        Err(ImpedanceError::Negative { .. })
    ));
    let short = NullSpaceTask::new(vec![0.0; 6], vec![1.0; 6], vec![1.0; 6]).unwrap();
    assert!(matches!(
        ArmImpedanceController::new(base.clone(), Some(short), None, 1e-4),
        Err(ImpedanceError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        NullSpaceTask::new(vec![0.0; 7], vec![-1.0; 7], vec![1.0; 7]),
        Err(ImpedanceError::Negative { .. })
    ));
    let ctl = ArmImpedanceController::new(base, None, td, 1e-4).unwrap();
    let q = panda.q.clone();
    let h_v = panda.arm.base_from_tip(&q).unwrap();
    let inp = input(&q, &[0.0; 7], MovingFrame::at_rest(h_v));
    assert_eq!(
        ctl.torque(&inp, None).unwrap_err(),
        ImpedanceError::InertiaRequired {
            what: "inertia-aware damping"
        }
    );
    let not_pd = -DMatrix::<f64>::identity(7, 7);
    assert!(matches!(
        ctl.torque(&inp, Some(&not_pd)),
        Err(ImpedanceError::NotPositiveDefinite { what: "M", .. })
    ));
    let mut asym = DMatrix::<f64>::identity(7, 7);
    asym[(0, 1)] = 0.5;
    assert!(matches!(
        ctl.torque(&inp, Some(&asym)),
        Err(ImpedanceError::NotSymmetric { what: "M", .. })
    ));
    assert!(matches!(
        ctl.torque(&inp, Some(&DMatrix::identity(6, 6))),
        Err(ImpedanceError::DimensionMismatch { what: "M rows", .. })
    ));
    let mut nan = DMatrix::<f64>::identity(7, 7);
    nan[(3, 3)] = f64::NAN;
    assert!(matches!(
        ctl.torque(&inp, Some(&nan)),
        Err(ImpedanceError::NonFinite { what: "M" })
    ));
    // A singular Jacobian with the raw inverse: Singular; regularised: a finite Λ.
    let j = Matrix6xX::from_fn(7, |r, c| {
        if r < 5 {
            ((r * 7 + c) as f64).sin()
        } else {
            0.0
        }
    });
    assert!(matches!(
        task_space_inertia(&j, &DMatrix::identity(7, 7), 0.0),
        Err(ImpedanceError::Singular { .. })
    ));
    assert!(task_space_inertia(&j, &DMatrix::identity(7, 7), 1e-4)
        .unwrap()
        .iter()
        .all(|x| x.is_finite()));
    assert!(matches!(
        spd_interpolate(
            &Matrix3::identity(),
            &Matrix3::identity(),
            1.5,
            SpdInterpolation::LogEuclidean
        ),
        Err(ImpedanceError::OutOfRange { .. })
    ));
    assert!(matches!(
        spd_interpolate(
            &-Matrix3::identity(),
            &Matrix3::identity(),
            0.5,
            SpdInterpolation::LogEuclidean
        ),
        Err(ImpedanceError::NotPositiveDefinite { .. })
    ));
    assert!(matches!(
        OrientationLaw::quaternion_vector(Matrix3::new(
            1.0, 2.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
        )),
        Err(ImpedanceError::NotSymmetric { .. })
    ));
    assert!(matches!(
        EnergyTank::new(-1.0, 0.0, 1.0),
        Err(ImpedanceError::OutOfRange { .. })
    ));
    assert!(matches!(
        EnergyTank::new(0.5, -0.1, 1.0),
        Err(ImpedanceError::Negative { .. })
    ));
    let mut tank = EnergyTank::new(0.5, 0.0, 1.0).unwrap();
    assert!(!tank.request(f64::NAN));
    assert_eq!(tank.energy(), 0.5);
}
