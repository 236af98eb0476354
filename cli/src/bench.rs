//! `smartjoint rig --virtual` and `smartjoint run`: the real-time loop over
//! emulated or real devices, with safe stops on signals and faults.

use crate::error::CliError;
use crate::output::{json, warn};
use crate::signals;
use smartjoint::core::JointController;
use smartjoint::experiments::files;
use smartjoint::experiments::run::JointReference;
use smartjoint::experiments::scenario::{self, Scenario};
use smartjoint::hw::aurora::geometry::{self, Quat};
use smartjoint::hw::aurora::AuroraTracker;
use smartjoint::hw::bench::{
    self, connect_supply, connect_tracker, AxisFile, BenchDescription, DeadlinePolicy,
    EmtChainReader, Ending, Failure, Guarded, LoopConfig, LoopReport, OutputGuard, Port,
    SupplyBank, WireOutput,
};
use smartjoint::hw::cpx::CpxSupply;
use smartjoint::hw::cpx::Output;
use smartjoint::virtual_rig::{self, VirtualRig};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicUsize;

/// The full stack (drivers, real-time loop, controller) over emulated devices driven by the rig's physics.
#[derive(clap::Args)]
pub struct RigArgs {
    /// The emulated bench: what `rig` always runs (the flag may be given or
    /// left out; the real bench is `smartjoint run`).
    #[arg(long = "virtual")]
    _virtual_rig: bool,
    /// A single-part scenario (e.g. sine-0.04).
    #[arg(long, default_value = "sine-0.04")]
    scenario: String,
    /// Run simulated time this many times faster than the wall clock (0.001 to 1000).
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
    /// An exact tracker: every coil at its true orientation, no frame lost.
    /// Without it the emulated coils carry the scenario's EMT noise (0.3° per
    /// coil) and lost frames (1 % per coil), as `simulate --sensor emt`.
    #[arg(long)]
    ideal_sensors: bool,
    /// Seed of the emulated tracker's noise and lost frames.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output directory for the CSV log.
    #[arg(long, default_value = "out/rig")]
    out: PathBuf,
}

/// Drive the real bench: a CPX200DP (output 1 → SMA_B, 2 → SMA_R) and an Aurora (handles base, tip), or any
/// number of joints described by a --bench file.
#[derive(clap::Args)]
pub struct RunArgs {
    /// The supply's serial port (one joint; see --bench for more).
    #[arg(long, conflicts_with = "bench")]
    psu: Option<String>,
    /// The tracker's serial port (one joint; see --bench for more).
    #[arg(long, conflicts_with = "bench")]
    tracker: Option<String>,
    /// A bench file: the supplies' and tracker's ports, the coil chain and
    /// every joint's wires on the supplies' outputs (any number of joints).
    #[arg(long)]
    bench: Option<PathBuf>,
    /// A single-part scenario (e.g. sine-0.04).
    #[arg(long, default_value = "sine-0.04")]
    scenario: String,
    /// The joint-axis file of `smartjoint calibrate-axis` (without it: the
    /// tracker's x axis, and a warning). With --bench, each joint names its own.
    #[arg(long, conflicts_with = "bench")]
    axis: Option<PathBuf>,
    #[command(flatten)]
    deadline: DeadlineArgs,
    /// Output directory for the CSV log.
    #[arg(long, default_value = "out/run")]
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
        Err(format!("{s} is out of range: allowed above 0, up to 100"))
    }
}

impl DeadlineArgs {
    fn policy(&self) -> DeadlinePolicy {
        DeadlinePolicy::new(self.max_late_periods, self.max_overruns)
    }
}

/// A scenario the real-time loop can run: one part, one reference per joint.
fn bench_scenario(name: &str) -> Result<(Scenario, Vec<JointReference>, f64), CliError> {
    let sc = scenario::by_name(name)?.ok_or_else(|| {
        CliError::Usage(format!(
            "no scenario `{name}` (`smartjoint simulate list` lists them)"
        ))
    })?;
    match sc.segments.as_slice() {
        [seg] if seg.references.len() == sc.joints => {
            let (references, duration) = (seg.references.clone(), seg.duration_s);
            Ok((sc, references, duration))
        }
        _ => Err(CliError::Usage(format!(
            "`{name}` has several parts; the bench loop runs one part"
        ))),
    }
}

fn bench_controller(sc: &Scenario) -> Result<(JointController<f64>, f64), CliError> {
    let cfg = sc.bench_controller()?;
    Ok((JointController::new(cfg), cfg.params().sample_period_s))
}

/// Each joint's reference, known as a function of time: the controller's
/// preview sees its whole window.
fn previewed(
    references: &[JointReference],
    period_s: f64,
) -> Vec<bench::Previewed<impl FnMut(f64) -> f64 + '_>> {
    references
        .iter()
        .map(|r| bench::Previewed::new(move |t| r.at(t), period_s))
        .collect()
}

/// The bench loop's CSV log in `out`, a directory already proven by
/// `files::prepare_dir` (the log itself may be a device or a pipe).
fn create_log(out: &Path, file: &str) -> Result<(PathBuf, BufWriter<File>), CliError> {
    let path = out.join(file);
    let f =
        File::create(&path).map_err(|e| CliError::Output(format!("{}: {e}", path.display())))?;
    Ok((path, BufWriter::new(f)))
}

/// Both devices, each of which must identify itself before anything is switched on.
pub(crate) fn connect(
    psu: &str,
    tracker: &str,
) -> Result<(CpxSupply<Port>, AuroraTracker<Port>), CliError> {
    Ok(bench::connect_pair(psu, tracker)?)
}

/// Reads and checks an axis file ([`AxisFile::from_toml`]); the error names the file.
fn read_axis(path: &Path) -> Result<AxisFile, CliError> {
    let text = files::read_text(path, files::MAX_PARAMETER_FILE_BYTES)
        .map_err(|e| CliError::Usage(format!("{}: {e}", path.display())))?;
    AxisFile::from_toml(&text).map_err(|e| CliError::Usage(format!("{}: {e}", path.display())))
}

/// Reads and checks a bench file ([`BenchDescription`]); every error names the file.
fn read_bench(path: &Path) -> Result<BenchDescription, CliError> {
    let bad = |what: String| CliError::Usage(format!("{}: {what}", path.display()));
    let text =
        files::read_text(path, files::MAX_PARAMETER_FILE_BYTES).map_err(|e| bad(e.to_string()))?;
    let dir = path.parent().unwrap_or(Path::new(""));
    BenchDescription::from_toml(&text, dir).map_err(|e| bad(e.to_string()))
}

/// The output guard over `bank`'s lines: a second process that switches
/// every output off if this one dies without doing so (`bench::watchdog`).
/// No guard, no run: it is spawned before any output is switched on.
pub(crate) fn guarded(
    bank: SupplyBank<Port>,
    ports: &[String],
) -> Result<Guarded<SupplyBank<Port>>, CliError> {
    use std::os::fd::{AsRawFd, BorrowedFd};
    let mut program = std::process::Command::new("/proc/self/exe");
    program.arg(crate::guard_cmd::SUBCOMMAND);
    for port in ports {
        program.arg("--name").arg(port);
    }
    // SAFETY: each descriptor stays open as long as `bank` (moved into the
    // result, after the guard has its own duplicates).
    let lines: Vec<_> = bank
        .supplies()
        .iter()
        .map(|s| unsafe { BorrowedFd::borrow_raw(s.port().as_raw_fd()) })
        .collect();
    let guard = OutputGuard::spawn(program, &lines)
        .map_err(|e| CliError::Failed(format!("cannot start the output guard: {e}")))?;
    Ok(Guarded::new(bank, guard))
}

fn ending_text(ending: &Ending) -> String {
    match ending {
        Ending::Completed => "completed".into(),
        Ending::Interrupted(sig) => {
            format!("interrupted by {}", signals::name(signals::from_flag(*sig)))
        }
        Ending::Failed(f) => format!("failed: {f}"),
        other => format!("{other:?}"),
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
        Ending::Failed(f) => {
            // A stopped process finds itself late, or a device read's deadline passed meanwhile.
            let timing = matches!(f, Failure::Deadline { .. } | Failure::Overruns(_))
                || f.to_string().contains("timed out");
            let cause = if timing && signals::was_continued() {
                "the process was stopped (SIGSTOP or a debugger) and continued: "
            } else {
                ""
            };
            Err(CliError::Bench(format!(
                "{cause}{f} (both outputs off, confirmed; {logged})"
            )))
        }
        // An ending this command does not know yet is not a success.
        other => Err(CliError::Bench(format!(
            "ended: {other:?} (both outputs off, confirmed; {logged})"
        ))),
    }
}

/// The emulated bench of `rig --virtual`: `joints` simulated joints in series,
/// mounted as `--mount-deg` says, with the EMT's noise unless `--ideal-sensors`.
fn virtual_world(
    args: &RigArgs,
    sc: &Scenario,
    joints: usize,
    mounting: Quat,
) -> Result<VirtualRig, CliError> {
    let world = VirtualRig::chain(&vec![sc.plant; joints], virtual_rig::FREEZE_TAG, mounting)
        .map_err(|e| CliError::Failed(e.to_string()))?;
    if args.ideal_sensors {
        return Ok(world);
    }
    world
        .with_sensor_noise(&sc.plant.sensors, args.seed)
        .map_err(|e| CliError::Failed(e.to_string()))
}

/// The drivers on the emulated bench: one CPX200DP per joint (joint j's
/// wires on supply j's outputs 1 and 2) and the tracker's coil chain, read
/// about the axis file's axis or, without one, the setup's true axis.
pub(crate) fn connect_virtual(
    world: &VirtualRig,
    axis: Option<AxisFile>,
    joints: usize,
) -> Result<(SupplyBank<Port>, EmtChainReader<Port>), CliError> {
    let mut supplies = Vec::with_capacity(joints);
    for psu in &world.psus {
        supplies.push(connect_supply(psu.path())?);
    }
    let bank = SupplyBank::one_per_joint(supplies).map_err(|e| CliError::Failed(e.to_string()))?;
    let tracker = connect_tracker(world.tracker.path())?;
    // The chain's joints all bend about the setup's one axis (a planar tool).
    let (joint_axis, zero_rad) =
        axis.map_or((world.joint_axis(), 0.0), |a| (a.joint_axis, a.zero_rad));
    let sensor = EmtChainReader::new(tracker, world.chain_handles(), vec![joint_axis; joints])
        .and_then(|c| c.with_zeros_rad(vec![zero_rad; joints]))
        .map_err(|e| CliError::Failed(e.to_string()))?;
    Ok((bank, sensor))
}

pub fn rig(args: RigArgs) -> Result<(), CliError> {
    let stop = signals::stop_flag()?;
    let (sc, references, duration_s) = bench_scenario(&args.scenario)?;
    let (controller, period_s) = bench_controller(&sc)?;
    let config = LoopConfig::new(period_s, duration_s)
        .with_speed(args.speed)
        .with_deadline(match args.deadline_policy {
            Deadline::On => Some(args.deadline.policy()),
            Deadline::Auto if args.speed == 1.0 => Some(args.deadline.policy()),
            Deadline::Auto | Deadline::Off => None,
        });
    config
        .validate()
        .map_err(|e| CliError::Usage(format!("--speed or the scenario: {e}")))?;
    let axis = args.axis.as_deref().map(read_axis).transpose()?;
    let mounting = mounting_from_deg(&args.mount)?;
    // A log directory that cannot take the log is found before any device starts.
    smartjoint::experiments::files::prepare_dir(&args.out, &[])?;
    let joints = references.len();
    let mut world = virtual_world(&args, &sc, joints, mounting)?;
    let (mut bank, mut sensor) = connect_virtual(&world, axis, joints)?;
    let (log_path, mut log) = create_log(&args.out, &format!("rig-{}.csv", args.scenario))?;
    let mut sq = vec![0.0; joints];
    let mut n = 0usize;
    let mut controllers = vec![controller; joints];
    let mut setpoints = previewed(&references, period_s);
    let report = bench::run(
        &mut controllers,
        &mut setpoints,
        &mut bank,
        &mut sensor,
        config,
        &mut log,
        &stop,
        |t| {
            // The error of each true angle at the start of the sample just run.
            for ((sq, r), rig) in sq.iter_mut().zip(&references).zip(&world.rigs) {
                let e = r.at(t - period_s) - rig.angle_rad();
                *sq += e * e;
            }
            n += 1;
            world.advance(period_s).map_err(|e| e.to_string())
        },
    );
    drop(log);
    let per_joint: Vec<f64> = sq.iter().map(|s| (s / n.max(1) as f64).sqrt()).collect();
    let rms = (n > 0).then(|| (sq.iter().sum::<f64>() / (n * joints) as f64).sqrt());
    let outputs_on = world.outputs_on();
    let deadline_on = config.deadline.is_some();
    if !deadline_on && report.overruns > 0 {
        // Overruns are expected when the rig runs faster than its devices answer;
        // say so, rather than let "completed" read as "on time".
        warn(format!(
            "smartjoint: rig: {} of {} periods overran; the deadline policy is off at --speed {} (`--deadline-policy on` makes an overrun a fault)",
            report.overruns, report.samples, args.speed
        ));
    }
    finish(
        &args.scenario,
        &report,
        &log_path,
        serde_json::json!({
            "deadline_policy": if deadline_on { "on" } else { "off" },
            "speed": args.speed,
            "ideal_sensors": args.ideal_sensors,
            "rms_error_rad": rms,
            "joints_rms_error_rad": (n > 0).then_some(per_joint),
            "emulated_outputs_on": outputs_on,
        }),
    )
}

/// The bench `run` drives, read from a bench file or from `--psu` and
/// `--tracker`, every file checked before any device is opened.
struct Plan {
    supply_ports: Vec<String>,
    wires: Vec<[WireOutput; 2]>,
    tracker_port: String,
    /// The coil chain, base first (`None`: the tracker's first two handles).
    chain: Option<Vec<u8>>,
    axes: Vec<Option<AxisFile>>,
}

impl Plan {
    fn from_args(args: &RunArgs, joints: usize) -> Result<Self, CliError> {
        if let Some(path) = &args.bench {
            let b = read_bench(path)?;
            if b.joints() != joints {
                return Err(CliError::Usage(format!(
                    "{}: {} joints, but `{}` has {joints}",
                    path.display(),
                    b.joints(),
                    args.scenario
                )));
            }
            return Ok(Self {
                axes: b
                    .axis_paths()
                    .iter()
                    .map(|p| p.as_deref().map(read_axis).transpose())
                    .collect::<Result<_, _>>()?,
                supply_ports: b.supplies().to_vec(),
                wires: b.wires().to_vec(),
                tracker_port: b.tracker().to_owned(),
                chain: Some(b.chain().to_vec()),
            });
        }
        let (Some(psu), Some(tracker)) = (&args.psu, &args.tracker) else {
            return Err(CliError::Usage(
                "`run` needs --bench FILE, or --psu and --tracker".into(),
            ));
        };
        if bench::setup::same_device(psu, tracker) {
            return Err(CliError::Usage(format!(
                "--psu {psu} and --tracker {tracker} are one device: each needs its own port"
            )));
        }
        if joints != 1 {
            return Err(CliError::Usage(format!(
                "`{}` has {joints} joints: describe the bench's supplies in a --bench file",
                args.scenario
            )));
        }
        let axis = args.axis.as_deref().map(read_axis).transpose()?;
        Ok(Self {
            supply_ports: vec![psu.clone()],
            wires: vec![[Output::One, Output::Two].map(|output| WireOutput::new(0, output))],
            tracker_port: tracker.clone(),
            chain: None,
            axes: vec![axis],
        })
    }

    /// Connects the supplies (the output guard started over them before
    /// any current) and the tracker; a stop meanwhile ends the command.
    fn connect(
        self,
        stop: &AtomicUsize,
    ) -> Result<(Guarded<SupplyBank<Port>>, EmtChainReader<Port>), CliError> {
        let mut supplies = Vec::with_capacity(self.supply_ports.len());
        for port in &self.supply_ports {
            supplies.push(connect_supply(port)?);
            signals::check_before_start(stop, "connecting the supplies")?;
        }
        let bank =
            SupplyBank::new(supplies, self.wires).map_err(|e| CliError::Usage(e.to_string()))?;
        let bank = guarded(bank, &self.supply_ports)?;
        let tracker = connect_tracker(&self.tracker_port)?;
        signals::check_before_start(stop, "connecting the tracker")?;
        let chain = match self.chain {
            Some(c) => c,
            None => match tracker.handles() {
                [base, tip, ..] => vec![*base, *tip],
                handles => {
                    return Err(CliError::Failed(format!(
                        "the tracker reports {} enabled sensors; a joint needs a base and a tip",
                        handles.len()
                    )))
                }
            },
        };
        if self.axes.iter().any(Option::is_none) {
            warn("no --axis: the joint axis is taken as the tracker's x axis (`smartjoint calibrate-axis` fits it)");
        }
        let (joint_axes, zeros): (Vec<_>, Vec<_>) = self
            .axes
            .iter()
            .map(|a| a.map_or(([1.0, 0.0, 0.0], 0.0), |a| (a.joint_axis, a.zero_rad)))
            .unzip();
        let sensor = EmtChainReader::new(tracker, chain, joint_axes)
            .and_then(|c| c.with_zeros_rad(zeros))
            .map_err(|e| CliError::Usage(e.to_string()))?;
        Ok((bank, sensor))
    }
}

pub fn run(args: RunArgs) -> Result<(), CliError> {
    let stop = signals::stop_flag()?;
    let (sc, references, duration_s) = bench_scenario(&args.scenario)?;
    let (controller, period_s) = bench_controller(&sc)?;
    let config = LoopConfig::new(period_s, duration_s).with_deadline(Some(args.deadline.policy()));
    let plan = Plan::from_args(&args, references.len())?;
    // A log directory that cannot take the log is found before any device is opened.
    smartjoint::experiments::files::prepare_dir(&args.out, &[])?;
    signals::check_before_start(&stop, "reading the files")?;
    let (mut bank, mut sensor) = plan.connect(&stop)?;
    let (log_path, mut log) = create_log(&args.out, &format!("run-{}.csv", args.scenario))?;
    let mut controllers = vec![controller; references.len()];
    let mut setpoints = previewed(&references, period_s);
    let report = bench::run(
        &mut controllers,
        &mut setpoints,
        &mut bank,
        &mut sensor,
        config,
        &mut log,
        &stop,
        |_| Ok::<(), std::convert::Infallible>(()),
    );
    drop(log);
    finish(&args.scenario, &report, &log_path, serde_json::json!({}))
}
