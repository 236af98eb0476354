//! The axis file: the joint axis `calibrate-axis` fits from an open-loop
//! sweep, which the bench's angle reading uses. TOML:
//!
//! ```toml
//! joint_axis = [1.0, 0.0, 0.0]   # unit, tracker coordinates
//! zero_rad = 0.01                # the bend the coils show with the joint straight
//! plane_rms_deg = 0.2
//! max_bend_deg = 38.5
//! base_motion_deg = 0.1
//! samples = 180
//! ```

use crate::aurora::geometry::{AxisFit, Vec3};
use serde::{Deserialize, Serialize};

/// The largest |`zero_rad`| an axis file may give, rad (45°): the joint bends
/// through about ±40°, so coils that disagree by more with the joint straight
/// are on the wrong joint or the file is not of this setup.
pub const MAX_ZERO_RAD: f64 = std::f64::consts::FRAC_PI_4;

/// What `calibrate-axis` writes and a bench reads, checked ([`Self::validate`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisFile {
    /// The joint axis in tracker coordinates (unit).
    pub joint_axis: Vec3,
    /// The bend the coils show with the joint straight, rad.
    pub zero_rad: f64,
    /// RMS distance of the tip's axis from the fitted plane, °.
    pub plane_rms_deg: f64,
    /// Largest bend of the sweep, °.
    pub max_bend_deg: f64,
    /// Largest motion of the base coil during the sweep, °.
    pub base_motion_deg: f64,
    /// Samples used.
    pub samples: usize,
}

/// Why an axis file cannot be used; the message names the field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum AxisFileError {
    /// Not TOML of this shape (a missing or unknown key, a wrong type).
    #[error("{0}")]
    Syntax(String),
    /// `joint_axis` is not a unit vector.
    #[error("`joint_axis` must be a unit vector, not {axis:?} (length {length})")]
    NotUnit {
        /// The axis given.
        axis: Vec3,
        /// Its length.
        length: f64,
    },
    /// `zero_rad` beyond ±[`MAX_ZERO_RAD`].
    #[error(
        "`zero_rad` = {0:?}: allowed within ±0.7854 rad (45°; the joint's stroke is about ±40°)"
    )]
    ZeroOutOfRange(f64),
    /// A figure of the fit not within 0–180°.
    #[error("`{field}` = {value:?}: allowed 0 to 180°")]
    Figure {
        /// The field.
        field: &'static str,
        /// Its value, °.
        value: f64,
    },
    /// No sample behind the fit.
    #[error("`samples` = 0: an axis is fitted from at least one sample")]
    NoSamples,
}

impl From<AxisFit> for AxisFile {
    fn from(f: AxisFit) -> Self {
        Self {
            joint_axis: f.axis,
            zero_rad: f.zero_rad,
            plane_rms_deg: f.plane_rms_deg,
            max_bend_deg: f.max_bend_deg,
            base_motion_deg: f.base_motion_deg,
            samples: f.samples,
        }
    }
}

impl AxisFile {
    /// Parses and checks an axis file's text.
    pub fn from_toml(text: &str) -> Result<Self, AxisFileError> {
        let file: Self = toml::from_str(text).map_err(|e| AxisFileError::Syntax(e.to_string()))?;
        file.validate()?;
        Ok(file)
    }

    /// The file's text (what `calibrate-axis` writes), after the same checks.
    pub fn to_toml(&self) -> Result<String, AxisFileError> {
        self.validate()?;
        toml::to_string(self).map_err(|e| AxisFileError::Syntax(e.to_string()))
    }

    /// Every field checked: a unit axis, |`zero_rad`| ≤ [`MAX_ZERO_RAD`],
    /// finite figures within 0–180°, at least one sample.
    pub fn validate(&self) -> Result<(), AxisFileError> {
        let length = self.joint_axis.iter().map(|c| c * c).sum::<f64>().sqrt();
        if !(length.is_finite() && (length - 1.0).abs() < 1e-6) {
            return Err(AxisFileError::NotUnit {
                axis: self.joint_axis,
                length,
            });
        }
        if !(self.zero_rad.is_finite() && self.zero_rad.abs() <= MAX_ZERO_RAD) {
            return Err(AxisFileError::ZeroOutOfRange(self.zero_rad));
        }
        for (field, value) in [
            ("plane_rms_deg", self.plane_rms_deg),
            ("max_bend_deg", self.max_bend_deg),
            ("base_motion_deg", self.base_motion_deg),
        ] {
            if !(value.is_finite() && (0.0..=180.0).contains(&value)) {
                return Err(AxisFileError::Figure { field, value });
            }
        }
        if self.samples == 0 {
            return Err(AxisFileError::NoSamples);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::{AxisFile, MAX_ZERO_RAD};
    use proptest::prelude::*;

    fn number() -> impl Strategy<Value = f64> {
        prop_oneof![
            6 => -400.0f64..400.0,
            1 => Just(f64::NAN),
            1 => Just(f64::INFINITY),
            1 => Just(f64::NEG_INFINITY),
            1 => Just(f64::MAX),
            1 => Just(0.0),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, ..Default::default() })]

        /// Any axis file's numbers: accepted only when usable, never a panic.
        #[test]
        fn an_axis_file_is_accepted_only_when_usable(
            axis in [number(), number(), number()],
            zero in number(),
            figures in [number(), number(), number()],
            samples in prop_oneof![Just(0usize), 1usize..10_000],
            as_text in any::<bool>(),
        ) {
            let file = AxisFile {
                joint_axis: axis,
                zero_rad: zero,
                plane_rms_deg: figures[0],
                max_bend_deg: figures[1],
                base_motion_deg: figures[2],
                samples,
            };
            // Through the file's own text (NaN and inf spelled as TOML spells them).
            let checked = if as_text {
                toml::to_string(&file)
                    .map_err(|e| e.to_string())
                    .and_then(|t| AxisFile::from_toml(&t).map_err(|e| e.to_string()))
                    .map(|_| ())
            } else {
                file.validate().map_err(|e| e.to_string())
            };
            if checked.is_ok() {
                let n = axis.iter().map(|c| c * c).sum::<f64>().sqrt();
                prop_assert!((n - 1.0).abs() < 1e-6);
                prop_assert!(zero.abs() <= MAX_ZERO_RAD);
                prop_assert!(figures.iter().all(|v| v.is_finite() && (0.0..=180.0).contains(v)));
                prop_assert!(samples > 0);
            }
        }
    }
}
