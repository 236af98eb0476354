//! The two trajectories `benches/reference/sim.py` computes, from the crates:
//! `open-loop` (thesis Fig. 11 cycle at 1.0 A) and `bend-10` (DISMC, 0 → 10°, 20 s,
//! encoder feedback), as `sample,angle_rad` CSV, with the wall time.
//!
//!     cargo run --release --example reference_trajectories -- open-loop out.csv
//!
//! `benches/reference/python-*.csv` hold sim.py's output for both cases;
//! `cargo test --test reference_port` compares this example's trajectories
//! with them (so a change of the rig or of the controller's defaults that
//! the port does not have fails there, not silently here).

use smartjoint::core::{ControllerParams, JointConfig, JointController, Setpoint};
use smartjoint::model::{Encoder, PlantParams, Rig};
use std::io::Write;
use std::time::Instant;

/// The two cases, by name.
pub const CASES: [&str; 2] = ["open-loop", "bend-10"];

/// The controller `sim.py` ports: the defaults of the day it was written
/// (2026-12-14), i.e. today's defaults with every later addition off — no
/// latent heat in the gain, the observer in full (κ = 1), no preview, power
/// feedback, giving up unreachable references, latent book, thermal bound or
/// feed-forward.
fn as_ported(plant: &PlantParams) -> ControllerParams<f64> {
    ControllerParams {
        latent_heat_j_kg: 0.0,
        dob_weight: 1.0,
        unreachable_time_s: None,
        preview: None,
        power_feedback: false,
        thermal_uncertainty: None,
        feed_forward_s: None,
        latent_stroke_rad: None,
        ..ControllerParams::for_wire(&plant.wire)
    }
}

/// The true joint angle at each 50 ms sample of `case`, rad.
pub fn trajectory(case: &str) -> Result<Vec<f64>, Box<dyn std::error::Error>> {
    let plant = PlantParams::thesis_joint();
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
            let cfg = JointConfig::try_new(plant.wire, as_ported(&plant))?;
            let mut ctl = JointController::new(cfg);
            let encoder = Encoder::new(plant.sensors.encoder_resolution_rad);
            let r = 10f64.to_radians();
            for _ in 0..400 {
                let out = ctl.step(Setpoint::hold(r), Some(encoder.read(rig.angle_rad())));
                rows.push(rig.angle_rad());
                rig.step(out.current_b_a, out.current_r_a, 0.05)?;
            }
        }
        other => return Err(format!("unknown case {other} (one of {CASES:?})").into()),
    }
    Ok(rows)
}

#[allow(dead_code)] // The test that includes this file has its own entry point.
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (case, out) = match args.as_slice() {
        [c, o] => (c.as_str(), o.as_str()),
        _ => return Err("usage: reference_trajectories open-loop|bend-10 OUT.csv".into()),
    };
    let start = Instant::now();
    let rows = trajectory(case)?;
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
