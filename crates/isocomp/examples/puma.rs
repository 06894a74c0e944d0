//! Verotti et al. 2016 §11: local isotropic compliance for the PUMA-like arm at q_e, parallel arrangement.
//! Prints eq. 86–89 and the synthesis report; then the same target in the serial arrangement and a screw-A
//! target, to show the report of a non-conservative control.
//!
//! Run with `cargo run -p isocomp --example puma`.

use isocomp::classify::ClassifyParams;
use isocomp::mapping::JointStiffness;
use isocomp::synthesis::{synthesize, Arrangement, Synthesis, SynthesisParams, Target};
use isocomp::IsotropyError;
use nalgebra::{DMatrix, Vector3};
use screw_core::{SerialChain, Wrench};

fn print_matrix(
    title: &str,
    rows: usize,
    cols: usize,
    at: impl Fn(usize, usize) -> f64,
    decimals: usize,
) {
    println!("{title}");
    for r in 0..rows {
        let row: Vec<String> = (0..cols)
            .map(|c| format!("{:>11.*}", decimals, at(r, c)))
            .collect();
        println!("  [{} ]", row.join(""));
    }
    println!();
}

fn print_synthesis(s: &Synthesis) {
    print_matrix("J(q_e), eq. (86):", 6, s.j.ncols(), |r, c| s.j[(r, c)], 4);
    print_matrix(
        "K_p = C_p^-1, eq. (87):",
        6,
        6,
        |r, c| s.k_p.matrix[(r, c)],
        2,
    );
    print_matrix(
        "K_c (Cartesian control stiffness), eq. (88):",
        6,
        6,
        |r, c| s.k_c.matrix[(r, c)],
        2,
    );
    let kc: &DMatrix<f64> = &s.kc_joint;
    print_matrix(
        "k_c = J^T K_c J (joint control stiffness), eq. (89):",
        kc.nrows(),
        kc.ncols(),
        |r, c| kc[(r, c)],
        2,
    );
    match s.realise() {
        Ok(realised) => print_matrix(
            "resulting C = J (k_p + k_c)^-1 J^T:",
            6,
            6,
            |r, c| realised.c.matrix[(r, c)] * 1e3,
            6,
        ),
        Err(e) => println!("no realisation: {e}"),
    }
    println!("(C printed in units of 1e-3)\n");
    match s.report(&ClassifyParams::default()) {
        Ok(r) => println!("{r}"),
        Err(e) => println!("no report: {e}"),
    }
}

fn main() -> Result<(), IsotropyError> {
    let d = [0.0, 0.0, 0.15, 0.4318, 0.0, 0.0];
    let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2];
    let alpha = [90.0f64, 0.0, -90.0, 90.0, -90.0, 0.0].map(f64::to_radians);
    let puma = SerialChain::from_dh(&d, &a, &alpha)?;
    let q = [0.0f64, 15.0, -40.0, 30.0, 44.0, 66.0].map(f64::to_radians);
    let kp = JointStiffness::diagonal(&[550.0, 470.0, 630.0, 770.0, 660.0, 530.0])?;
    let params = SynthesisParams::default();
    let local = Target::local(2.0e-3, 1.7e-3);

    println!(
        "=== Verotti et al. 2016 §11: PUMA, local isotropic compliance, parallel arrangement ===\n"
    );
    let s = synthesize(&puma, &q, &kp, &local, Arrangement::Parallel, &params)?;
    print_synthesis(&s);

    println!("\n=== Same target, serial arrangement ===\n");
    match synthesize(&puma, &q, &kp, &local, Arrangement::Serial, &params) {
        Ok(s) => {
            print_matrix(
                "K_c = (C_target - C_p)^-1:",
                6,
                6,
                |r, c| s.k_c.matrix[(r, c)],
                2,
            );
            println!("{}", s.report(&ClassifyParams::default())?);
        }
        Err(e) => println!("refused: {e}\n"),
    }

    println!("\n=== Screw-A (task screw), parallel: a 1 N force along base y through the tool point offset\n    by 5 cm along x, with a 0.02 N m moment along it (pitch 0.02 m) ===\n");
    let p = s.point;
    let task = Wrench::new(
        Vector3::y(),
        Vector3::y() * 0.02,
        p + Vector3::new(0.05, 0.0, 0.0),
    );
    let screw_a = Target::screw_a(2.0e-3, 1.7e-3, task);
    let s = synthesize(&puma, &q, &kp, &screw_a, Arrangement::Parallel, &params)?;
    print_matrix("K_c:", 6, 6, |r, c| s.k_c.matrix[(r, c)], 2);
    println!("{}", s.report(&ClassifyParams::default())?);

    println!("\n=== Refusal: the same arm at q = 0 (wrist singular) ===\n");
    match synthesize(
        &puma,
        &[0.0; 6],
        &kp,
        &local,
        Arrangement::Parallel,
        &params,
    ) {
        Ok(_) => println!("unexpectedly accepted"),
        Err(e) => println!("refused: {e}"),
    }
    Ok(())
}
