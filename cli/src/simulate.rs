//! `smartjoint simulate SCENARIO`: one scenario, its figures as JSON on stdout.

use crate::error::CliError;
use crate::output::{json, say};
use indicatif::ProgressBar;
use smartjoint::core::ControllerParams;
use smartjoint::experiments::run::SensorKind;
use smartjoint::experiments::scenario::{self, ControllerKind};
use smartjoint::experiments::{config, files, metrics, report};
use std::path::PathBuf;
use std::time::Duration;

/// Run one scenario and print its figures.
#[derive(clap::Args)]
pub struct Args {
    /// Scenario name (e.g. sine-0.04); `smartjoint simulate list` lists them.
    scenario: String,
    /// Controller.
    #[arg(long, default_value = "dismc", value_parser = controller_kind())]
    controller: ControllerKind,
    /// Override the scenario's interlock.
    #[arg(long, value_enum)]
    interlock: Option<OnOff>,
    /// Override the scenario's position sensor: the 0.6° encoder, or the EMT
    /// chain (40 Hz, noise, lost frames) that `rig --virtual` emulates.
    #[arg(long, value_enum)]
    sensor: Option<Sensor>,
    /// Switch the controller's reference preview off (`off`), or on where the
    /// scenario has it off (`on`; the controller parameters must have one).
    #[arg(long, value_enum)]
    preview: Option<OnOff>,
    /// Plant parameter file (TOML; `smartjoint params plant` prints one).
    #[arg(long)]
    plant_params: Option<PathBuf>,
    /// Controller parameter file (TOML; `smartjoint params controller` prints one).
    #[arg(long)]
    controller_params: Option<PathBuf>,
    /// The controller's own model: the `[wire]` table of this plant file
    /// (default: the nominal thesis Table 1 wire, whatever --plant-params says).
    #[arg(long)]
    controller_model: Option<PathBuf>,
    /// Seed of the sensor noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output directory for the CSV and SVG.
    #[arg(long, default_value = "out")]
    out: PathBuf,
}

/// `--controller`: the model's own list of controllers (`ControllerKind`), by name.
pub(crate) fn controller_kind() -> impl clap::builder::TypedValueParser<Value = ControllerKind> {
    use clap::builder::TypedValueParser as _;
    clap::builder::PossibleValuesParser::new(ControllerKind::NAMED.map(ControllerKind::name))
        .try_map(|name| ControllerKind::from_name(&name).ok_or("not a controller"))
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum Sensor {
    Encoder,
    Emt,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum OnOff {
    On,
    Off,
}

pub fn run(args: Args) -> Result<(), CliError> {
    let scenarios = scenario::all()?;
    if args.scenario == "list" {
        for s in &scenarios {
            say(format!("{:22} {}", s.name, s.description))?;
        }
        return Ok(());
    }
    let mut sc = scenarios
        .into_iter()
        .find(|s| s.name == args.scenario)
        .ok_or_else(|| {
            CliError::Usage(format!(
                "no scenario `{}` (`smartjoint simulate list` lists them)",
                args.scenario
            ))
        })?;
    if let Some(path) = &args.plant_params {
        sc.set_plant(config::read(&path.to_string_lossy(), config::parse_plant)?);
    }
    if let Some(i) = args.interlock {
        sc.interlock = matches!(i, OnOff::On);
    }
    if let Some(sensor) = args.sensor {
        sc.sensor = match sensor {
            Sensor::Encoder => SensorKind::Encoder,
            Sensor::Emt => SensorKind::Emt,
        };
    }
    if let Some(p) = args.preview {
        sc.preview = matches!(p, OnOff::On);
    }
    // The controller keeps its own model whatever the plant file says.
    if let Some(path) = &args.controller_model {
        sc.controller_model = config::read(&path.to_string_lossy(), config::parse_plant)?.wire;
    }
    let model = sc.controller_model;
    let base = match &args.controller_params {
        Some(path) => config::read(&path.to_string_lossy(), |p, t| {
            config::parse_controller(p, t, &model)
        })?,
        None => ControllerParams::for_wire(&model),
    };
    let kind = args.controller;
    // A PID file run as a DISMC would be labelled with a law that did not run.
    if !kind.fits(&base) {
        return Err(CliError::Usage(format!(
            "--controller {}: the controller file's law is the PID; run it with --controller pid or pid-preview",
            kind.name()
        )));
    }
    let params = kind.params(base);
    // Asked for, a preview the controller cannot have is an error, not ignored.
    if matches!(args.preview, Some(OnOff::On)) && params.preview.is_none() {
        let hint = match kind {
            ControllerKind::Pid => "; `pid-preview` is the PID with one",
            ControllerKind::DismcThesis => ": the thesis' law has none",
            _ => ": its parameters have no [preview] table",
        };
        return Err(CliError::Usage(format!(
            "--preview on: `{}` has no preview{hint}",
            kind.name()
        )));
    }
    let stem = format!("{}-{}", sc.name, kind.name());
    let (csv, svg) = (format!("{stem}.csv"), format!("{stem}.svg"));
    // Before the run: an unusable --out fails now, not after the work.
    files::prepare_dir(&args.out, &[&csv, &svg])?;
    let spinner = ProgressBar::new_spinner();
    spinner.enable_steady_tick(Duration::from_millis(200));
    spinner.set_message(format!("simulating {} with {}", sc.name, kind.name()));
    let run = scenario::run(&sc, params, args.seed)?;
    spinner.finish_and_clear();
    report::write_csv(&args.out.join(&csv), &run)?;
    report::write_svg(
        &args.out.join(&svg),
        &format!("{} — {}", sc.name, kind.name()),
        &run,
    )
    .map_err(|e| CliError::Output(e.to_string()))?;
    let m = metrics::metrics(&run);
    json(&report::ScenarioSummary::new(&sc, kind.name(), &m))
}
