//! The bench as a library: its description ([`description`]: ports, coil
//! chain, the wires on the supplies' outputs; [`axis_file`]: each joint's
//! calibrated axis), device setup ([`setup`]), the real-time loop that runs
//! joint controllers against a current source and an angle sensor
//! ([`realtime`], no allocation per period), the joint-axis calibration
//! sweep ([`axis_sweep`]) and the output guard ([`watchdog`]), with safe
//! shutdown on every way out.

pub mod axis_file;
pub mod axis_sweep;
pub mod description;
mod guard;
pub mod io;
pub mod realtime;
pub mod setup;
pub mod watchdog;

use std::time::Duration;

/// The bench's device settings (the thesis bench: a CPX200DP in constant
/// current, an Aurora, both on RS-232); `DeviceSettings::default()`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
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

pub use axis_file::{AxisFile, AxisFileError, MAX_ZERO_RAD};
pub use axis_sweep::{sweep_axis, SweepConfig, SweepConfigError, SweepError, SweepReport};
pub use description::{BenchDescription, DescriptionError};
pub use io::{
    check_wire_map, AngleSensor, CurrentSource, DeviceError, EmtChainReader, EmtJoint, Reading,
    SupplyBank, WireMapError, WireOutput,
};
pub use realtime::{
    run, DeadlinePolicy, Ending, Failure, LoopConfig, LoopConfigError, LoopReport, Previewed,
    ReferenceSource, LOG_HEADER,
};
pub use setup::{connect_pair, connect_supply, connect_tracker, open_port, Port, SetupError};
pub use watchdog::{Guarded, OutputGuard};
