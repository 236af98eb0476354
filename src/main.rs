//! The `smartjoint` command line: the thesis experiments on the simulated
//! rig (`thesis`, `simulate`, `params`); the hardware commands are not built yet.

use clap::{Parser, Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use smartjoint::core::ControllerParams;
use smartjoint::hw::pty::{Emulator, LineDevice, Logged};
use smartjoint::hw::{aurora_device::AuroraDevice, cpx_device::CpxDevice, emt};
use smartjoint::model::scenario::{self, ControllerKind};
use smartjoint::model::{config, metrics, report, suite, PlantParams};
use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

#[derive(Parser)]
#[command(
    name = "smartjoint",
    version,
    about = "DISMC control of an antagonistic SMA smart joint"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Re-run every thesis experiment on the simulated rig (CSV, SVG, report.md, summary.json).
    Thesis {
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Seed of the sensor noise.
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
    /// Run one scenario and print its figures.
    Simulate {
        /// Scenario name (e.g. sine-0.04); `smartjoint simulate list` lists them.
        scenario: String,
        /// Controller.
        #[arg(long, value_enum, default_value_t = Controller::Dismc)]
        controller: Controller,
        /// Override the scenario's interlock.
        #[arg(long, value_enum)]
        interlock: Option<OnOff>,
        /// Plant parameter file (TOML; `smartjoint params plant` prints one).
        #[arg(long)]
        plant_params: Option<PathBuf>,
        /// Controller parameter file (TOML; `smartjoint params controller` prints one).
        #[arg(long)]
        controller_params: Option<PathBuf>,
        /// Seed of the sensor noise.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Output directory for the CSV and SVG.
        #[arg(long, default_value = "out")]
        out: PathBuf,
    },
    /// Monte Carlo robustness: plant parameters drawn around nominal, DISMC and PID on each draw.
    #[command(args_conflicts_with_subcommands = true)]
    Robustness {
        #[command(subcommand)]
        merge: Option<RobustnessCmd>,
        /// Number of draws.
        #[arg(long, default_value_t = 100)]
        runs: u64,
        /// Relative spread of each parameter (0.1 = ±10 %).
        #[arg(long, default_value_t = 0.1)]
        spread: f64,
        /// Scenario.
        #[arg(long, default_value = "sine-0.04")]
        scenario: String,
        /// Seed of the draws.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Run only shard i of n (e.g. 2/4) of the draws.
        #[arg(long)]
        shard: Option<String>,
        /// Output directory (robustness.json, robustness.svg).
        #[arg(long, default_value = "out")]
        out: PathBuf,
    },
    /// Print a complete parameter file with the defaults, to edit.
    Params {
        /// Which file.
        #[arg(value_enum)]
        which: ParamsKind,
    },
    /// The full stack (drivers, real-time loop, controller) over emulated devices driven by the rig's physics.
    Rig {
        /// Required: the emulated bench (there is no other kind yet).
        #[arg(long = "virtual")]
        virtual_rig: bool,
        /// A single-part scenario (e.g. sine-0.04).
        #[arg(long, default_value = "sine-0.04")]
        scenario: String,
        /// Run simulated time this many times faster than the wall clock.
        #[arg(long, default_value_t = 1.0)]
        speed: f64,
        /// Output directory for the CSV log.
        #[arg(long, default_value = "out")]
        out: PathBuf,
    },
    /// Drive the real bench: a CPX200DP (output 1 → SMA_B, 2 → SMA_R) and an Aurora (handles base, tip).
    Run {
        /// The supply's serial port.
        #[arg(long)]
        psu: String,
        /// The tracker's serial port.
        #[arg(long)]
        tracker: String,
        /// A single-part scenario (e.g. sine-0.04).
        #[arg(long, default_value = "sine-0.04")]
        scenario: String,
        /// Output directory for the CSV log.
        #[arg(long, default_value = "out")]
        out: PathBuf,
    },
    /// Start a device emulator on a pseudo-terminal, print its path, serve until killed.
    Emulate {
        /// Write every received command line to stderr.
        #[arg(long)]
        log: bool,
        #[command(subcommand)]
        device: EmulatedDevice,
    },
}

#[derive(Subcommand)]
enum EmulatedDevice {
    /// The Aim-TTi CPX200DP supply.
    Psu {
        /// Load resistance on both outputs, Ω (the wires).
        #[arg(long, default_value_t = 0.9)]
        load_ohm: f64,
    },
    /// The NDI Aurora tracker with 5-DOF sensors on handles 0x0A, 0x0B, …
    Aurora {
        /// Number of sensors.
        #[arg(long, default_value_t = 2)]
        sensors: usize,
        /// `Freeze Tag:` of VER 0 ("AURORA Rev 008" makes scikit-surgerynditracker use TX).
        #[arg(long, default_value = "AURORA Rev 015")]
        freeze_tag: String,
        /// Bend of each sensor relative to the previous one about x, degrees.
        #[arg(long, default_value_t = 0.0)]
        bend_deg: f64,
        /// Report this handle (hex, e.g. 0B) as MISSING.
        #[arg(long)]
        missing: Option<String>,
    },
}

#[derive(Subcommand)]
enum RobustnessCmd {
    /// Combine the JSON files of the shards of one study.
    Merge {
        /// The shards' robustness.json files.
        files: Vec<PathBuf>,
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: PathBuf,
    },
}

#[derive(Clone, Copy, ValueEnum)]
enum Controller {
    Dismc,
    DismcNoDob,
    DismcThesis,
    Pid,
}

impl Controller {
    fn kind(self) -> ControllerKind {
        match self {
            Self::Dismc => ControllerKind::Dismc,
            Self::DismcNoDob => ControllerKind::DismcNoDob,
            Self::DismcThesis => ControllerKind::DismcThesis,
            Self::Pid => ControllerKind::Pid,
        }
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum OnOff {
    On,
    Off,
}

#[derive(Clone, Copy, ValueEnum)]
enum ParamsKind {
    Plant,
    Controller,
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("smartjoint: {message}");
            ExitCode::from(2)
        }
    }
}

fn run(cli: Cli) -> Result<(), String> {
    match cli.command {
        Command::Thesis { out, seed } => thesis(&out, seed),
        Command::Simulate {
            scenario,
            controller,
            interlock,
            plant_params,
            controller_params,
            seed,
            out,
        } => simulate(
            &scenario,
            controller,
            interlock,
            plant_params,
            controller_params,
            seed,
            &out,
        ),
        Command::Robustness {
            merge,
            runs,
            spread,
            scenario,
            seed,
            threads,
            shard,
            out,
        } => match merge {
            Some(RobustnessCmd::Merge { files, out }) => robustness_merge(&files, &out),
            None => robustness(
                runs,
                spread,
                &scenario,
                seed,
                threads,
                shard.as_deref(),
                &out,
            ),
        },
        Command::Params { which } => {
            let plant = PlantParams::thesis_joint();
            match which {
                ParamsKind::Plant => print!("{}", config::plant_toml(&plant)),
                ParamsKind::Controller => print!(
                    "{}",
                    config::controller_toml(&ControllerParams::for_wire(&plant.wire))
                ),
            }
            Ok(())
        }
        Command::Emulate { log, device } => emulate(device, log),
        Command::Rig {
            virtual_rig,
            scenario,
            speed,
            out,
        } => {
            if !virtual_rig {
                return Err(
                    "`rig` needs --virtual (for the real bench use `smartjoint run`)".into(),
                );
            }
            rig_virtual(&scenario, speed, &out)
        }
        Command::Run {
            psu,
            tracker,
            scenario,
            out,
        } => run_real(&psu, &tracker, &scenario, &out),
    }
}

fn thesis(out: &std::path::Path, seed: u64) -> Result<(), String> {
    let start = Instant::now();
    let bar = ProgressBar::new(0);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs {elapsed}")
            .map_err(|e| e.to_string())?,
    );
    let result = suite::run_suite(out, seed, &|done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    })
    .map_err(|e| e.to_string())?;
    bar.finish_and_clear();
    println!("{}", result.report_md);
    println!(
        "wrote {} runs to {} (CSV, SVG, report.md, summary.json) in {:.1} s",
        result.summary.scenarios.len(),
        out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

fn simulate(
    name: &str,
    controller: Controller,
    interlock: Option<OnOff>,
    plant_params: Option<PathBuf>,
    controller_params: Option<PathBuf>,
    seed: u64,
    out: &std::path::Path,
) -> Result<(), String> {
    let scenarios = scenario::all().map_err(|e| e.to_string())?;
    if name == "list" {
        for s in &scenarios {
            println!("{:22} {}", s.name, s.description);
        }
        return Ok(());
    }
    let mut sc = scenarios
        .into_iter()
        .find(|s| s.name == name)
        .ok_or_else(|| format!("no scenario `{name}` (`smartjoint simulate list` lists them)"))?;
    if let Some(path) = plant_params {
        let path = path.to_string_lossy().into_owned();
        let mut plant = config::read(&path, config::parse_plant).map_err(|e| e.to_string())?;
        // The scenario's own mechanics (a hard stop, the single-wire bench) stay.
        plant.joint.hard_stop_rad = sc.plant.joint.hard_stop_rad;
        plant.joint.resetting_wire = sc.plant.joint.resetting_wire;
        sc.plant = plant;
    }
    if let Some(i) = interlock {
        sc.interlock = matches!(i, OnOff::On);
    }
    // The controller keeps its nominal model (thesis Table 1) whatever the plant file says.
    let nominal = PlantParams::thesis_joint().wire;
    let base = match controller_params {
        Some(path) => {
            let path = path.to_string_lossy().into_owned();
            config::read(&path, |p, t| config::parse_controller(p, t, &nominal))
                .map_err(|e| e.to_string())?
        }
        None => ControllerParams::for_wire(&nominal),
    };
    let kind = controller.kind();
    let spinner = ProgressBar::new_spinner();
    spinner.enable_steady_tick(Duration::from_millis(200));
    spinner.set_message(format!("simulating {} with {}", sc.name, kind.name()));
    let run = scenario::run(&sc, kind.params(base), seed).map_err(|e| e.to_string())?;
    spinner.finish_and_clear();
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let stem = format!("{}-{}", sc.name, kind.name());
    report::write_csv(&out.join(format!("{stem}.csv")), &run).map_err(|e| e.to_string())?;
    report::write_svg(
        &out.join(format!("{stem}.svg")),
        &format!("{} — {}", sc.name, kind.name()),
        &run,
    )?;
    let m = metrics::metrics(&run);
    let entry = report::ScenarioSummary::new(&sc, kind.name(), &m);
    println!(
        "{}",
        serde_json::to_string_pretty(&entry).map_err(|e| e.to_string())?
    );
    Ok(())
}

/// Serves `device` (logged or not) until the process is killed.
fn serve<D: LineDevice>(device: D, log: bool) -> Result<(), String> {
    if log {
        announce_and_wait(Emulator::spawn(Logged(device)).map_err(|e| e.to_string())?)
    } else {
        announce_and_wait(Emulator::spawn(device).map_err(|e| e.to_string())?)
    }
}

/// Prints the device path for the client and keeps the emulator alive.
fn announce_and_wait<D: LineDevice>(emu: Emulator<D>) -> Result<(), String> {
    println!("{}", emu.path());
    std::io::stdout().flush().map_err(|e| e.to_string())?;
    loop {
        std::thread::park();
    }
}

fn emulate(device: EmulatedDevice, log: bool) -> Result<(), String> {
    match device {
        EmulatedDevice::Psu { load_ohm } => {
            let mut psu = CpxDevice::new();
            psu.set_load(1, load_ohm);
            psu.set_load(2, load_ohm);
            serve(psu, log)
        }
        EmulatedDevice::Aurora {
            sensors,
            freeze_tag,
            bend_deg,
            missing,
        } => {
            let mut tracker = AuroraDevice::new(sensors, &freeze_tag);
            let mut axis = [0.0, 0.0, 1.0];
            for s in &mut tracker.sensors {
                s.axis = axis;
                axis = emt::rotate(axis, [1.0, 0.0, 0.0], bend_deg.to_radians());
            }
            if let Some(h) = missing {
                let h = u8::from_str_radix(&h, 16)
                    .map_err(|_| format!("--missing takes a hex handle, not `{h}`"))?;
                let s = tracker
                    .sensors
                    .iter_mut()
                    .find(|s| s.handle == h)
                    .ok_or(format!("no handle {h:02X}"))?;
                s.missing = true;
            }
            serve(tracker, log)
        }
    }
}

/// A scenario the real-time loop can run: one joint, one part.
fn bench_scenario(
    name: &str,
) -> Result<
    (
        scenario::Scenario,
        smartjoint::model::run::JointReference,
        f64,
    ),
    String,
> {
    let sc = scenario::by_name(name)
        .map_err(|e| e.to_string())?
        .ok_or_else(|| format!("no scenario `{name}` (`smartjoint simulate list` lists them)"))?;
    match (sc.joints, sc.segments.as_slice()) {
        (1, [seg]) => {
            let reference = seg.references[0].clone();
            let duration = seg.duration_s;
            Ok((sc, reference, duration))
        }
        _ => Err(format!(
            "`{name}` has several joints or parts; the bench loop runs one joint and one part"
        )),
    }
}

fn bench_controller(
    sc: &scenario::Scenario,
) -> Result<smartjoint::core::JointController<f64>, String> {
    let mut p = ControllerParams::for_wire(&PlantParams::thesis_joint().wire);
    if !sc.interlock {
        p.interlock_threshold_c = None;
    }
    let cfg = smartjoint::core::JointConfig::try_new(PlantParams::thesis_joint().wire, p)
        .map_err(|e| e.to_string())?;
    Ok(smartjoint::core::JointController::new(cfg))
}

fn print_report(
    name: &str,
    r: &smartjoint::hw::rt::LoopReport,
    log: &std::path::Path,
    extra: serde_json::Value,
) {
    let ending = match &r.ending {
        smartjoint::hw::rt::Ending::Completed => "completed".to_string(),
        smartjoint::hw::rt::Ending::Interrupted => "interrupted".to_string(),
        smartjoint::hw::rt::Ending::Failed(e) => format!("failed: {e}"),
    };
    let mut v = serde_json::json!({
        "scenario": name,
        "samples": r.samples,
        "overruns": r.overruns,
        "jitter_ms": {"p50": r.jitter_ms.0, "p99": r.jitter_ms.1, "max": r.jitter_ms.2},
        "ending": ending,
        "outputs_confirmed_off": r.outputs_confirmed_off,
        "log": log.display().to_string(),
    });
    if let (Some(o), Some(e)) = (v.as_object_mut(), extra.as_object()) {
        o.extend(e.clone());
    }
    println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
    if !r.outputs_confirmed_off {
        eprintln!(
            "DANGER: both outputs could NOT be confirmed off: {}",
            r.shutdown_error.as_deref().unwrap_or("?")
        );
    }
}

/// The bench loop's CSV log in `out`.
fn create_log(
    out: &std::path::Path,
    file: &str,
) -> Result<(PathBuf, std::io::BufWriter<std::fs::File>), String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let path = out.join(file);
    let f = std::fs::File::create(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok((path, std::io::BufWriter::new(f)))
}

/// Prints the report and turns a failed run into the command's error.
fn finish_bench(
    name: &str,
    r: &smartjoint::hw::rt::LoopReport,
    log: &std::path::Path,
    extra: serde_json::Value,
) -> Result<(), String> {
    print_report(name, r, log, extra);
    match &r.ending {
        smartjoint::hw::rt::Ending::Failed(e) => Err(e.clone()),
        _ => Ok(()),
    }
}

fn stop_flag() -> std::sync::Arc<std::sync::atomic::AtomicBool> {
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let s = stop.clone();
    // A second handler cannot be set; then Ctrl-C just kills the process as usual.
    let _ = ctrlc::set_handler(move || s.store(true, std::sync::atomic::Ordering::Relaxed));
    stop
}

fn open_port(path: &str) -> Result<serialport::TTYPort, String> {
    serialport::new(path, 9600)
        .timeout(Duration::from_millis(20))
        .open_native()
        .map_err(|e| format!("{path}: {e}"))
}

fn rig_virtual(name: &str, speed: f64, out: &std::path::Path) -> Result<(), String> {
    use smartjoint::hw::{driver, rt, virtual_rig};
    let (sc, reference, duration_s) = bench_scenario(name)?;
    if !(speed.is_finite() && speed > 0.0) {
        return Err("--speed must be > 0".into());
    }
    let mut world = virtual_rig::VirtualRig::new(sc.plant, "AURORA Rev 015")?;
    let timeout = Duration::from_millis(500);
    let mut psu = driver::CpxSupply::connect(open_port(world.psu.path())?, 12.0, timeout)
        .map_err(|e| e.to_string())?;
    let tracker = driver::AuroraTracker::connect(open_port(world.tracker.path())?, true, timeout)
        .map_err(|e| e.to_string())?;
    let mut sensor = rt::EmtJoint::new(tracker, 0x0A, 0x0B, virtual_rig::JOINT_AXIS);
    let mut controller = bench_controller(&sc)?;
    let (log_path, mut log) = create_log(out, &format!("rig-{name}.csv"))?;
    let stop = stop_flag();
    let period = 0.05;
    let mut sq = 0.0;
    let mut n = 0usize;
    let report = rt::run(
        &mut controller,
        &reference,
        &mut psu,
        &mut sensor,
        rt::LoopConfig {
            period_s: period,
            speed,
            duration_s,
        },
        &mut log,
        &stop,
        |t| {
            // The error of the true angle at the start of the sample just run.
            let e = reference.at(t - period) - world.rig.angle_rad();
            sq += e * e;
            n += 1;
            world.advance(period).map_err(|e| e.to_string())
        },
    );
    drop(log);
    let rms = if n > 0 {
        (sq / n as f64).sqrt()
    } else {
        f64::NAN
    };
    let (psu_b, psu_r) = {
        let d = smartjoint::hw::pty::lock(world.psu.device());
        (d.outputs[0].on, d.outputs[1].on)
    };
    finish_bench(
        name,
        &report,
        &log_path,
        serde_json::json!({"speed": speed, "rms_error_rad": rms, "emulated_outputs_on": [psu_b, psu_r]}),
    )
}

fn run_real(
    psu_path: &str,
    tracker_path: &str,
    name: &str,
    out: &std::path::Path,
) -> Result<(), String> {
    use smartjoint::hw::{driver, rt};
    let (sc, reference, duration_s) = bench_scenario(name)?;
    let timeout = Duration::from_millis(500);
    // Both devices must identify themselves before anything is switched on.
    let mut psu = driver::CpxSupply::connect(open_port(psu_path)?, 12.0, timeout)
        .map_err(|e| format!("supply on {psu_path} refused: {e}"))?;
    let tracker = driver::AuroraTracker::connect(open_port(tracker_path)?, true, timeout)
        .map_err(|e| format!("tracker on {tracker_path} refused: {e}"))?;
    let handles = tracker.handles().to_vec();
    let [base, tip, ..] = handles.as_slice() else {
        return Err(format!(
            "the tracker reports {} enabled sensors; a joint needs a base and a tip",
            handles.len()
        ));
    };
    // The joint axis: the tracker's x until a calibration step exists (SPEC §5).
    let mut sensor = rt::EmtJoint::new(tracker, *base, *tip, [1.0, 0.0, 0.0]);
    let mut controller = bench_controller(&sc)?;
    let (log_path, mut log) = create_log(out, &format!("run-{name}.csv"))?;
    let stop = stop_flag();
    let report = rt::run(
        &mut controller,
        &reference,
        &mut psu,
        &mut sensor,
        rt::LoopConfig {
            period_s: 0.05,
            speed: 1.0,
            duration_s,
        },
        &mut log,
        &stop,
        |_| Ok(()),
    );
    drop(log);
    finish_bench(name, &report, &log_path, serde_json::json!({}))
}

fn write_study(
    study: &smartjoint::model::robustness::Study,
    out: &std::path::Path,
    stem: &str,
) -> Result<(), String> {
    use smartjoint::model::robustness;
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let json = serde_json::to_string_pretty(study).map_err(|e| e.to_string())?;
    std::fs::write(out.join(format!("{stem}.json")), json).map_err(|e| e.to_string())?;
    robustness::histogram_svg(&out.join(format!("{stem}.svg")), study)?;
    println!(
        "{}",
        serde_json::to_string_pretty(&serde_json::json!({
            "scenario": study.scenario, "spread": study.spread, "seed": study.seed,
            "draws": study.draws.len() / robustness::CONTROLLERS.len(), "total_runs": study.total_runs,
            "stats": study.stats.iter().map(|(k, s)| (k.clone(), serde_json::to_value(s).unwrap_or_default())).collect::<serde_json::Map<_, _>>(),
        }))
        .unwrap_or_default()
    );
    Ok(())
}

fn robustness(
    runs: u64,
    spread: f64,
    name: &str,
    seed: u64,
    threads: Option<usize>,
    shard: Option<&str>,
    out: &std::path::Path,
) -> Result<(), String> {
    use smartjoint::model::robustness;
    let sc = scenario::by_name(name)
        .map_err(|e| e.to_string())?
        .ok_or_else(|| format!("no scenario `{name}`"))?;
    let (range, stem) = match shard {
        None => (0..runs, "robustness".to_string()),
        Some(s) => {
            let (i, n) = s.split_once('/').ok_or("--shard takes i/n, e.g. 2/4")?;
            let (i, n): (u64, u64) = (
                i.parse().map_err(|_| "--shard i/n: i")?,
                n.parse().map_err(|_| "--shard i/n: n")?,
            );
            let r = robustness::shard_range(runs, i, n).ok_or("--shard i/n needs 1 ≤ i ≤ n")?;
            (r, format!("robustness-shard-{i}-of-{n}"))
        }
    };
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        pool = pool.num_threads(t);
    }
    let pool = pool.build().map_err(|e| e.to_string())?;
    let bar = ProgressBar::new(range.end - range.start);
    let start = Instant::now();
    let study = pool
        .install(|| robustness::run(&sc, spread, seed, runs, range, &|| bar.inc(1)))
        .map_err(|e| e.to_string())?;
    bar.finish_and_clear();
    write_study(&study, out, &stem)?;
    eprintln!(
        "{} draws in {:.1} s",
        study.draws.len() / robustness::CONTROLLERS.len(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

fn robustness_merge(files: &[PathBuf], out: &std::path::Path) -> Result<(), String> {
    use smartjoint::model::robustness;
    let parts = files
        .iter()
        .map(|f| {
            let text = std::fs::read_to_string(f).map_err(|e| format!("{}: {e}", f.display()))?;
            serde_json::from_str::<robustness::Study>(&text)
                .map_err(|e| format!("{}: {e}", f.display()))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let study = robustness::merge(parts)?;
    write_study(&study, out, "robustness")
}
