//! `smartjoint emulate psu|aurora`: a device emulator on a pseudo-terminal.

use crate::error::CliError;
use crate::output::say;
use smartjoint::hw::aurora::device::{AuroraDevice, MAX_SENSORS};
use smartjoint::hw::aurora::geometry as emt;
use smartjoint::hw::cpx::device::CpxDevice;
use smartjoint::hw::pty::{Emulator, LineDevice, Logged};
use std::time::Duration;

/// Start a device emulator on a pseudo-terminal, print its path, serve until killed.
#[derive(clap::Args)]
pub struct Args {
    /// Write every received command line to stderr (before or after the device's name).
    #[arg(long, global = true)]
    log: bool,
    /// Delay every reply this long, ms (0 to 60,000; a stalled device).
    #[arg(long, global = true, default_value_t = 0, value_parser = clap::value_parser!(u64).range(0..=60_000))]
    reply_delay_ms: u64,
    #[command(subcommand)]
    device: Device,
}

#[derive(clap::Subcommand)]
enum Device {
    /// The Aim-TTi CPX200DP supply.
    Psu {
        /// Load resistance on both outputs, Ω (0.01 to 1e6; the wires).
        #[arg(long, default_value_t = 0.9, value_parser = parse_load)]
        load_ohm: f64,
    },
    /// The NDI Aurora tracker with 5-DOF sensors on handles 0x0A, 0x0B, …
    Aurora {
        /// Number of sensors (0 to 8).
        #[arg(long, default_value_t = 2, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(0..=MAX_SENSORS as u64))]
        sensors: usize,
        /// `Freeze Tag:` of VER 0 ("AURORA Rev 008" makes scikit-surgerynditracker use TX).
        #[arg(long, default_value = "AURORA Rev 015")]
        freeze_tag: String,
        /// Bend of each sensor relative to the previous one about x, degrees (−360 to 360).
        #[arg(long, default_value_t = 0.0, value_parser = parse_bend)]
        bend_deg: f64,
        /// Report this handle (hex, e.g. 0B) as MISSING.
        #[arg(long)]
        missing: Option<String>,
    },
}

fn parse_bounded(s: &str, lo: f64, hi: f64, unit: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{s} is out of range: allowed {lo} to {hi} {unit}"))
    }
}

fn parse_load(s: &str) -> Result<f64, String> {
    parse_bounded(s, 0.01, 1e6, "Ω")
}

fn parse_bend(s: &str) -> Result<f64, String> {
    parse_bounded(s, -360.0, 360.0, "°")
}

pub fn run(args: Args) -> Result<(), CliError> {
    let delay = Duration::from_millis(args.reply_delay_ms);
    match args.device {
        Device::Psu { load_ohm } => {
            let mut psu = CpxDevice::new();
            psu.set_load(1, load_ohm);
            psu.set_load(2, load_ohm);
            serve(psu, args.log, delay)
        }
        Device::Aurora {
            sensors,
            freeze_tag,
            bend_deg,
            missing,
        } => {
            let mut tracker = AuroraDevice::new(sensors, &freeze_tag)
                .map_err(|e| CliError::Usage(format!("--{e}")))?;
            let mut axis = [0.0, 0.0, 1.0];
            for s in &mut tracker.sensors {
                s.point(axis);
                axis = emt::rotate(axis, [1.0, 0.0, 0.0], bend_deg.to_radians());
            }
            if let Some(h) = missing {
                let handle = u8::from_str_radix(&h, 16).map_err(|_| {
                    CliError::Usage(format!("--missing takes a hex handle, not `{h}`"))
                })?;
                let s = tracker
                    .sensors
                    .iter_mut()
                    .find(|s| s.handle == handle)
                    .ok_or_else(|| CliError::Usage(format!("--missing: no handle {handle:02X}")))?;
                s.missing = true;
            }
            serve(tracker, args.log, delay)
        }
    }
}

/// Serves `device` (logged or not) until the process is killed or serving fails.
fn serve<D: LineDevice>(device: D, log: bool, delay: Duration) -> Result<(), CliError> {
    let spawn_error = |e: std::io::Error| CliError::Failed(format!("cannot open a pty: {e}"));
    if log {
        announce_and_wait(Emulator::spawn(Logged(device)).map_err(spawn_error)?, delay)
    } else {
        announce_and_wait(Emulator::spawn(device).map_err(spawn_error)?, delay)
    }
}

/// Prints the device path for the client, then serves; an emulator that
/// stops serving (its pty or its log failed) ends the command with the reason.
fn announce_and_wait<D: LineDevice>(mut emu: Emulator<D>, delay: Duration) -> Result<(), CliError> {
    emu.set_reply_delay(delay);
    say(emu.path())?;
    emu.wait()
        .map_err(|e| CliError::Failed(format!("emulator stopped: {e}")))?;
    Err(CliError::Failed("emulator stopped".into()))
}
