//! `smartjoint simulate SCENARIO`: one scenario, its figures as JSON on stdout.

use crate::error::CliError;
use crate::output::{json, say};
use indicatif::ProgressBar;
use smartjoint::experiments::run::SensorKind;
use smartjoint::experiments::scenario::{self, ControllerKind};
use smartjoint::experiments::simulate::{self, Request, RequestError};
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
    /// Output directory for the CSV and SVG (its own under out/: `thesis` owns out/ itself).
    #[arg(long, default_value = "out/simulate")]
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
    if args.scenario == "list" {
        for s in &scenario::all()? {
            say(format!("{:22} {}", s.name, s.description))?;
        }
        return Ok(());
    }
    let read_plant = |path: &PathBuf| config::read(&path.to_string_lossy(), config::parse_plant);
    let controller_params = match &args.controller_params {
        Some(path) => {
            let name = path.to_string_lossy().into_owned();
            let text = config::read(&name, |_, t| Ok(t.to_string()))?;
            Some((name, text))
        }
        None => None,
    };
    let request = Request {
        scenario: args.scenario.clone(),
        controller: args.controller,
        interlock: args.interlock.map(|i| matches!(i, OnOff::On)),
        sensor: args.sensor.map(|s| match s {
            Sensor::Encoder => SensorKind::Encoder,
            Sensor::Emt => SensorKind::Emt,
        }),
        preview: args.preview.map(|p| matches!(p, OnOff::On)),
        plant: args.plant_params.as_ref().map(read_plant).transpose()?,
        controller_model: args
            .controller_model
            .as_ref()
            .map(read_plant)
            .transpose()?
            .map(|p| p.wire),
        controller_params,
        seed: args.seed,
    };
    let (sc, params) = simulate::prepare(&request).map_err(|e| match e {
        RequestError::NoScenario(m) => CliError::Usage(m),
        RequestError::Setting(m) => CliError::Usage(format!("--{m}")),
        RequestError::File(f) => CliError::File(f),
        RequestError::Model(m) => CliError::Model(m),
    })?;
    let kind = args.controller;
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
