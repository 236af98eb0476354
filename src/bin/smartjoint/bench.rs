//! `smartjoint rig --virtual` and `smartjoint run`: the real-time loop over
//! emulated or real devices, with safe stops on signals and faults.

use crate::error::CliError;
use crate::output::{json, warn};
use crate::signals;
use smartjoint::core::JointController;
use smartjoint::hw::aurora::geometry::{self, Quat};
use smartjoint::hw::aurora::AuroraTracker;
use smartjoint::hw::bench::{
    self, DeadlinePolicy, DeviceSettings, Ending, Failure, LoopConfig, LoopReport,
};
use smartjoint::hw::cpx::CpxSupply;
use smartjoint::model::run::JointReference;
use smartjoint::model::scenario::{self, Scenario};
use smartjoint::virtual_rig::{self, VirtualRig};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The full stack (drivers, real-time loop, controller) over emulated devices driven by the rig's physics.
#[derive(clap::Args)]
pub struct RigArgs {
    /// Required: the emulated bench (there is no other kind yet).
    #[arg(long = "virtual")]
    virtual_rig: bool,
    /// A single-part scenario (e.g. sine-0.04).
    #[arg(long, default_value = "sine-0.04")]
    scenario: String,
    /// Run simulated time this many times faster than the wall clock (above 0, up to 1000).
    #[arg(long, default_value_t = 1.0)]
    speed: f64,
    #[command(flatten)]
    deadline: DeadlineArgs,
    #[command(flatten)]
    mount: MountArg,
    /// A joint-axis file (`smartjoint calibrate-axis --virtual --mount-deg …`)
    /// instead of the emulated setup's true axis.
    #[arg(long)]
    axis: Option<PathBuf>,
    /// The deadline policy: `auto` applies it at --speed 1 (the bench's own
    /// timing) and not above, where the virtual rig's lockstep physics waits
    /// for the loop and a late period changes only the wall time.
    #[arg(long, value_enum, default_value_t = Deadline::Auto)]
    deadline_policy: Deadline,
    /// Output directory for the CSV log.
    #[arg(long, default_value = "out")]
    out: PathBuf,
}

/// Drive the real bench: a CPX200DP (output 1 → SMA_B, 2 → SMA_R) and an Aurora (handles base, tip).
#[derive(clap::Args)]
pub struct RunArgs {
    /// The supply's serial port.
    #[arg(long)]
    psu: String,
    /// The tracker's serial port.
    #[arg(long)]
    tracker: String,
    /// A single-part scenario (e.g. sine-0.04).
    #[arg(long, default_value = "sine-0.04")]
    scenario: String,
    /// The joint-axis file of `smartjoint calibrate-axis` (without it: the
    /// tracker's x axis, and a warning).
    #[arg(long)]
    axis: Option<PathBuf>,
    #[command(flatten)]
    deadline: DeadlineArgs,
    /// Output directory for the CSV log.
    #[arg(long, default_value = "out")]
    out: PathBuf,
}

/// The emulated setup's orientation in the tracker's volume.
#[derive(clap::Args)]
pub(crate) struct MountArg {
    /// Turn the emulated setup by these angles about the tracker's x, then y,
    /// then z axis, degrees (e.g. `30,-20,50`); each within ±360.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    mount_deg: Option<Vec<f64>>,
}

/// The mounting quaternion of `--mount-deg` (identity without it).
pub(crate) fn mounting_from_deg(m: &MountArg) -> Result<Quat, CliError> {
    let Some(deg) = &m.mount_deg else {
        return Ok([1.0, 0.0, 0.0, 0.0]);
    };
    if deg.len() != 3 || deg.iter().any(|d| !(d.is_finite() && d.abs() <= 360.0)) {
        return Err(CliError::Usage(format!(
            "--mount-deg takes three angles within ±360°, not {deg:?}"
        )));
    }
    let about = |k: [f64; 3], d: f64| geometry::quat_about(k, d.to_radians());
    Ok(geometry::quat_mul(
        about([0.0, 0.0, 1.0], deg[2]),
        geometry::quat_mul(
            about([0.0, 1.0, 0.0], deg[1]),
            about([1.0, 0.0, 0.0], deg[0]),
        ),
    ))
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Deadline {
    Auto,
    On,
    Off,
}

/// The deadline policy: a period starting more than one period late, or
/// `--max-overruns` overruns in a row, is a fault (outputs off).
#[derive(clap::Args)]
struct DeadlineArgs {
    /// Consecutive overruns that are a fault (1 to 1000).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=1000))]
    max_overruns: u32,
    /// A period starting later than this many periods is a fault (above 0, up to 100).
    #[arg(long, default_value_t = 1.0, value_parser = parse_late_periods)]
    max_late_periods: f64,
}

fn parse_late_periods(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() && v > 0.0 && v <= 100.0 {
        Ok(v)
    } else {
        Err(format!("{v} is out of range: allowed above 0, up to 100"))
    }
}

impl DeadlineArgs {
    fn policy(&self) -> DeadlinePolicy {
        DeadlinePolicy {
            max_consecutive_overruns: self.max_overruns,
            max_lateness_periods: self.max_late_periods,
        }
    }
}

/// A scenario the real-time loop can run: one joint, one part.
fn bench_scenario(name: &str) -> Result<(Scenario, JointReference, f64), CliError> {
    let sc = scenario::by_name(name)?.ok_or_else(|| {
        CliError::Usage(format!(
            "no scenario `{name}` (`smartjoint simulate list` lists them)"
        ))
    })?;
    match (sc.joints, sc.segments.as_slice()) {
        (1, [seg]) => {
            let reference = seg.references[0].clone();
            let duration = seg.duration_s;
            Ok((sc, reference, duration))
        }
        _ => Err(CliError::Usage(format!(
            "`{name}` has several joints or parts; the bench loop runs one joint and one part"
        ))),
    }
}

fn bench_controller(sc: &Scenario) -> Result<(JointController<f64>, f64), CliError> {
    let cfg = sc.bench_controller()?;
    Ok((JointController::new(cfg), cfg.params().sample_period_s))
}

/// The bench loop's CSV log in `out`.
fn create_log(out: &Path, file: &str) -> Result<(PathBuf, BufWriter<File>), CliError> {
    std::fs::create_dir_all(out)
        .map_err(|e| CliError::Output(format!("{}: {e}", out.display())))?;
    let path = out.join(file);
    let f =
        File::create(&path).map_err(|e| CliError::Output(format!("{}: {e}", path.display())))?;
    Ok((path, BufWriter::new(f)))
}

fn open_port(path: &str) -> Result<Port, CliError> {
    serialport::new(path, DeviceSettings::default().baud)
        .timeout(Duration::from_millis(20))
        .open_native()
        .map_err(|e| CliError::Failed(format!("{path}: {e}")))
}

type Port = serialport::TTYPort;

/// Both devices, each of which must identify itself before anything is switched on.
pub(crate) fn connect(
    psu: &str,
    tracker: &str,
) -> Result<(CpxSupply<Port>, AuroraTracker<Port>), CliError> {
    let d = DeviceSettings::default();
    let supply = CpxSupply::connect(open_port(psu)?, d.compliance_volts, d.timeout)
        .map_err(|e| CliError::Failed(format!("supply on {psu} refused: {e}")))?;
    let tracker = AuroraTracker::connect(open_port(tracker)?, true, d.timeout)
        .map_err(|e| CliError::Failed(format!("tracker on {tracker} refused: {e}")))?;
    Ok((supply, tracker))
}

fn ending_text(ending: &Ending) -> String {
    match ending {
        Ending::Completed => "completed".into(),
        Ending::Interrupted(sig) => {
            format!("interrupted by {}", signals::name(signals::from_flag(*sig)))
        }
        Ending::Failed(f) => format!("failed: {f}"),
    }
}

/// Prints the report, says why the run ended on stderr in one line, and turns
/// the ending into the command's result. A run stopped by SIGTSTP stops the
/// process here, after its outputs were confirmed off, and ends when continued.
fn finish(
    name: &str,
    r: &LoopReport,
    log: &Path,
    extra: serde_json::Value,
) -> Result<(), CliError> {
    let mut v = serde_json::json!({
        "scenario": name,
        "samples": r.samples,
        "overruns": r.overruns,
        "jitter_ms": {"p50": r.jitter_ms.0, "p99": r.jitter_ms.1, "max": r.jitter_ms.2},
        "ending": ending_text(&r.ending),
        "outputs_confirmed_off": r.outputs_confirmed_off,
        "log": log.display().to_string(),
    });
    if let (Some(o), Some(e)) = (v.as_object_mut(), extra.as_object()) {
        o.extend(e.clone());
    }
    let printed = json(&v);
    if !r.outputs_confirmed_off {
        return Err(CliError::Danger(format!(
            "both outputs could NOT be confirmed off ({}): {}",
            ending_text(&r.ending),
            r.shutdown_error.as_deref().unwrap_or("no readback")
        )));
    }
    let logged = format!("{} samples logged in {}", r.samples, log.display());
    match &r.ending {
        Ending::Completed => printed,
        Ending::Interrupted(flag) => {
            let sig = signals::from_flag(*flag);
            if signals::is_terminal_stop(sig) {
                warn(format!(
                    "smartjoint: {}: both outputs off (confirmed), {logged}; the run ends when continued",
                    signals::name(sig)
                ));
                signals::suspend()?;
            }
            warn(format!(
                "smartjoint: stopped by {}: both outputs off (confirmed), {logged}",
                signals::name(sig)
            ));
            Err(CliError::Interrupted(sig))
        }
        Ending::Failed(Failure::Log(e)) => Err(CliError::Output(format!(
            "log {}: {e} (both outputs off, confirmed)",
            log.display()
        ))),
        Ending::Failed(f) => Err(CliError::Bench(format!(
            "{f} (both outputs off, confirmed; {logged})"
        ))),
    }
}

pub fn rig(args: RigArgs) -> Result<(), CliError> {
    if !args.virtual_rig {
        return Err(CliError::Usage(
            "`rig` needs --virtual (for the real bench use `smartjoint run`)".into(),
        ));
    }
    let stop = signals::stop_flag()?;
    let (sc, reference, duration_s) = bench_scenario(&args.scenario)?;
    let (mut controller, period_s) = bench_controller(&sc)?;
    let config = LoopConfig {
        period_s,
        speed: args.speed,
        duration_s,
        deadline: match args.deadline_policy {
            Deadline::On => Some(args.deadline.policy()),
            Deadline::Auto if args.speed == 1.0 => Some(args.deadline.policy()),
            Deadline::Auto | Deadline::Off => None,
        },
    };
    config
        .validate()
        .map_err(|e| CliError::Usage(format!("--speed or the scenario: {e}")))?;
    let axis = args
        .axis
        .as_deref()
        .map(crate::axis_cmd::read_axis)
        .transpose()?;
    let mounting = mounting_from_deg(&args.mount)?;
    let mut world = VirtualRig::mounted(sc.plant, virtual_rig::FREEZE_TAG, mounting)
        .map_err(CliError::Failed)?;
    let (mut psu, tracker) = connect(world.psu.path(), world.tracker.path())?;
    let (joint_axis, zero_rad) =
        axis.map_or((world.joint_axis(), 0.0), |a| (a.joint_axis, a.zero_rad));
    let mut sensor = bench::EmtJoint::new(
        tracker,
        virtual_rig::BASE_HANDLE,
        virtual_rig::TIP_HANDLE,
        joint_axis,
    )
    .with_zero_rad(zero_rad);
    let (log_path, mut log) = create_log(&args.out, &format!("rig-{}.csv", args.scenario))?;
    let mut sq = 0.0;
    let mut n = 0usize;
    let report = bench::run(
        &mut controller,
        &mut reference.setpoints(period_s),
        &mut psu,
        &mut sensor,
        config,
        &mut log,
        &stop,
        |t| {
            // The error of the true angle at the start of the sample just run.
            let e = reference.at(t - period_s) - world.rig.angle_rad();
            sq += e * e;
            n += 1;
            world.advance(period_s).map_err(|e| e.to_string())
        },
    );
    drop(log);
    let rms = (n > 0).then(|| (sq / n as f64).sqrt());
    let (psu_b, psu_r) = {
        let d = smartjoint::hw::pty::lock(world.psu.device());
        (d.outputs[0].on, d.outputs[1].on)
    };
    finish(
        &args.scenario,
        &report,
        &log_path,
        serde_json::json!({"speed": args.speed, "rms_error_rad": rms, "emulated_outputs_on": [psu_b, psu_r]}),
    )
}

pub fn run(args: RunArgs) -> Result<(), CliError> {
    let stop = signals::stop_flag()?;
    let (sc, reference, duration_s) = bench_scenario(&args.scenario)?;
    let (mut controller, period_s) = bench_controller(&sc)?;
    let config = LoopConfig {
        period_s,
        speed: 1.0,
        duration_s,
        deadline: Some(args.deadline.policy()),
    };
    let axis = args
        .axis
        .as_deref()
        .map(crate::axis_cmd::read_axis)
        .transpose()?;
    let (mut psu, tracker) = connect(&args.psu, &args.tracker)?;
    let handles = tracker.handles().to_vec();
    let [base, tip, ..] = handles.as_slice() else {
        return Err(CliError::Failed(format!(
            "the tracker reports {} enabled sensors; a joint needs a base and a tip",
            handles.len()
        )));
    };
    let (joint_axis, zero_rad) = match axis {
        Some(a) => (a.joint_axis, a.zero_rad),
        None => {
            warn("no --axis: the joint axis is taken as the tracker's x axis (`smartjoint calibrate-axis` fits it)");
            ([1.0, 0.0, 0.0], 0.0)
        }
    };
    let mut sensor = bench::EmtJoint::new(tracker, *base, *tip, joint_axis).with_zero_rad(zero_rad);
    let (log_path, mut log) = create_log(&args.out, &format!("run-{}.csv", args.scenario))?;
    let report = bench::run(
        &mut controller,
        &mut reference.setpoints(period_s),
        &mut psu,
        &mut sensor,
        config,
        &mut log,
        &stop,
        |_| Ok(()),
    );
    drop(log);
    finish(&args.scenario, &report, &log_path, serde_json::json!({}))
}
