//! Parameter files (TOML): the plant and the controller, separately, so the
//! controller keeps its nominal model when the plant changes. A controller
//! file is [`ControllerParams`] itself (the core's serde form). Every field is
//! required and unknown fields are rejected; errors name the field and line.

use serde::{Deserialize, Serialize};
use smartjoint_core::{ControllerParams, WireParams};
use smartjoint_model::error::ModelError;
use smartjoint_model::joint::MechanicsParams;
use smartjoint_model::material::Material;
use smartjoint_model::rig::{DamageParams, PlantParams};
use smartjoint_model::sensors::SensorParams;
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
    pub joint: MechanicsParams,
    /// Sensors.
    pub sensors: SensorParams,
    /// Damage.
    pub damage: DamageParams,
    /// A commissioned file's intervals and residuals (`smartjoint
    /// commission`); no plant quantity, read by people and reports.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fit: Option<crate::commission::FitTable>,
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
            fit: None,
        }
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
    let span = e.span();
    // Counting newlines, not `lines()`: a span at a line's start is on that line.
    let line = span.as_ref().map(|s| {
        text.get(..s.start.min(text.len()))
            .map_or(1, |before| before.matches('\n').count() + 1)
    });
    // An error within one line (a value: "unknown variant `fuzzy`"; a key:
    // "duplicate key") gains the key written there; one that spans a table
    // ("missing field") names no line's key.
    let one_line = span.as_ref().is_some_and(|s| {
        s.end > s.start && text.get(s.start..s.end).is_some_and(|t| !t.contains('\n'))
    });
    let key = line
        .filter(|_| one_line)
        .and_then(|l| text.lines().nth(l - 1))
        .and_then(|l| l.split_once('='))
        .map(|(k, _)| k.trim())
        .filter(|k| !k.is_empty() && !k.starts_with('[') && !k.starts_with('#'));
    let message = match key {
        Some(k) if !e.message().contains(k) => format!("`{k}`: {}", e.message()),
        _ => e.message().to_string(),
    };
    FileError {
        path: path.to_string(),
        line,
        message,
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
    let mut rig = smartjoint_model::Rig::new(*params)?;
    let amps = ControllerParams::for_wire(&params.wire).max_current_a;
    for (ib, ir, seconds) in [(0.0, 0.0, 2.0), (amps, 0.0, 5.0), (0.0, amps, 5.0)] {
        for _ in 0..(seconds / 0.05) as usize {
            rig.step(ib, ir, 0.05)?;
        }
    }
    Ok(())
}

/// Parses and validates a controller file's text (the fields of
/// [`ControllerParams`], limits as a number or `"off"`) against the wire it
/// is designed on, derived constants included.
pub fn parse_controller(
    path: &str,
    text: &str,
    wire: &WireParams<f64>,
) -> Result<ControllerParams<f64>, FileError> {
    let params: ControllerParams<f64> =
        toml::from_str(text).map_err(|e| parse_error(path, text, e))?;
    smartjoint_core::JointConfig::try_new(*wire, params)
        .map_err(|e| field_error(path, text, e.field(), e.to_string()))?;
    Ok(params)
}

/// Reads a file and parses it with `parse`.
pub fn read<T>(
    path: &str,
    parse: impl FnOnce(&str, &str) -> Result<T, FileError>,
) -> Result<T, FileError> {
    let text = crate::files::read_text(
        std::path::Path::new(path),
        crate::files::MAX_PARAMETER_FILE_BYTES,
    )
    .map_err(|e| FileError {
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
    let mut text = toml::to_string(params).unwrap_or_default();
    if params.thermal_uncertainty.is_none() {
        // An option that is off leaves no table: say how to switch it on.
        text.push_str(THERMAL_UNCERTAINTY_HINT);
    }
    text
}

/// How to switch the thermal bound on, as comments of a parameter file.
const THERMAL_UNCERTAINTY_HINT: &str = "
# Optional: the T_max cap on an upper bound of the temperature over this
# uncertainty of the thermal model (off without the table): h and c_p within
# ±relative of the [wire] values, the room up to ambient_margin_c °C warmer.
# It bounds the real wire when its parameters lie inside; it also caps sooner.
# [thermal_uncertainty]
# relative = 0.1
# ambient_margin_c = 2.0
";
