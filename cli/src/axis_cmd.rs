//! `smartjoint calibrate-axis`: the joint axis from an open-loop sweep (bend,
//! then reset) recorded by the tracker, written to a file that `run --axis`
//! and `rig --virtual --axis` read. `--virtual` sweeps the emulated bench,
//! mounted at any orientation with `--mount-deg`.

use crate::bench::{connect, guarded, mounting_from_deg, MountArg};
use crate::error::CliError;
use crate::output::json;
use crate::signals;
use smartjoint::hw::aurora::geometry::{self, Vec3};
use smartjoint::hw::bench::{self, AxisFile, SupplyBank, SweepConfig, SweepReport};
use smartjoint::model::PlantParams;
use smartjoint::virtual_rig::{self, VirtualRig};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicUsize;

/// Fit the joint axis from a bend-and-reset sweep (open loop, bounded current and time).
#[derive(clap::Args)]
pub struct Args {
    /// The supply's serial port (output 1 → SMA_B, 2 → SMA_R).
    #[arg(long, required_unless_present = "virtual_rig")]
    psu: Option<String>,
    /// The tracker's serial port.
    #[arg(long, required_unless_present = "virtual_rig")]
    tracker: Option<String>,
    /// The base and tip coils' port handles, hex (e.g. `0B,0C` for the second
    /// joint of a chain); default the tracker's first two.
    #[arg(long, value_delimiter = ',', conflicts_with = "virtual_rig")]
    coils: Option<Vec<String>>,
    /// Sweep the emulated bench instead (the rig's physics at 200× speed).
    #[arg(long = "virtual", conflicts_with_all = ["psu", "tracker"])]
    virtual_rig: bool,
    /// With `--virtual`: an exact tracker. Without it the emulated coils carry
    /// the preset's EMT noise (0.3° per coil) and lost frames (1 % per coil),
    /// as `rig --virtual`; the sweep skips a frame that lacks a coil.
    #[arg(long, requires = "virtual_rig")]
    ideal_sensors: bool,
    /// With `--virtual`: the seed of the emulated tracker's noise and lost frames.
    #[arg(long, default_value_t = 1, requires = "virtual_rig")]
    seed: u64,
    #[command(flatten)]
    mount: MountArg,
    /// Current of either wire, A (0.05 to 1.5).
    #[arg(long, default_value_t = 1.0)]
    current_a: f64,
    /// SMA_B's heating time, s (0.5 to 30).
    #[arg(long, default_value_t = 5.0)]
    bend_s: f64,
    /// SMA_R's heating time, s (0.5 to 30).
    #[arg(long, default_value_t = 5.0)]
    reset_s: f64,
    /// The axis file to write.
    #[arg(long, default_value = "axis.toml")]
    out: PathBuf,
}

pub fn run(args: Args) -> Result<(), CliError> {
    let stop = signals::stop_flag()?;
    let mut config = SweepConfig::thesis()
        .with_current_a(args.current_a)
        .with_heating_s(args.bend_s, args.reset_s);
    if args.virtual_rig {
        config = config.with_speed(200.0);
    }
    config
        .validate()
        .map_err(|e| CliError::Usage(format!("--{e}")))?;
    // Before the sweep: an unwritable --out fails now, not after heating the wires.
    let dir = args
        .out
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    smartjoint::experiments::files::prepare_dir(dir, &[])?;
    let (report, truth) = if args.virtual_rig {
        sweep_virtual(&args, config, &stop)?
    } else {
        (sweep_bench(&args, config, &stop)?, None)
    };
    finish(report, truth, &args.out)
}

/// The sweep on the emulated bench, and the true axis with whether the tracker was exact.
fn sweep_virtual(
    args: &Args,
    config: SweepConfig,
    stop: &AtomicUsize,
) -> Result<(SweepReport, Option<(Vec3, bool)>), CliError> {
    let mounting = mounting_from_deg(&args.mount)?;
    let plant = PlantParams::thesis_joint();
    let mut world = VirtualRig::mounted(plant, virtual_rig::FREEZE_TAG, mounting)
        .map_err(|e| CliError::Failed(e.to_string()))?;
    if !args.ideal_sensors {
        world = world
            .with_sensor_noise(&plant.sensors, args.seed)
            .map_err(|e| CliError::Failed(e.to_string()))?;
    }
    let (mut psu, mut tracker) = connect(world.psus[0].path(), world.tracker.path())?;
    let report = bench::sweep_axis(
        &mut psu,
        &mut tracker,
        (virtual_rig::BASE_HANDLE, virtual_rig::TIP_HANDLE),
        config,
        stop,
        |_| world.advance(config.period_s).map_err(|e| e.to_string()),
    );
    Ok((report, Some((world.joint_axis(), args.ideal_sensors))))
}

/// The sweep on real ports, the output guard over the supply.
fn sweep_bench(
    args: &Args,
    config: SweepConfig,
    stop: &AtomicUsize,
) -> Result<SweepReport, CliError> {
    let (psu, tracker) = (
        args.psu.clone().unwrap_or_default(),
        args.tracker.clone().unwrap_or_default(),
    );
    signals::check_before_start(stop, "reading the arguments")?;
    let (supply, mut tracker) = connect(&psu, &tracker)?;
    signals::check_before_start(stop, "connecting the devices")?;
    let bank =
        SupplyBank::one_per_joint(vec![supply]).map_err(|e| CliError::Failed(e.to_string()))?;
    let mut psu = guarded(bank, &[psu])?;
    let coils = sweep_coils(args.coils.as_deref(), tracker.handles())?;
    Ok(bench::sweep_axis(
        &mut psu,
        &mut tracker,
        coils,
        config,
        stop,
        |_| Ok::<(), std::convert::Infallible>(()),
    ))
}

/// The (base, tip) handles: `--coils`, or the tracker's first two.
fn sweep_coils(coils: Option<&[String]>, handles: &[u8]) -> Result<(u8, u8), CliError> {
    let Some(c) = coils else {
        return match handles {
            [base, tip, ..] => Ok((*base, *tip)),
            _ => Err(CliError::Failed(format!(
                "the tracker reports {} enabled sensors; a joint needs a base and a tip",
                handles.len()
            ))),
        };
    };
    let hex = |h: &String| u8::from_str_radix(h.trim(), 16).ok();
    match c {
        [b, t] => match (hex(b), hex(t)) {
            (Some(b), Some(t)) if b != t && handles.contains(&b) && handles.contains(&t) => {
                Ok((b, t))
            }
            _ => Err(CliError::Usage(format!(
                "--coils {c:?}: two different hex handles the tracker reports ({handles:02X?})"
            ))),
        },
        _ => Err(CliError::Usage(
            "--coils takes BASE,TIP (hex handles)".into(),
        )),
    }
}

/// `truth`: on the virtual bench, the true axis and whether the tracker was exact.
fn finish(report: SweepReport, truth: Option<(Vec3, bool)>, out: &Path) -> Result<(), CliError> {
    if !report.outputs_confirmed_off {
        return Err(CliError::Danger(format!(
            "calibrate-axis: could not confirm both outputs off: {}",
            report.shutdown_error.unwrap_or_default()
        )));
    }
    let fit = match report.result {
        Ok(f) => f,
        Err(bench::SweepError::Interrupted(flag)) => {
            let sig = signals::from_flag(flag);
            if signals::is_terminal_stop(sig) {
                crate::output::warn(format!(
                    "smartjoint: calibrate-axis: {}: both outputs off (confirmed); it ends when continued",
                    signals::name(sig)
                ));
                signals::suspend()?;
            }
            crate::output::warn(format!(
                "smartjoint: calibrate-axis stopped by {}: both outputs off (confirmed), no axis file written",
                signals::name(sig)
            ));
            return Err(CliError::Interrupted(sig));
        }
        Err(e) => {
            return Err(CliError::Failed(format!(
                "calibrate-axis: {e} (outputs confirmed off)"
            )))
        }
    };
    let file = AxisFile::from(fit);
    let text = file.to_toml().map_err(|e| {
        CliError::Failed(format!(
            "calibrate-axis: the sweep gave an unusable axis ({e}); no axis file written (outputs confirmed off)"
        ))
    })?;
    smartjoint::experiments::files::write_atomic(out, text.as_bytes())?;
    let error_deg = truth.map(|(t, _)| geometry::angle_between(file.joint_axis, t).to_degrees());
    json(&serde_json::json!({
        "axis_file": out.display().to_string(),
        "joint_axis": file.joint_axis,
        "zero_rad": file.zero_rad,
        "plane_rms_deg": file.plane_rms_deg,
        "max_bend_deg": file.max_bend_deg,
        "base_motion_deg": file.base_motion_deg,
        "samples": file.samples,
        "fit_error_deg": error_deg,
        "ideal_sensors": truth.map(|(_, ideal)| ideal),
        "outputs_confirmed_off": true,
    }))
}
