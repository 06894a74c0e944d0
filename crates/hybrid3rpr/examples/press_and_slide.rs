//! The Module 5 scenario in closed loop: press the workpiece to a target force while moving it to a target
//! position, under each contact model; prints force and position errors per cycle.
//!
//! ```text
//! cargo run -p hybrid3rpr --example press_and_slide                      # all contact models
//! cargo run -p hybrid3rpr --example press_and_slide -- frictionless-point [cycles] [gain]
//! ```

use hybrid3rpr::closed_loop::{press_and_slide, run_closed_loop, ContactKind, LoopOptions};

fn parse_kind(s: &str) -> Option<ContactKind> {
    match s {
        "frictionless-point" => Some(ContactKind::FrictionlessPoint),
        "point-with-friction" => Some(ContactKind::PointWithFriction),
        "frictionless-planar" => Some(ContactKind::FrictionlessPlanar),
        "anchored" => Some(ContactKind::Anchored),
        _ => None,
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let kinds: Vec<ContactKind> = match args.first() {
        Some(k) => vec![parse_kind(k).ok_or_else(|| {
            format!("unknown contact `{k}`: frictionless-point | point-with-friction | frictionless-planar | anchored")
        })?],
        None => ContactKind::ALL.to_vec(),
    };
    let mut options = LoopOptions::default();
    if let Some(c) = args.get(1) {
        options.cycles = c.parse()?;
    }
    if let Some(g) = args.get(2) {
        options.gain = g.parse()?;
    }
    for kind in kinds {
        let scenario = press_and_slide(kind)?;
        let mut world = scenario.world;
        let run = run_closed_loop(&mut world, &scenario.targets, &options)?;
        println!(
            "# {kind:?}: dim T = {}, dim W = {}, gain {}",
            run.dim_t, run.dim_w, options.gain
        );
        println!(
            "# targets: force μ* = {:?}, position q* = {:?}",
            &scenario.targets.force.as_slice()[..run.dim_w],
            &scenario.targets.position.as_slice()[..run.dim_t]
        );
        println!(
            "{:>5} {:>14} {:>14} {:>12} {:>12}",
            "cycle", "force_err", "position_err", "rel_force", "rel_pos"
        );
        let (f0, p0) = (run.records[0].force_error, run.records[0].position_error);
        for r in &run.records {
            let rel = |e: f64, e0: f64| if e0 > 0.0 { e / e0 } else { 0.0 };
            println!(
                "{:>5} {:>14.6e} {:>14.6e} {:>12.3e} {:>12.3e}",
                r.cycle,
                r.force_error,
                r.position_error,
                rel(r.force_error, f0),
                rel(r.position_error, p0)
            );
        }
        match run.cycles_to_reduce(1e-6) {
            Some(c) => {
                println!("# both errors below 1e-6 of their initial values after {c} cycles\n")
            }
            None => println!(
                "# errors not reduced by 1e-6 within {} cycles\n",
                options.cycles
            ),
        }
    }
    Ok(())
}
