//! Parameter files (TOML): the plant and the controller, separately, so the
//! controller keeps its nominal model when the plant changes. Every field is
//! required and unknown fields are rejected; errors name the field and line.

use crate::error::ModelError;
use crate::joint::JointParams;
use crate::material::Material;
use crate::rig::{DamageParams, PlantParams};
use crate::sensors::SensorParams;
use serde::{Deserialize, Serialize};
use smartjoint_core::{AntiWindup, ControlLaw, ControllerParams, GainForm, PidGains, WireParams};
use std::fmt;

/// A parameter file that could not be used.
#[derive(Debug, Clone, PartialEq)]
pub struct FileError {
    /// The file, as given.
    pub path: String,
    /// 1-based line of the offending field, when known.
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for FileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{}: {}", self.path, line, self.message),
            None => write!(f, "{}: {}", self.path, self.message),
        }
    }
}

impl std::error::Error for FileError {}

/// A plant parameter file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantFile {
    /// Internal integration step, s.
    pub internal_step_s: f64,
    /// Wire (both wires): thesis Table 1 fields.
    pub wire: WireParams<f64>,
    /// Full-model material constants.
    pub material: Material,
    /// Joint mechanics.
    pub joint: JointParams,
    /// Sensors.
    pub sensors: SensorParams,
    /// Damage.
    pub damage: DamageParams,
}

impl From<PlantParams> for PlantFile {
    fn from(p: PlantParams) -> Self {
        Self {
            internal_step_s: p.internal_step_s,
            wire: p.wire,
            material: p.material,
            joint: p.joint,
            sensors: p.sensors,
            damage: p.damage,
        }
    }
}

/// `[pid]` of a controller file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PidTable {
    /// K_p, A²/rad.
    pub kp_a2_per_rad: f64,
    /// K_i, A²/(rad·s).
    pub ki_a2_per_rad_s: f64,
    /// K_d, A²·s/rad.
    pub kd_a2_s_per_rad: f64,
    /// Model feed-forward on.
    pub feed_forward: bool,
}

/// A controller parameter file (the fields of [`ControllerParams`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerFile {
    /// "dismc" or "pid".
    pub law: String,
    /// τ, s.
    pub sample_period_s: f64,
    /// G.
    pub integral_gain: f64,
    /// "exact" or "thesis-eq12".
    pub gain_form: String,
    /// DOB on.
    pub dob_enabled: bool,
    /// β.
    pub dob_filter: f64,
    /// "back-calculation" or "none".
    pub anti_windup: String,
    /// I_max, A.
    pub max_current_a: f64,
    /// T_max cap on.
    pub temperature_cap: bool,
    /// T_max, °C.
    pub max_temperature_c: f64,
    /// Interlock threshold, °C (scenarios say whether the interlock is on).
    pub interlock_threshold_c: f64,
    /// Deadband, A².
    pub deadband_a2: f64,
    /// Switch threshold, A².
    pub switch_threshold_a2: f64,
    /// Stall detection on.
    pub stall_detection: bool,
    /// Stall time, s.
    pub stall_time_s: f64,
    /// Stall band, rad.
    pub stall_angle_rad: f64,
    /// Missing samples before a sensor-timeout fault.
    pub max_missing_samples: u32,
    /// |θ| limit, rad.
    pub angle_limit_rad: f64,
    /// PID gains (used when `law = "pid"`).
    pub pid: PidTable,
}

impl ControllerFile {
    /// The file form of controller parameters.
    pub fn from_params(p: &ControllerParams<f64>) -> Self {
        let pid = match p.law {
            ControlLaw::Pid(g) => g,
            ControlLaw::Dismc => PidGains::baseline(),
        };
        Self {
            law: String::from(if matches!(p.law, ControlLaw::Pid(_)) {
                "pid"
            } else {
                "dismc"
            }),
            sample_period_s: p.sample_period_s,
            integral_gain: p.integral_gain,
            gain_form: String::from(match p.gain_form {
                GainForm::Exact => "exact",
                GainForm::ThesisEq12 => "thesis-eq12",
            }),
            dob_enabled: p.dob_enabled,
            dob_filter: p.dob_filter,
            anti_windup: String::from(match p.anti_windup {
                AntiWindup::BackCalculation => "back-calculation",
                AntiWindup::None => "none",
            }),
            max_current_a: p.max_current_a,
            temperature_cap: p.max_temperature_c.is_some(),
            max_temperature_c: p.max_temperature_c.unwrap_or(90.0),
            interlock_threshold_c: p.interlock_threshold_c.unwrap_or(26.0),
            deadband_a2: p.deadband_a2,
            switch_threshold_a2: p.switch_threshold_a2,
            stall_detection: p.stall_detection,
            stall_time_s: p.stall_time_s,
            stall_angle_rad: p.stall_angle_rad,
            max_missing_samples: p.max_missing_samples,
            angle_limit_rad: p.angle_limit_rad,
            pid: PidTable {
                kp_a2_per_rad: pid.kp_a2_per_rad,
                ki_a2_per_rad_s: pid.ki_a2_per_rad_s,
                kd_a2_s_per_rad: pid.kd_a2_s_per_rad,
                feed_forward: pid.feed_forward,
            },
        }
    }

    /// The controller parameters; an unknown keyword names its field.
    pub fn to_params(&self) -> Result<ControllerParams<f64>, (&'static str, String)> {
        let pid = PidGains {
            kp_a2_per_rad: self.pid.kp_a2_per_rad,
            ki_a2_per_rad_s: self.pid.ki_a2_per_rad_s,
            kd_a2_s_per_rad: self.pid.kd_a2_s_per_rad,
            feed_forward: self.pid.feed_forward,
        };
        let law = match self.law.as_str() {
            "dismc" => ControlLaw::Dismc,
            "pid" => ControlLaw::Pid(pid),
            other => {
                return Err((
                    "law",
                    format!("`law` must be \"dismc\" or \"pid\", not \"{other}\""),
                ))
            }
        };
        let gain_form = match self.gain_form.as_str() {
            "exact" => GainForm::Exact,
            "thesis-eq12" => GainForm::ThesisEq12,
            other => {
                return Err((
                    "gain_form",
                    format!("`gain_form` must be \"exact\" or \"thesis-eq12\", not \"{other}\""),
                ))
            }
        };
        let anti_windup = match self.anti_windup.as_str() {
            "back-calculation" => AntiWindup::BackCalculation,
            "none" => AntiWindup::None,
            other => {
                return Err((
                    "anti_windup",
                    format!(
                        "`anti_windup` must be \"back-calculation\" or \"none\", not \"{other}\""
                    ),
                ))
            }
        };
        Ok(ControllerParams {
            law,
            sample_period_s: self.sample_period_s,
            integral_gain: self.integral_gain,
            gain_form,
            dob_enabled: self.dob_enabled,
            dob_filter: self.dob_filter,
            anti_windup,
            max_current_a: self.max_current_a,
            max_temperature_c: self.temperature_cap.then_some(self.max_temperature_c),
            interlock_threshold_c: Some(self.interlock_threshold_c),
            deadband_a2: self.deadband_a2,
            switch_threshold_a2: self.switch_threshold_a2,
            stall_detection: self.stall_detection,
            stall_time_s: self.stall_time_s,
            stall_angle_rad: self.stall_angle_rad,
            max_missing_samples: self.max_missing_samples,
            angle_limit_rad: self.angle_limit_rad,
        })
    }
}

/// 1-based line where `field = …` is written in `text`, if it is.
fn line_of(text: &str, field: &str) -> Option<usize> {
    text.lines()
        .position(|l| {
            let l = l.trim_start();
            l.strip_prefix(field)
                .is_some_and(|rest| rest.trim_start().starts_with('='))
        })
        .map(|i| i + 1)
}

fn parse_error(path: &str, text: &str, e: toml::de::Error) -> FileError {
    let line = e
        .span()
        .map(|s| text[..s.start.min(text.len())].lines().count().max(1));
    FileError {
        path: path.to_string(),
        line,
        message: e.message().to_string(),
    }
}

fn field_error(path: &str, text: &str, field: &str, message: String) -> FileError {
    FileError {
        path: path.to_string(),
        line: line_of(text, field),
        message,
    }
}

/// The field a model error names, if any.
fn model_field(e: &ModelError) -> Option<&'static str> {
    match e {
        ModelError::Parameter { field, .. } => Some(field),
        ModelError::Core(c) => Some(c.field()),
        _ => None,
    }
}

/// Parses and validates a plant file's text.
pub fn parse_plant(path: &str, text: &str) -> Result<PlantParams, FileError> {
    let file: PlantFile = toml::from_str(text).map_err(|e| parse_error(path, text, e))?;
    let params = PlantParams {
        wire: file.wire,
        material: file.material,
        joint: file.joint,
        sensors: file.sensors,
        damage: file.damage,
        internal_step_s: file.internal_step_s,
    };
    let located = |e: ModelError| {
        let message = e.to_string();
        match model_field(&e) {
            Some(f) => field_error(path, text, f, message),
            None => FileError {
                path: path.to_string(),
                line: None,
                message,
            },
        }
    };
    params.validate().map_err(located)?;
    trial(&params).map_err(|e| FileError {
        path: path.to_string(),
        line: None,
        message: format!(
            "the plant does not run with these parameters ({e}); check the [material] and [joint] tables"
        ),
    })?;
    Ok(params)
}

/// A short open-loop run of a plant: 2 s at rest, then 5 s heating each wire
/// at the default current limit. Values that pass every field's check but
/// leave the mechanics without a solution fail here, at load time, instead
/// of in the middle of a scenario.
fn trial(params: &PlantParams) -> Result<(), ModelError> {
    let mut rig = crate::Rig::new(*params)?;
    let amps = ControllerParams::for_wire(&params.wire).max_current_a;
    for (ib, ir, seconds) in [(0.0, 0.0, 2.0), (amps, 0.0, 5.0), (0.0, amps, 5.0)] {
        for _ in 0..(seconds / 0.05) as usize {
            rig.step(ib, ir, 0.05)?;
        }
    }
    Ok(())
}

/// Parses and validates a controller file's text against the wire it drives.
pub fn parse_controller(
    path: &str,
    text: &str,
    wire: &WireParams<f64>,
) -> Result<ControllerParams<f64>, FileError> {
    let file: ControllerFile = toml::from_str(text).map_err(|e| parse_error(path, text, e))?;
    let params = file
        .to_params()
        .map_err(|(f, m)| field_error(path, text, f, m))?;
    // The whole configuration, derived constants included, as the run builds it.
    smartjoint_core::JointConfig::try_new(*wire, params)
        .map_err(|e| field_error(path, text, e.field(), e.to_string()))?;
    // The [pid] table is checked even when the DISMC runs: a bad file is bad.
    let gains = PidGains {
        kp_a2_per_rad: file.pid.kp_a2_per_rad,
        ki_a2_per_rad_s: file.pid.ki_a2_per_rad_s,
        kd_a2_s_per_rad: file.pid.kd_a2_s_per_rad,
        feed_forward: file.pid.feed_forward,
    };
    gains
        .validate()
        .map_err(|e| field_error(path, text, e.field(), e.to_string()))?;
    Ok(params)
}

/// Reads a file and parses it with `parse`.
pub fn read<T>(
    path: &str,
    parse: impl FnOnce(&str, &str) -> Result<T, FileError>,
) -> Result<T, FileError> {
    let text = std::fs::read_to_string(path).map_err(|e| FileError {
        path: path.to_string(),
        line: None,
        message: e.to_string(),
    })?;
    parse(path, &text)
}

/// The text of a plant file for `params` (every field, ready to edit).
pub fn plant_toml(params: &PlantParams) -> String {
    toml::to_string(&PlantFile::from(*params)).unwrap_or_default()
}

/// The text of a controller file for `params`.
pub fn controller_toml(params: &ControllerParams<f64>) -> String {
    toml::to_string(&ControllerFile::from_params(params)).unwrap_or_default()
}
