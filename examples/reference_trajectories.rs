//! The two trajectories `benches/reference/sim.py` computes, from the crates:
//! `open-loop` (thesis Fig. 11 cycle at 1.0 A) and `bend-10` (DISMC, 0 → 10°, 20 s,
//! encoder feedback), as `sample,angle_rad` CSV, with the wall time.
//!
//!     cargo run --release --example reference_trajectories -- open-loop out.csv

use smartjoint::core::{ControllerParams, JointConfig, JointController, Setpoint};
use smartjoint::model::{Encoder, PlantParams, Rig};
use std::io::Write;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (case, out) = match args.as_slice() {
        [c, o] => (c.as_str(), o.as_str()),
        _ => return Err("usage: reference_trajectories open-loop|bend-10 OUT.csv".into()),
    };
    let plant = PlantParams::thesis_joint();
    let start = Instant::now();
    let mut rig = Rig::new(plant)?;
    let mut rows = Vec::new();
    match case {
        "open-loop" => {
            for (ib, ir, secs) in [
                (1.0, 0.0, 5.0),
                (0.0, 0.0, 20.0),
                (0.0, 1.0, 5.0),
                (0.0, 0.0, 15.0),
            ] {
                for _ in 0..(secs / 0.05_f64).round() as usize {
                    rig.step(ib, ir, 0.05)?;
                    rows.push(rig.angle_rad());
                }
            }
        }
        "bend-10" => {
            let cfg = JointConfig::try_new(plant.wire, ControllerParams::for_wire(&plant.wire))?;
            let mut ctl = JointController::new(cfg);
            let encoder = Encoder::new(plant.sensors.encoder_resolution_rad);
            let r = 10f64.to_radians();
            for _ in 0..400 {
                let out = ctl.step(Setpoint::hold(r), Some(encoder.read(rig.angle_rad())));
                rows.push(rig.angle_rad());
                rig.step(out.current_b_a, out.current_r_a, 0.05)?;
            }
        }
        other => return Err(format!("unknown case {other}").into()),
    }
    let wall = start.elapsed().as_secs_f64();
    let mut f = std::io::BufWriter::new(std::fs::File::create(out)?);
    writeln!(f, "sample,angle_rad")?;
    for (i, th) in rows.iter().enumerate() {
        writeln!(f, "{i},{th:.9}")?;
    }
    println!(
        "{case}: {} samples ({:.1} s simulated) in {wall:.3} s wall",
        rows.len(),
        rows.len() as f64 * 0.05
    );
    Ok(())
}
