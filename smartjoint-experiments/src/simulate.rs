//! One scenario run as `smartjoint simulate` (and the Python package's
//! `simulate`) asks for it: the scenario by name, the overrides, the
//! controller's parameters on its own model, then the run and its metrics.
//! One function, so that every front end runs the same thing.

use crate::config::{self, FileError};
use crate::metrics::{self, Metrics};
use crate::run::SensorKind;
use crate::scenario::{self, ControllerKind, Scenario, ScenarioRun};
use smartjoint_core::{ControllerParams, WireParams};
use smartjoint_model::error::ModelError;
use smartjoint_model::rig::PlantParams;

/// What to run. `None` keeps the scenario's own setting.
#[derive(Debug, Clone)]
pub struct Request {
    /// Scenario name (`scenario::all` lists them).
    pub scenario: String,
    /// The controller.
    pub controller: ControllerKind,
    /// The interlock on or off (at the controller's threshold: 26 °C for Table 1).
    pub interlock: Option<bool>,
    /// The position sensor.
    pub sensor: Option<SensorKind>,
    /// The controller's preview on or off.
    pub preview: Option<bool>,
    /// The simulated plant (a plant file's).
    pub plant: Option<PlantParams>,
    /// The controller's own model (a plant file's `[wire]`).
    pub controller_model: Option<WireParams<f64>>,
    /// A controller file: (its name for messages, its TOML text), read
    /// against the controller's model.
    pub controller_params: Option<(String, String)>,
    /// Seed of the sensor noise.
    pub seed: u64,
}

impl Request {
    /// `scenario` with `controller`, every setting the scenario's own, seed 1.
    pub fn new(scenario: &str, controller: ControllerKind) -> Self {
        Self {
            scenario: scenario.to_string(),
            controller,
            interlock: None,
            sensor: None,
            preview: None,
            plant: None,
            controller_model: None,
            controller_params: None,
            seed: 1,
        }
    }
}

/// Why a request cannot run.
#[derive(Debug, thiserror::Error)]
pub enum RequestError {
    /// No scenario of that name.
    #[error("{0}")]
    NoScenario(String),
    /// A setting that cannot run; the message starts with the setting's
    /// name (`controller dismc: …`, `preview on: …`).
    #[error("{0}")]
    Setting(String),
    /// A parameter file (its error names the field and line).
    #[error(transparent)]
    File(#[from] FileError),
    /// The rig or a scenario.
    #[error(transparent)]
    Model(#[from] ModelError),
}

/// `kind`'s parameters on top of `base` (a controller file's, or the
/// defaults): refused when the file's law is the PID and `kind` is a DISMC,
/// which would run the PID under the DISMC's name.
pub fn kind_params(
    kind: ControllerKind,
    base: ControllerParams<f64>,
) -> Result<ControllerParams<f64>, RequestError> {
    if !kind.fits(&base) {
        return Err(RequestError::Setting(format!(
            "controller {}: the controller file's law is the PID; run it as pid or pid-preview",
            kind.name()
        )));
    }
    Ok(kind.params(base))
}

/// The scenario and the controller parameters a request runs.
pub fn prepare(req: &Request) -> Result<(Scenario, ControllerParams<f64>), RequestError> {
    let mut sc = scenario::all()?
        .into_iter()
        .find(|s| s.name == req.scenario)
        .ok_or_else(|| {
            RequestError::NoScenario(format!(
                "no scenario `{}` (`smartjoint simulate list` lists them)",
                req.scenario
            ))
        })?;
    if let Some(plant) = req.plant {
        sc.set_plant(plant);
    }
    if let Some(i) = req.interlock {
        sc.interlock = i;
    }
    if let Some(s) = req.sensor {
        sc.sensor = s;
    }
    if let Some(p) = req.preview {
        sc.preview = p;
    }
    // The controller keeps its own model whatever the plant says.
    if let Some(model) = req.controller_model {
        sc.controller_model = model;
    }
    let model = sc.controller_model;
    let base = match &req.controller_params {
        Some((name, text)) => config::parse_controller(name, text, &model)?,
        None => ControllerParams::for_wire(&model),
    };
    let kind = req.controller;
    let params = kind_params(kind, base)?;
    // Asked for, a preview the controller cannot have is an error, not ignored.
    if req.preview == Some(true) && params.preview.is_none() {
        let hint = match kind {
            ControllerKind::Pid => "; `pid-preview` is the PID with one",
            ControllerKind::DismcThesis | ControllerKind::DismcThesisNoDob => {
                ": the thesis' law has none"
            }
            _ => ": its parameters have no [preview] table",
        };
        return Err(RequestError::Setting(format!(
            "preview on: `{}` has no preview{hint}",
            kind.name()
        )));
    }
    Ok((sc, params))
}

/// A request's run.
#[derive(Debug, Clone)]
pub struct Simulated {
    /// The scenario as run.
    pub scenario: Scenario,
    /// The controller parameters as run.
    pub params: ControllerParams<f64>,
    /// Every sample.
    pub run: ScenarioRun,
    /// Its figures.
    pub metrics: Metrics,
}

/// Prepares and runs a request.
pub fn simulate(req: &Request) -> Result<Simulated, RequestError> {
    let (scenario, params) = prepare(req)?;
    let run = scenario::run(&scenario, params, req.seed)?;
    let metrics = metrics::metrics(&run);
    Ok(Simulated {
        scenario,
        params,
        run,
        metrics,
    })
}
