//! What a joint controller is doing in a sample ([`Mode`]) and why it
//! latched off ([`FaultReason`]), with the names every CSV and report uses.

use crate::arbiter::Wire;

/// Why the controller latched off.
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum FaultReason {
    /// The measured angle was NaN or ±∞.
    NonFiniteMeasurement,
    /// |measured angle| exceeded `angle_limit_rad`.
    MeasurementOutOfRange,
    /// More than `max_missing_samples` samples in a row without a measurement.
    SensorTimeout,
    /// The energized wire stayed at a hard limit (I_max² or the T_max cap)
    /// for `stall_time_s` with the angle within `stall_angle_rad`: an
    /// obstacle (thesis §4.5).
    Stall,
    /// A reference was NaN, ±∞ or beyond `angle_limit_rad`.
    InvalidReference,
    /// The law overflowed on finite inputs.
    ControlOverflow,
}

/// What the joint is doing this sample.
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Mode {
    /// Both wires off: the request is in the deadband or below the switch threshold.
    Idle,
    /// SMA_B energized.
    Bending,
    /// SMA_R energized.
    Resetting,
    /// The named wire is wanted but its antagonist is above the interlock threshold.
    Waiting(Wire),
    /// The preview calls for the named wire soon: the other one is off and
    /// this one is held at the pre-heat temperature ([`crate::preview`]).
    Preheating(Wire),
    /// This sample had no measurement: both outputs held at 0.
    MissingSample,
    /// Latched off until reset.
    Fault(FaultReason),
}

impl FaultReason {
    /// The reason's name in every CSV, report and message (`stall`, `sensor-timeout`, …).
    pub const fn as_str(self) -> &'static str {
        match self {
            Self::NonFiniteMeasurement => "non-finite-measurement",
            Self::MeasurementOutOfRange => "measurement-out-of-range",
            Self::SensorTimeout => "sensor-timeout",
            Self::Stall => "stall",
            Self::InvalidReference => "invalid-reference",
            Self::ControlOverflow => "control-overflow",
        }
    }
}

impl core::fmt::Display for FaultReason {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl Mode {
    /// The mode's name in every CSV and report (`bending`, `waiting-resetting`, `fault-stall`, …).
    pub const fn as_str(self) -> &'static str {
        match self {
            Self::Idle => "idle",
            Self::Bending => "bending",
            Self::Resetting => "resetting",
            Self::Waiting(Wire::Bending) => "waiting-bending",
            Self::Waiting(Wire::Resetting) => "waiting-resetting",
            Self::Preheating(Wire::Bending) => "preheating-bending",
            Self::Preheating(Wire::Resetting) => "preheating-resetting",
            Self::MissingSample => "missing-sample",
            Self::Fault(FaultReason::NonFiniteMeasurement) => "fault-non-finite-measurement",
            Self::Fault(FaultReason::MeasurementOutOfRange) => "fault-measurement-out-of-range",
            Self::Fault(FaultReason::SensorTimeout) => "fault-sensor-timeout",
            Self::Fault(FaultReason::Stall) => "fault-stall",
            Self::Fault(FaultReason::InvalidReference) => "fault-invalid-reference",
            Self::Fault(FaultReason::ControlOverflow) => "fault-control-overflow",
        }
    }
}

impl core::fmt::Display for Mode {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.as_str())
    }
}
