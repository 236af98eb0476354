//! Records closed-loop runs as open-loop replays: for each sample the currents
//! the controller applied and the rig's true angle at the start of the sample.
//! `tests/solver_identity.rs` replays the currents through the rig and checks
//! the angles, so a change of the rig's solver that is meant to be exact can be
//! shown exact. Regenerate (only after a change of the *model*, never of the
//! solver): `cargo run --release -p smartjoint-model --example record_replay`.
//! It overwrites `tests/data/replay-*.csv`. A run today records other currents
//! than the stored ones wherever the controller has changed since; that does
//! not matter to the test, which checks the rig on whatever currents it replays.

use smartjoint_core::ControllerParams;
use smartjoint_experiments::scenario::{self, ControllerKind};
use std::fmt::Write as _;

/// (scenario, controller) pairs: a sine, large steps with resets, the PID on steps.
pub const CASES: [(&str, ControllerKind); 3] = [
    ("sine-0.04", ControllerKind::Dismc),
    ("large-steps", ControllerKind::Dismc),
    ("joint-steps", ControllerKind::Pid),
];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    std::fs::create_dir_all(&dir)?;
    for (name, kind) in CASES {
        let sc = scenario::by_name(name)?.ok_or("no such scenario")?;
        let run = scenario::run(
            &sc,
            kind.params(ControllerParams::for_wire(&sc.controller_model)),
            1,
        )?;
        let mut text = String::from("current_b_a,current_r_a,true_rad\n");
        for s in &run.samples {
            // `{}` prints the shortest text that parses back to the same f64.
            writeln!(text, "{},{},{}", s.current_b_a, s.current_r_a, s.true_rad)?;
        }
        let path = dir.join(format!("replay-{name}-{}.csv", kind.name()));
        std::fs::write(&path, text)?;
        println!("{}: {} samples", path.display(), run.samples.len());
    }
    Ok(())
}
