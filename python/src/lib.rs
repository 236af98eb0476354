//! `smartjoint._native`: the Rust side of the Python package. The Python
//! module `smartjoint` (python/smartjoint/__init__.py) wraps these functions,
//! turns traces into numpy arrays and parameter dicts into JSON text.
//! Every error is a `ValueError` whose message names the field or setting.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use smartjoint_core::{ControllerParams, JointConfig, WireParams};
use smartjoint_experiments::config;
use smartjoint_experiments::robustness;
use smartjoint_experiments::run::SensorKind;
use smartjoint_experiments::scenario::{self, ControllerKind};
use smartjoint_experiments::simulate::{self as sim, Request};
use smartjoint_model::rig::PlantParams;

fn err(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A parameter file's text from the Python side: TOML as it is, or a dict
/// sent as JSON and turned into TOML here (so the file's own checks, which
/// name the field, run on it).
fn toml_text(text: &str, is_json: bool) -> PyResult<String> {
    if !is_json {
        return Ok(text.to_string());
    }
    let mut value: serde_json::Value = serde_json::from_str(text).map_err(err)?;
    drop_nulls(&mut value);
    toml::to_string(&value).map_err(|e| err(format!("not a parameter table: {e}")))
}

/// TOML has no null: a `None` field of the dict is left out (the file's
/// reader takes a missing optional field as none).
fn drop_nulls(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(m) => {
            m.retain(|_, x| !x.is_null());
            m.values_mut().for_each(drop_nulls);
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(drop_nulls),
        _ => {}
    }
}

fn plant(name: &str, text: &str, is_json: bool) -> PyResult<PlantParams> {
    config::parse_plant(name, &toml_text(text, is_json)?).map_err(err)
}

fn kind(name: &str) -> PyResult<ControllerKind> {
    ControllerKind::from_name(name).ok_or_else(|| {
        err(format!(
            "controller `{name}`: one of {}",
            ControllerKind::NAMED.map(ControllerKind::name).join(", ")
        ))
    })
}

fn sensor(name: &str) -> PyResult<SensorKind> {
    match name {
        "encoder" => Ok(SensorKind::Encoder),
        "emt" => Ok(SensorKind::Emt),
        _ => Err(err(format!("sensor `{name}`: encoder or emt"))),
    }
}

/// A (text, is_json) pair from Python: a parameter file's TOML or a dict's JSON.
type Params = Option<(String, bool)>;

/// Runs one scenario as `smartjoint simulate` does; a dict of figures and
/// the trace's columns (lists).
#[pyfunction]
#[pyo3(signature = (scenario, controller="dismc", interlock=None, plant_params=None, controller_params=None, controller_model=None, seed=1, sensor_kind=None, preview=None))]
#[allow(clippy::too_many_arguments)]
fn simulate(
    py: Python<'_>,
    scenario: &str,
    controller: &str,
    interlock: Option<bool>,
    plant_params: Params,
    controller_params: Params,
    controller_model: Params,
    seed: u64,
    sensor_kind: Option<&str>,
    preview: Option<bool>,
) -> PyResult<Py<PyDict>> {
    let mut req = Request::new(scenario, kind(controller)?);
    req.interlock = interlock;
    req.preview = preview;
    req.seed = seed;
    req.sensor = sensor_kind.map(sensor).transpose()?;
    req.plant = plant_params
        .map(|(t, j)| plant("plant_params", &t, j))
        .transpose()?;
    req.controller_model = controller_model
        .map(|(t, j)| plant("controller_model", &t, j).map(|p| p.wire))
        .transpose()?;
    req.controller_params = controller_params
        .map(|(t, j)| toml_text(&t, j).map(|t| ("controller_params".to_string(), t)))
        .transpose()?;
    let out = py.detach(|| sim::simulate(&req)).map_err(err)?;
    let m = &out.metrics;
    let d = PyDict::new(py);
    d.set_item("scenario", &out.scenario.name)?;
    d.set_item("controller", controller)?;
    d.set_item("rms_error_rad", m.rms_error_rad)?;
    d.set_item("rms_error_measured_rad", m.rms_error_measured_rad)?;
    d.set_item("steady_state_error_rad", m.steady_state_error_rad)?;
    d.set_item("max_temperature_c", m.max_temperature_c)?;
    d.set_item("over_t_max_c", m.over_t_max_c)?;
    d.set_item("energy_j", m.energy_j)?;
    d.set_item("faults", m.faults.clone())?;
    d.set_item("joint_rms_rad", m.joint_rms_rad.clone())?;
    let s = &out.run.samples;
    let col = |f: &dyn Fn(&smartjoint_experiments::run::Sample) -> f64| -> Vec<f64> {
        s.iter().map(f).collect()
    };
    let t = PyDict::new(py);
    t.set_item("t_s", col(&|x| x.time_s))?;
    t.set_item(
        "joint",
        s.iter().map(|x| x.joint as u32).collect::<Vec<_>>(),
    )?;
    t.set_item("reference_rad", col(&|x| x.reference_rad))?;
    t.set_item("angle_rad", col(&|x| x.true_rad))?;
    t.set_item(
        "measured_angle_rad",
        col(&|x| x.measured_rad.unwrap_or(f64::NAN)),
    )?;
    t.set_item("current_b_a", col(&|x| x.current_b_a))?;
    t.set_item("current_r_a", col(&|x| x.current_r_a))?;
    t.set_item("temperature_b_c", col(&|x| x.temp_b_c))?;
    t.set_item("temperature_r_c", col(&|x| x.temp_r_c))?;
    t.set_item("estimate_b_c", col(&|x| x.est_b_c))?;
    t.set_item("estimate_r_c", col(&|x| x.est_r_c))?;
    t.set_item("latent_b_c", col(&|x| x.latent_b_c))?;
    t.set_item("latent_r_c", col(&|x| x.latent_r_c))?;
    t.set_item("cooling_factor", col(&|x| x.cooling_factor))?;
    t.set_item("power_b_w", col(&|x| x.power_b_w))?;
    t.set_item("power_r_w", col(&|x| x.power_r_w))?;
    t.set_item(
        "mode",
        s.iter().map(|x| x.mode.as_str()).collect::<Vec<_>>(),
    )?;
    d.set_item("trace", t)?;
    Ok(d.unbind())
}

/// The scenarios' names and descriptions.
#[pyfunction]
fn scenarios() -> PyResult<Vec<(String, String)>> {
    Ok(scenario::all()
        .map_err(err)?
        .into_iter()
        .map(|s| (s.name, s.description.to_string()))
        .collect())
}

/// A Monte Carlo study as `smartjoint robustness` runs it: its JSON text.
#[pyfunction]
#[pyo3(signature = (scenario="sine-0.04", runs=100, spread=0.2, seed=1, commission=false))]
fn robustness_json(
    py: Python<'_>,
    scenario: &str,
    runs: u64,
    spread: f64,
    seed: u64,
    commission: bool,
) -> PyResult<String> {
    let sc = scenario::by_name(scenario)
        .map_err(err)?
        .ok_or_else(|| err(format!("no scenario `{scenario}`")))?;
    let model = if commission {
        robustness::ModelSource::Commissioned
    } else {
        robustness::ModelSource::Oracle(&[])
    };
    let study = py
        .detach(|| {
            robustness::run_stoppable(
                &sc,
                None,
                model,
                spread,
                seed,
                runs,
                0..runs,
                &|| {},
                &|| false,
            )
        })
        .map_err(err)?;
    serde_json::to_string(&study).map_err(err)
}

/// The default plant file, as JSON text.
#[pyfunction]
fn default_plant_json() -> PyResult<String> {
    serde_json::to_string(&config::PlantFile::from(PlantParams::thesis_joint())).map_err(err)
}

/// The default controller parameters for Table 1, as JSON text.
#[pyfunction]
fn default_controller_json() -> PyResult<String> {
    serde_json::to_string(&ControllerParams::for_wire(
        &WireParams::<f64>::thesis_table1(),
    ))
    .map_err(err)
}

/// The controller's design model (thesis Eq. 15): dθ/dt = B u, u = I²; the
/// continuous input gain B (rad/(s·A²)), the sample period τ (s) and the
/// discrete gain Γ = B τ (rad/A²), for Table 1 or `controller_model`'s wire.
#[pyfunction]
#[pyo3(signature = (controller_model=None))]
fn linearized_plant(controller_model: Params) -> PyResult<(f64, f64, f64)> {
    let wire = match controller_model {
        Some((t, j)) => plant("controller_model", &t, j)?.wire,
        None => WireParams::thesis_table1(),
    };
    let cfg = JointConfig::try_new(wire, ControllerParams::for_wire(&wire)).map_err(err)?;
    Ok((
        cfg.plant().input_gain_rad_s_a2,
        cfg.sample_period_s(),
        cfg.gamma_rad_per_a2(),
    ))
}

/// The joint controller (`smartjoint_core::JointController<f64>`), stepped
/// once per sample period.
#[pyclass(module = "smartjoint._native")]
struct JointController {
    inner: smartjoint_core::JointController<f64>,
    window: usize,
}

#[pymethods]
impl JointController {
    /// A controller of `controller`'s kind with the defaults on its model
    /// (Table 1 unless `controller_model`), or `controller_params`; the 26 °C
    /// interlock and the preview as given.
    #[new]
    #[pyo3(signature = (controller="dismc", controller_params=None, controller_model=None, interlock=false, preview=true))]
    fn new(
        controller: &str,
        controller_params: Params,
        controller_model: Params,
        interlock: bool,
        preview: bool,
    ) -> PyResult<Self> {
        let wire = match controller_model {
            Some((t, j)) => plant("controller_model", &t, j)?.wire,
            None => WireParams::thesis_table1(),
        };
        let base = match controller_params {
            Some((t, j)) => {
                config::parse_controller("controller_params", &toml_text(&t, j)?, &wire)
                    .map_err(err)?
            }
            None => ControllerParams::for_wire(&wire),
        };
        let mut params = sim::kind_params(kind(controller)?, base).map_err(err)?;
        if !interlock {
            params.interlock_threshold_c = None;
        }
        if !preview {
            params.preview = None;
        }
        let window = params.preview.map_or(1, |p| p.window_samples as usize);
        let cfg = JointConfig::try_new(wire, params).map_err(err)?;
        Ok(Self {
            inner: smartjoint_core::JointController::new(cfg),
            window,
        })
    }

    /// One sample: the reference now (rad), the measured angle (rad, `None`
    /// for a missing reading) and the reference ahead (rad, r_{k+1} first;
    /// default: held at `reference_rad`). Returns (current_b_a, current_r_a,
    /// mode).
    #[pyo3(signature = (reference_rad, angle_rad=None, ahead_rad=None))]
    fn step(
        &mut self,
        reference_rad: f64,
        angle_rad: Option<f64>,
        ahead_rad: Option<Vec<f64>>,
    ) -> (f64, f64, &'static str) {
        let ahead = ahead_rad.unwrap_or_else(|| vec![reference_rad]);
        let out = self.inner.step_preview(reference_rad, &ahead, angle_rad);
        (out.current_b_a, out.current_r_a, out.mode.as_str())
    }

    /// The supply's power readback of the currents just set (W per wire).
    #[pyo3(signature = (power_b_w=None, power_r_w=None))]
    fn record_power(&mut self, power_b_w: Option<f64>, power_r_w: Option<f64>) {
        self.inner.record_power(power_b_w, power_r_w);
    }

    /// Both wires' estimated temperatures (SMA_B, SMA_R), °C.
    fn temperatures_c(&self) -> (f64, f64) {
        self.inner.temperatures_c()
    }

    /// How many reference samples ahead the preview reads (1 without one).
    #[getter]
    fn window_samples(&self) -> usize {
        self.window
    }

    /// Back to rest (estimates at ambient, integrators cleared).
    fn reset(&mut self) {
        self.inner.reset();
    }
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(robustness_json, m)?)?;
    m.add_function(wrap_pyfunction!(default_plant_json, m)?)?;
    m.add_function(wrap_pyfunction!(default_controller_json, m)?)?;
    m.add_function(wrap_pyfunction!(linearized_plant, m)?)?;
    m.add_class::<JointController>()?;
    Ok(())
}
