//! The bench: the real-time loop that runs a joint controller against a
//! current source and an angle sensor, and the joint-axis calibration sweep,
//! both with safe shutdown on every way out.

pub mod axis_sweep;
mod guard;
pub mod io;
pub mod realtime;
pub mod watchdog;

use std::time::Duration;

/// The bench's device settings (the thesis bench: a CPX200DP in constant
/// current, an Aurora, both on RS-232).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeviceSettings {
    /// The supply's voltage limit in constant-current mode, V (above the
    /// I·R of a 0.9 Ω wire at any current the controller asks for).
    pub compliance_volts: f64,
    /// Every device read's deadline.
    pub timeout: Duration,
    /// The serial rate both devices start at, baud.
    pub baud: u32,
}

impl Default for DeviceSettings {
    fn default() -> Self {
        Self {
            compliance_volts: 12.0,
            timeout: Duration::from_millis(500),
            baud: 9600,
        }
    }
}

pub use axis_sweep::{sweep_axis, SweepConfig, SweepError, SweepReport};
pub use io::{
    check_wire_map, AngleSensor, CurrentSource, EmtChainReader, EmtJoint, Reading, SupplyBank,
    WireMapError, WireOutput,
};
pub use realtime::{
    run, DeadlinePolicy, Ending, Failure, LoopConfig, LoopConfigError, LoopReport, Previewed,
    ReferenceSource, LOG_HEADER,
};
pub use watchdog::{Guarded, OutputGuard};
