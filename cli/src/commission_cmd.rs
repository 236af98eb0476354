//! `smartjoint commission --virtual`: the commissioning experiment
//! (`smartjoint::experiments::commission`) through the CPX200 and Aurora
//! drivers on the emulated bench, written as a plant file whose `[wire]`
//! `--controller-model` reads.

use crate::error::CliError;
use crate::output::{json, warn};
use crate::signals;
use smartjoint::experiments::commission::{Design, Experiment, Measurement, Plan};
use smartjoint::experiments::{config, files};
use smartjoint::hw::aurora::geometry::Quat;

/// The emulated joint mounted as the tracker sees it by default.
const IDENTITY: Quat = [1.0, 0.0, 0.0, 0.0];
use smartjoint::hw::bench::{AngleSensor, CurrentSource, Reading};
use smartjoint::model::rig::PlantParams;
use smartjoint::virtual_rig::{self, VirtualRig};
use std::path::PathBuf;
use std::sync::atomic::Ordering;

#[derive(clap::Args)]
pub struct Args {
    /// On the emulated bench (the only bench `commission` drives so far).
    #[arg(long = "virtual", required = true)]
    _virtual_bench: bool,
    /// The emulated joint's plant file (default: the thesis joint): the wire
    /// being commissioned. The controller's nominal model stays Table 1.
    #[arg(long)]
    plant_params: Option<PathBuf>,
    /// The room temperature read off a thermometer, °C (default: the
    /// emulated room read by a ± 0.5 °C thermometer, seeded by --seed).
    #[arg(long)]
    ambient_c: Option<f64>,
    /// Swap the emulated joint's two wires on their outputs (a wiring fault
    /// commissioning must refuse).
    #[arg(long, hide = true)]
    swap_wires: bool,
    /// A joint-axis file (`calibrate-axis`); default: the setup's true axis.
    #[arg(long)]
    axis: Option<PathBuf>,
    /// Seed of the emulated sensors' noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The plant file to write.
    #[arg(long, default_value = "out/commissioned.toml")]
    out: PathBuf,
}

pub fn run(args: Args) -> Result<(), CliError> {
    let stop = signals::stop_flag()?;
    let nominal = PlantParams::thesis_joint();
    let plant = match &args.plant_params {
        Some(p) => config::read(&p.to_string_lossy(), config::parse_plant)?,
        None => nominal,
    };
    // Never the plant file's ambient itself: the experiment sees the room
    // only through a thermometer, as on a real bench.
    let ambient_c = args.ambient_c.unwrap_or_else(|| {
        smartjoint::experiments::commission::room_thermometer_c(plant.wire.ambient_c, args.seed, 0)
    });
    if !(ambient_c.is_finite() && (-40.0..=60.0).contains(&ambient_c)) {
        return Err(CliError::Usage(format!(
            "--ambient-c {ambient_c}: the room must be -40 to 60 °C"
        )));
    }
    let axis = args
        .axis
        .as_deref()
        .map(|p| {
            std::fs::read_to_string(p)
                .map_err(|e| CliError::Usage(format!("--axis {}: {e}", p.display())))
                .and_then(|t| {
                    smartjoint::hw::bench::AxisFile::from_toml(&t)
                        .map_err(|e| CliError::Usage(format!("--axis {}: {e}", p.display())))
                })
        })
        .transpose()?;
    let name = args
        .out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned());
    let dir = args.out.parent().filter(|d| !d.as_os_str().is_empty());
    if let (Some(dir), Some(name)) = (dir, &name) {
        files::prepare_dir(dir, &[name.as_str()])?;
    }
    let model = nominal.wire;
    let mut design =
        Design::from_nominal(&nominal, &model).map_err(|e| CliError::Failed(e.to_string()))?;
    design.ambient_c = ambient_c;
    let plan = Plan::for_wire(&model);
    let mut experiment =
        Experiment::new(plan, design).map_err(|e| CliError::Usage(e.to_string()))?;
    let mut world = VirtualRig::chain(&[plant], virtual_rig::FREEZE_TAG, IDENTITY)
        .and_then(|w| w.with_sensor_noise(&plant.sensors, args.seed))
        .map_err(|e| CliError::Failed(e.to_string()))?;
    if args.swap_wires {
        world.swap_wires();
    }
    let (mut bank, mut sensor) = crate::bench::connect_virtual(&world, axis, 1)?;
    let mut currents = experiment.start();
    let mut readings = [[Reading::default(); 2]];
    let mut angles = [None];
    let ended = loop {
        if stop.load(Ordering::Relaxed) != 0 {
            break Err(CliError::Interrupted(signals::from_flag(
                stop.load(Ordering::Relaxed),
            )));
        }
        if let Err(e) = bank.drive(&[currents], &mut readings) {
            break Err(CliError::Bench(format!("supply: {e}")));
        }
        if let Err(e) = world.advance(plan.sample_period_s) {
            break Err(CliError::Failed(format!("emulated bench: {e}")));
        }
        if let Err(e) = sensor.read_angles(&mut angles) {
            break Err(CliError::Bench(format!("tracker: {e}")));
        }
        let [[b, r]] = readings;
        let m = Measurement {
            angle_rad: angles[0],
            sma_b: (b.volts, b.amps),
            sma_r: (r.volts, r.amps),
        };
        match experiment.step(m) {
            Ok(Some(next)) => currents = next,
            Ok(None) => break Ok(()),
            Err(e) => break Err(CliError::Bench(format!("commissioning refused: {e}"))),
        }
    };
    let off = bank.all_off();
    let on = world.any_output_on();
    if off.is_err() || on {
        return Err(CliError::Danger(format!(
            "the outputs could not be confirmed off after commissioning ({off:?})"
        )));
    }
    ended?;
    let commissioned = experiment.finish().map_err(|e| {
        CliError::Bench(format!(
            "commissioning refused: {e}; outputs off, no model written"
        ))
    })?;
    let text = commissioned.to_toml(&nominal)?;
    files::write_atomic(&args.out, text.as_bytes())?;
    let f = &commissioned.fit;
    warn(format!(
        "commissioned in {:.0} s of bench time: h = {:.0} W/(m²·°C) [{:.0}, {:.0}], R = {:.3} Ω, stroke {:.3} rad; wrote {}",
        f.experiment_s,
        f.convection_w_m2_c.value,
        f.convection_w_m2_c.low,
        f.convection_w_m2_c.high,
        f.resistance_ohm.value,
        f.stroke_rad,
        args.out.display()
    ));
    json(&serde_json::json!({
        "model": args.out,
        "outputs_confirmed_off": true,
        "experiment_s": f.experiment_s,
        "fit": f,
    }))
}
