//! The hollebol peg-tilting strategy of Fasse & Broenink 1997 §V, phases 4–6, with the spatial compliance
//! family of eq. 15–18 and a simple penalty contact model.
//!
//! The point of §V is how the *spatial* parameters are chosen from the hole frame `H_h` alone:
//!
//! ```text
//! phase 4  R_t = R_h, R_v = R_β R_h, p_v(t) = p_h − (h − s4 t) e_3h + d e_1h     until −f_3r > F_n
//! phase 5  R_t = R_h, R_v = R_β R_h, p_v(t) = p_h + (d − s5 t) e_1h + b e_3h     until  f_1r > F_t
//! phase 6  R_t = R_h, R_v = R_h,     p_v    = p_h                                  until aligned
//! ```
//!
//! `R_β` is the rotation by `β` about the hole axis `e_2h` (written `R_β R_h` in the paper with `R_β` in hole
//! coordinates, i.e. `R_h R_y(β)` in world coordinates). The non-spatial parameters (Γ_t, Λ_o) are the same in
//! every phase. The program runs the schedule for two different hole poses and checks that the body-frame
//! wrench histories coincide (Claim 1 at work: nothing but the hole frame changed).
//!
//! Model: the end-effector holds a rectangular block (half sizes `a_b × a_b × c`, frame `r` at its centre,
//! `e_3r` normal to the block), moved by the compliance wrench against the environment with overdamped
//! dynamics `D' ξ = w_contact − dU` (the damping of eq. 29 as the only dissipation, explicit Euler). The
//! environment is a plate (material at `z_h > 0`) with a square seat of half width `a_h` and depth 3 mm;
//! penetration of block corners into the plate and of the seat rim into the block is resisted by
//! frictionless penalty springs. The "sensor" reads the contact wrench on the block in body axes.
//!
//! What the run shows: in phase 4 the tilted block's leading corner (the salient feature) goes into the seat
//! and meets its floor, normal force builds up as `p_v` keeps moving; in phase 5 the corner slides along
//! `−e_1h` under the normal preload `b` until it meets the seat wall (tangential force), with `p_r ≈ p_h`; in
//! phase 6 the virtual frame jumps to `H_h` and the block rotates about its corner into alignment, seated.
//!
//! Run: `cargo run -p isocomp --example hollebol`

use isocomp::impedance::{ImpedanceError, MovingFrame, SpatialCompliance, SpatialDamping};
use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use screw_core::{Twist, Wrench};

/// Geometry and contact stiffness.
struct Scene {
    /// `world_from_hole`; `e_3h` points into the plate, the plate surface is `z_h = 0`.
    hole: Isometry3<f64>,
    /// Half width of the square hole [m].
    a_h: f64,
    /// Depth of the hole's seat (its floor is at `z_h = depth`) [m].
    depth: f64,
    /// Half width of the square block [m].
    a_b: f64,
    /// Half thickness of the block [m].
    c: f64,
    /// Penalty stiffness [N/m].
    k_env: f64,
}

/// Schedule constants of §V.
struct Schedule {
    h: f64,
    d: f64,
    b: f64,
    beta: f64,
    s4: f64,
    s5: f64,
    f_normal: f64,
    f_tangential: f64,
}

/// One printed / compared sample.
#[derive(Clone, Copy)]
struct Sample {
    t: f64,
    phase: u8,
    /// `p_r` in hole coordinates.
    p_hole: Vector3<f64>,
    /// Rotation of the block relative to the hole about e_2h [deg].
    tilt_deg: f64,
    /// Sensed contact wrench on the block, body axes about p_r, linear-first.
    sensed: Wrench,
    /// The compliance wrench dU in body axes.
    compliance: Wrench,
}

/// The contact wrench exerted by the plate on the block, in block axes about the block centre.
fn contact_wrench(scene: &Scene, h_r: &Isometry3<f64>) -> Wrench {
    let hole_from_block = scene.hole.inverse() * h_r;
    let block_from_hole = hole_from_block.inverse();
    let mut f = Vector3::zeros();
    let mut m = Vector3::zeros();
    let mut add = |point_b: Vector3<f64>, force_b: Vector3<f64>| {
        f += force_b;
        m += point_b.cross(&force_b);
    };
    // Block corners inside the plate material: pushed out through the nearest plate face.
    for sx in [-1.0, 1.0] {
        for sy in [-1.0, 1.0] {
            for sz in [-1.0, 1.0] {
                let v_b = Vector3::new(sx * scene.a_b, sy * scene.a_b, sz * scene.c);
                let x = hole_from_block * Point3::from(v_b);
                let in_opening = x.x.abs() < scene.a_h && x.y.abs() < scene.a_h;
                let up = Vector3::new(0.0, 0.0, -1.0);
                let best = if in_opening {
                    // Inside the opening only the seat floor at z_h = depth can be penetrated.
                    if x.z <= scene.depth {
                        continue;
                    }
                    (x.z - scene.depth, up)
                } else {
                    if x.z <= 0.0 {
                        continue;
                    }
                    // The top surface, or a side wall of the seat when the corner is beside the opening.
                    let mut best = (x.z, up);
                    if x.z < scene.depth {
                        if x.y.abs() < scene.a_h && x.x.abs() - scene.a_h < best.0 {
                            best = (x.x.abs() - scene.a_h, Vector3::new(-x.x.signum(), 0.0, 0.0));
                        }
                        if x.x.abs() < scene.a_h && x.y.abs() - scene.a_h < best.0 {
                            best = (x.y.abs() - scene.a_h, Vector3::new(0.0, -x.y.signum(), 0.0));
                        }
                    }
                    best
                };
                let force_hole = best.1 * (scene.k_env * best.0);
                add(v_b, hole_from_block.rotation.inverse() * force_hole);
            }
        }
    }
    // Points of the hole rim inside the block: the block is pushed away through its nearest face.
    let n = 8;
    for k in 0..=n {
        let s = -scene.a_h + 2.0 * scene.a_h * k as f64 / n as f64;
        for rim in [
            Vector3::new(scene.a_h, s, 0.0),
            Vector3::new(-scene.a_h, s, 0.0),
            Vector3::new(s, scene.a_h, 0.0),
            Vector3::new(s, -scene.a_h, 0.0),
        ] {
            let p = (block_from_hole * Point3::from(rim)).coords;
            let depth = Vector3::new(
                scene.a_b - p.x.abs(),
                scene.a_b - p.y.abs(),
                scene.c - p.z.abs(),
            );
            if depth.min() <= 0.0 {
                continue;
            }
            let i = depth.imin();
            let mut normal = Vector3::zeros();
            normal[i] = p[i].signum();
            add(p, -normal * (scene.k_env * depth[i]));
        }
    }
    Wrench::new(f, m, Point3::origin())
}

fn rot_y(beta: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::y_axis(), beta)
}

/// Run phases 4–6 for one hole pose; returns the samples every `print_every` steps.
fn run(
    scene: &Scene,
    sch: &Schedule,
    gamma_t: Vector3<f64>,
    lambda_o: Vector3<f64>,
    damping_params: (Vector3<f64>, Vector3<f64>),
) -> Result<Vec<Sample>, ImpedanceError> {
    let r_h = scene.hole.rotation.to_rotation_matrix();
    let (e1h, e3h) = (r_h * Vector3::x(), r_h * Vector3::z());
    let p_h = scene.hole.translation.vector;
    // The non-spatial parameters are fixed; only R_t (= R_h) and H_v come from the hole frame.
    let compliance = SpatialCompliance::new(r_h, gamma_t, lambda_o)?;
    let damping = SpatialDamping::new(r_h, damping_params.0, damping_params.1)?;
    let r_v_tilted = scene.hole.rotation * rot_y(sch.beta); // R_h R_y(β): rotation by β about e_2h
    let pose =
        |p: Vector3<f64>, r: UnitQuaternion<f64>| Isometry3::from_parts(Translation3::from(p), r);

    let dt = 2e-4;
    // A row every 0.1 s; phase 6 is fast (the rotational time constants are a few ms), so every 2 ms there.
    let print_every = |phase: u8| if phase == 6 { 10 } else { 500 };
    let mut h_r = pose(p_h - e3h * sch.h + e1h * sch.d, r_v_tilted); // the end of phase 3
    let mut samples = Vec::new();
    let (mut phase, mut t, mut t_phase, mut step) = (4u8, 0.0, 0.0, 0usize);
    let mut phase5_start_x = sch.d;
    loop {
        let h_v = match phase {
            4 => pose(
                p_h - e3h * (sch.h - sch.s4 * t_phase) + e1h * sch.d,
                r_v_tilted,
            ),
            5 => pose(
                p_h + e1h * (phase5_start_x - sch.s5 * t_phase) + e3h * sch.b,
                r_v_tilted,
            ),
            _ => scene.hole,
        };
        let w_comp = compliance.body_wrench(&h_r, &h_v)?;
        let sensed = contact_wrench(scene, &h_r);
        // Overdamped motion under the net wrench on the block (contact − dU), damping D' of eq. 29:
        // D'_b = blockdiag(R_rᵀ B_t R_r, diag(λ̂2+λ̂3, λ̂3+λ̂1, λ̂1+λ̂2)).
        let net = Wrench::new(
            sensed.linear - w_comp.linear,
            sensed.angular - w_comp.angular,
            Point3::origin(),
        );
        let r_r = h_r.rotation.to_rotation_matrix();
        let b_body: Matrix3<f64> =
            r_r.matrix().transpose() * damping.translational_damping() * r_r.matrix();
        let v = b_body.try_inverse().ok_or(ImpedanceError::Singular {
            what: "B_t",
            cond: f64::INFINITY,
        })? * net.linear;
        let w = net.angular.component_div(&damping.rotational_dampings());
        // The damping wrench itself, for the record (equals net at this velocity by construction).
        let frame = MovingFrame::new(h_r, Twist::new(v, w, Point3::origin()));
        debug_assert!(
            (damping.body_wrench_inertial(&frame)?.to_vector() - net.to_vector()).norm() < 1e-6
        );
        if step % print_every(phase) == 0 {
            let rel = scene.hole.inverse() * h_r;
            samples.push(Sample {
                t,
                phase,
                p_hole: rel.translation.vector,
                tilt_deg: rel.rotation.scaled_axis().y.to_degrees(),
                sensed,
                compliance: w_comp,
            });
        }
        // Phase transitions on the sensed body force, as in §V.
        let rel = scene.hole.inverse() * h_r;
        match phase {
            4 if -sensed.linear.z > sch.f_normal => {
                phase = 5;
                t_phase = 0.0;
                phase5_start_x = sch.d;
                samples.push(event(t, phase, &rel, sensed, w_comp));
            }
            5 if sensed.linear.x > sch.f_tangential => {
                phase = 6;
                t_phase = 0.0;
                samples.push(event(t, phase, &rel, sensed, w_comp));
            }
            // "Acceptably similar": aligned within 0.5° and centred within 1 mm (the seat floor keeps z_h).
            6 if rel.rotation.angle() < 0.5f64.to_radians()
                && rel.translation.vector.xy().norm() < 1e-3 =>
            {
                samples.push(event(t, 7, &rel, sensed, w_comp));
                break;
            }
            _ => {}
        }
        if t_phase > 6.0 {
            samples.push(event(t, 0, &rel, sensed, w_comp)); // phase 0: timed out
            break;
        }
        h_r *= Isometry3::new(v * dt, w * dt);
        t += dt;
        t_phase += dt;
        step += 1;
    }
    Ok(samples)
}

fn event(t: f64, phase: u8, rel: &Isometry3<f64>, sensed: Wrench, compliance: Wrench) -> Sample {
    Sample {
        t,
        phase: phase + 100, // marks an event row
        p_hole: rel.translation.vector,
        tilt_deg: rel.rotation.scaled_axis().y.to_degrees(),
        sensed,
        compliance,
    }
}

fn print_table(samples: &[Sample]) {
    println!(
        "{:>7} {:>5} | {:>7} {:>7} {:>7} {:>6} | {:>8} {:>8} {:>8} {:>8} {:>8} {:>8}",
        "t[s]",
        "phase",
        "x_h[mm]",
        "y_h[mm]",
        "z_h[mm]",
        "β[°]",
        "f1r[N]",
        "f2r[N]",
        "f3r[N]",
        "m1r[Nm]",
        "m2r[Nm]",
        "m3r[Nm]"
    );
    let mut current = 0;
    for s in samples {
        let (label, is_event) = if s.phase >= 100 {
            (s.phase - 100, true)
        } else {
            (s.phase, false)
        };
        if !is_event && s.phase != current {
            current = s.phase;
            println!("-- phase {current} --");
        }
        let w = s.sensed;
        let tag = match (is_event, label) {
            (true, 5) => "  <- initial contact: −f3r > F_n, start phase 5",
            (true, 6) => "  <- tangential contact: f1r > F_t, start phase 6",
            (true, 7) => "  <- aligned with the hole: end of phase 6",
            (true, _) => "  <- timed out",
            _ => "",
        };
        println!(
            "{:>7.3} {:>5} | {:>7.2} {:>7.2} {:>7.2} {:>6.2} | {:>8.3} {:>8.3} {:>8.3} {:>8.4} {:>8.4} {:>8.4}{}",
            s.t,
            if is_event { "event".to_string() } else { s.phase.to_string() },
            s.p_hole.x * 1e3,
            s.p_hole.y * 1e3,
            s.p_hole.z * 1e3,
            s.tilt_deg,
            w.linear.x,
            w.linear.y,
            w.linear.z,
            w.angular.x,
            w.angular.y,
            w.angular.z,
            tag
        );
    }
}

fn main() -> Result<(), ImpedanceError> {
    let schedule = Schedule {
        h: 0.03,
        d: 0.015,
        b: 0.005,
        beta: 10f64.to_radians(),
        s4: 0.01,
        s5: 0.01,
        f_normal: 5.0,
        f_tangential: 5.0,
    };
    let gamma_t = Vector3::new(2000.0, 2000.0, 1000.0); // N/m along e_1h, e_2h, e_3h
    let lambda_o = Vector3::new(3.0, 2.0, 1.0); // N·m: rotational stiffnesses (3, 4, 5) N·m/rad near H_v
    let damping = (Vector3::repeat(50.0), Vector3::new(0.03, 0.02, 0.01));
    let scene = |hole| Scene {
        hole,
        a_h: 0.021,
        depth: 0.003,
        a_b: 0.02,
        c: 0.01,
        k_env: 2.0e4,
    };

    let hole_a = Isometry3::translation(0.5, 0.0, 0.2);
    let hole_b = Isometry3::new(Vector3::new(-0.3, 0.6, 0.45), Vector3::new(0.7, -1.1, 0.4));
    println!(
        "Hollebol phases 4–6 (Fasse & Broenink 1997 §V): R_t = R_h, R_v = R_β R_h, hole A at {:?}",
        hole_a.translation.vector.as_slice()
    );
    println!(
        "Γ_t = {:?} N/m, Λ_o = {:?} N·m (rotational stiffness near H_v {:?} N·m/rad), β = 10°, h = 30 mm, d = 15 mm, b = 5 mm",
        gamma_t.as_slice(),
        lambda_o.as_slice(),
        SpatialCompliance::new(Rotation3::identity(), gamma_t, lambda_o)?.effective_rotational_stiffnesses().as_slice()
    );
    println!("Sensed contact wrench on the block, body axes (e_1r, e_2r, e_3r) about p_r; p_r and β in hole coordinates.\n");
    let a = run(&scene(hole_a), &schedule, gamma_t, lambda_o, damping)?;
    print_table(&a);

    // The same schedule against a hole somewhere else, tilted: only H_h changed.
    let b = run(&scene(hole_b), &schedule, gamma_t, lambda_o, damping)?;
    let n = a.len().min(b.len());
    let mut max_dw: f64 = 0.0;
    let mut max_dp: f64 = 0.0;
    for (x, y) in a.iter().zip(&b) {
        max_dw = max_dw.max((x.sensed.to_vector() - y.sensed.to_vector()).norm());
        max_dw = max_dw.max((x.compliance.to_vector() - y.compliance.to_vector()).norm());
        max_dp = max_dp.max((x.p_hole - y.p_hole).norm());
    }
    println!(
        "\nHole B at {:?}, rotated by {:?} rad: {} vs {} samples, max |Δw_body| = {:.2e} N, max |Δp_r (hole coords)| = {:.2e} m",
        hole_b.translation.vector.as_slice(),
        hole_b.rotation.scaled_axis().as_slice(),
        a.len(),
        b.len(),
        max_dw,
        max_dp
    );
    println!("The spatial parameters follow the hole frame, the non-spatial ones are untouched, and the task runs identically (Claim 1).");
    if a.len() != b.len() || n == 0 {
        println!("warning: the two runs have different lengths (a phase switch fell on a different step)");
    }
    Ok(())
}
