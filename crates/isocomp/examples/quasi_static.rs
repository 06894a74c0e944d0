//! Verotti et al. 2016 §11.2, quasi-static: the PUMA example loaded by 0.2 N along x, y, z and 0.5 N m about x, y, z,
//! with and without the local-isotropy control `k_c`, solved as a nonlinear equilibrium
//! `(k_p + k_c)(q − q_e) = J(q)ᵀ w`; then a load sweep showing how far the isotropy holds as loads grow.
//!
//! Run: `cargo run -p isocomp --example quasi_static`
use isocomp::equilibrium::{linear_response, solve, EquilibriumParams};
use isocomp::mapping::JointStiffness;
use isocomp::synthesis::{synthesize, Arrangement, SynthesisParams, Target};
use nalgebra::{DMatrix, Point3, Vector3};
use screw_core::{SerialChain, Wrench};

const C_D: f64 = 2.0e-3;
const C_R: f64 = 1.7e-3;

fn puma() -> Result<SerialChain, screw_core::ScrewError> {
    let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
    let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
    let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
    SerialChain::from_dh(&d, &a, &alpha)
}

fn angle_deg(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    (a.dot(b) / (a.norm() * b.norm()))
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let chain = puma()?;
    let q_e = [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians);
    let k_p_diag = [550.0, 470.0, 630.0, 770.0, 660.0, 530.0];
    let k_p = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&k_p_diag));
    // The paper's control (eq. 89): parallel arrangement, local isotropic compliance.
    let synthesis = synthesize(
        &chain,
        &q_e,
        &JointStiffness::diagonal(&k_p_diag)?,
        &Target::local(C_D, C_R),
        Arrangement::Parallel,
        &SynthesisParams::default(),
    )?;
    let k_c = synthesis.kc_joint;
    let p_e = Point3::from(chain.base_from_tip(&q_e)?.translation.vector);
    let params = EquilibriumParams::default();
    println!("PUMA (Verotti et al. 2016 §11), tool point = origin of frame 6 = {p_e:.4}");
    println!("targets: c_d = {C_D:e} m/N, c_r = {C_R:e} rad/(N m)\n");
    println!(
        "{:<12} {:<8} {:>12} {:>10} {:>12} {:>12} {:>6} {:>10}",
        "load", "control", "|t|/|load|", "angle°", "cross-talk", "nl-lin rel", "iters", "residual"
    );
    for (control, k) in [("with", &k_p + &k_c), ("without", k_p.clone())] {
        for axis in 0..6 {
            let mut dir = Vector3::zeros();
            dir[axis % 3] = 1.0;
            let (w, name) = if axis < 3 {
                (
                    Wrench::new(dir * 0.2, Vector3::zeros(), p_e),
                    ["Fx 0.2 N", "Fy 0.2 N", "Fz 0.2 N"][axis],
                )
            } else {
                (
                    Wrench::new(Vector3::zeros(), dir * 0.5, p_e),
                    ["Mx 0.5 N m", "My 0.5 N m", "Mz 0.5 N m"][axis - 3],
                )
            };
            let eq = solve(&chain, &q_e, &k, &w, &params)?;
            let lin = linear_response(&chain, &q_e, &k, &w, &params)?;
            let (main, cross, load) = if axis < 3 {
                (eq.displacement, eq.rotation, w.linear)
            } else {
                (eq.rotation, eq.displacement, w.angular)
            };
            let lin_main = if axis < 3 { lin.linear } else { lin.angular };
            println!(
                "{:<12} {:<8} {:>12.5e} {:>10.4} {:>12.3e} {:>12.3e} {:>6} {:>10.1e}",
                name,
                control,
                main.norm() / load.norm(),
                angle_deg(&main, &load),
                cross.norm(),
                (main - lin_main).norm() / lin_main.norm(),
                eq.iterations,
                eq.residual
            );
        }
    }

    println!(
        "\nHow far the isotropy holds (with control): force along x, moment about x, growing loads"
    );
    println!(
        "{:>10} {:>12} {:>10} {:>12} | {:>10} {:>12} {:>10} {:>12}",
        "F (N)", "|δp|/F", "angle°", "|θ| (rad)", "M (N m)", "|θ|/M", "angle°", "|δp| (m)"
    );
    let k = &k_p + &k_c;
    let sweep = EquilibriumParams {
        load_steps: 10,
        max_iterations: 200,
        ..params
    };
    for scale in [0.2, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0] {
        let wf = Wrench::new(Vector3::x() * scale, Vector3::zeros(), p_e);
        let wm = Wrench::new(Vector3::zeros(), Vector3::x() * scale * 2.5, p_e);
        match (
            solve(&chain, &q_e, &k, &wf, &sweep),
            solve(&chain, &q_e, &k, &wm, &sweep),
        ) {
            (Ok(f), Ok(m)) => println!(
                "{:>10.2} {:>12.5e} {:>10.4} {:>12.3e} | {:>10.2} {:>12.5e} {:>10.4} {:>12.3e}",
                scale,
                f.displacement.norm() / scale,
                angle_deg(&f.displacement, &wf.linear),
                f.rotation.norm(),
                scale * 2.5,
                m.rotation.norm() / (scale * 2.5),
                angle_deg(&m.rotation, &wm.angular),
                m.displacement.norm()
            ),
            (f, m) => println!("{scale:>10.2} force: {:?} / moment: {:?}", f.err(), m.err()),
        }
    }
    Ok(())
}
