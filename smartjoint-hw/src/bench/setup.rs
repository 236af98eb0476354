//! Device setup: opening the serial ports (the error names the device's
//! role and the path, and says when another program holds the port) and
//! connecting each device, which must identify itself before anything is
//! switched on.

use super::DeviceSettings;
use crate::aurora::AuroraTracker;
use crate::cpx::CpxSupply;
use std::time::Duration;

/// A bench device's serial line.
pub type Port = serialport::TTYPort;

/// Why a device could not be set up; each names the device's role
/// ("the supply", "the tracker") and its port.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SetupError {
    /// An empty port name.
    #[error("{role}'s port is empty: give its serial port's path (e.g. /dev/ttyUSB0)")]
    EmptyPort {
        /// The device's role.
        role: &'static str,
    },
    /// Another program holds the port.
    #[error("{role}'s port {path} is busy: another program (another smartjoint run?) holds it ({detail})")]
    Busy {
        /// The device's role.
        role: &'static str,
        /// The port.
        path: String,
        /// The system's words.
        detail: String,
    },
    /// The port could not be opened.
    #[error("{role}'s port {path}: {detail}")]
    Open {
        /// The device's role.
        role: &'static str,
        /// The port.
        path: String,
        /// The system's words.
        detail: String,
    },
    /// The supply answered wrongly or not at all while connecting.
    #[error("supply on {path} refused: {source}")]
    SupplyRefused {
        /// The port.
        path: String,
        /// What the driver saw.
        source: crate::cpx::Error,
    },
    /// The tracker answered wrongly or not at all while connecting.
    #[error("tracker on {path} refused: {source}")]
    TrackerRefused {
        /// The port.
        path: String,
        /// What the driver saw.
        source: crate::aurora::Error,
    },
    /// The supply and the tracker named on one device.
    #[error("--psu {psu} and --tracker {tracker} are one device: each needs its own port")]
    SameDevice {
        /// The supply's port.
        psu: String,
        /// The tracker's port.
        tracker: String,
    },
}

impl SetupError {
    /// Whether the user named something wrong (a usage error) rather than a
    /// device failing.
    pub fn is_usage(&self) -> bool {
        matches!(self, Self::EmptyPort { .. } | Self::SameDevice { .. })
    }
}

/// The same path, or two paths to one file (a `/dev/serial/by-id/…` link and its `/dev/ttyUSB…`).
pub fn same_device(a: &str, b: &str) -> bool {
    a == b
        || matches!(
            (std::fs::canonicalize(a), std::fs::canonicalize(b)),
            (Ok(x), Ok(y)) if x == y
        )
}

/// Opens `role`'s serial port at the bench's rate, exclusively.
pub fn open_port(role: &'static str, path: &str) -> Result<Port, SetupError> {
    if path.trim().is_empty() {
        return Err(SetupError::EmptyPort { role });
    }
    serialport::new(path, DeviceSettings::default().baud)
        .timeout(Duration::from_millis(20))
        .open_native()
        .map_err(|e| {
            let detail = e.to_string();
            let path = path.to_owned();
            if detail.contains("exclusive lock") || detail.contains("busy") {
                SetupError::Busy { role, path, detail }
            } else {
                SetupError::Open { role, path, detail }
            }
        })
}

/// The supply on `path`: identified, both outputs off, in constant current.
pub fn connect_supply(path: &str) -> Result<CpxSupply<Port>, SetupError> {
    let d = DeviceSettings::default();
    let role = "the supply";
    CpxSupply::connect(open_port(role, path)?, d.compliance_volts, d.timeout).map_err(|source| {
        SetupError::SupplyRefused {
            path: path.to_owned(),
            source,
        }
    })
}

/// The tracker on `path`: initialised, every handle enabled, tracking (BX frames).
pub fn connect_tracker(path: &str) -> Result<AuroraTracker<Port>, SetupError> {
    let d = DeviceSettings::default();
    AuroraTracker::connect(open_port("the tracker", path)?, true, d.timeout).map_err(|source| {
        SetupError::TrackerRefused {
            path: path.to_owned(),
            source,
        }
    })
}

/// One supply and the tracker, on two distinct devices.
pub fn connect_pair(
    psu: &str,
    tracker: &str,
) -> Result<(CpxSupply<Port>, AuroraTracker<Port>), SetupError> {
    if same_device(psu, tracker) {
        return Err(SetupError::SameDevice {
            psu: psu.to_owned(),
            tracker: tracker.to_owned(),
        });
    }
    Ok((connect_supply(psu)?, connect_tracker(tracker)?))
}
