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
    /// Print a complete parameter file with the defaults, to edit.
    Params {
        /// Which file.
        #[arg(value_enum)]
        which: ParamsKind,
    },
    /// The virtual rig over emulated devices (not built yet).
    Rig,
    /// Drive the real bench (not built yet).
    Run,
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
        Command::Simulate { scenario, controller, interlock, plant_params, controller_params, seed, out } => {
            simulate(&scenario, controller, interlock, plant_params, controller_params, seed, &out)
        }
        Command::Params { which } => {
            let plant = PlantParams::thesis_joint();
            match which {
                ParamsKind::Plant => print!("{}", config::plant_toml(&plant)),
                ParamsKind::Controller => print!("{}", config::controller_toml(&ControllerParams::for_wire(&plant.wire))),
            }
            Ok(())
        }
        Command::Emulate { log, device } => emulate(device, log),
        Command::Rig | Command::Run => Err(
            "`rig` and `run` are not built yet: the drivers and emulators exist, the real-time loop does not".into(),
        ),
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
