//! The output guard's process (a hidden subcommand the bench commands start
//! themselves: `smartjoint_hw::bench::watchdog`). It waits for the control
//! process to end and, unless that process confirmed its outputs off,
//! switches every output of every supply off and reads each back.

use crate::error::CliError;
use crate::output::warn;
use smartjoint::hw::bench::watchdog::{self, Verdict};
use smartjoint::hw::bench::DeviceSettings;
use smartjoint::hw::cpx::CpxSupply;
use std::fs::File;
use std::os::fd::{FromRawFd, RawFd};

/// The subcommand's name (hidden from `--help`).
pub const SUBCOMMAND: &str = "__output-guard";

/// The descriptors `OutputGuard::spawn` passes.
#[derive(clap::Args)]
pub struct Args {
    /// The read end of the control process's pipe.
    #[arg(long)]
    watch_fd: RawFd,
    /// Each supply's line, inherited.
    #[arg(long = "line-fd")]
    line_fd: Vec<RawFd>,
    /// Each supply's port name, for the messages.
    #[arg(long)]
    name: Vec<String>,
}

/// Whether `fd` is an open descriptor of this process.
fn is_open(fd: RawFd) -> bool {
    // SAFETY: F_GETFD only reads the descriptor's flags.
    fd > 2 && unsafe { libc::fcntl(fd, libc::F_GETFD) } != -1
}

pub fn run(args: Args) -> Result<(), CliError> {
    if let Some(fd) = std::iter::once(args.watch_fd)
        .chain(args.line_fd.iter().copied())
        .find(|&fd| !is_open(fd))
    {
        return Err(CliError::Usage(format!(
            "{SUBCOMMAND}: descriptor {fd} is not open (this subcommand is started by the bench commands)"
        )));
    }
    // SAFETY: each descriptor is open (checked) and was inherited for this
    // process alone, which owns it from here on.
    let watch = unsafe { File::from_raw_fd(args.watch_fd) };
    let timeout = DeviceSettings::default().timeout;
    let lines = args
        .line_fd
        .iter()
        .map(|&fd| CpxSupply::attach(unsafe { serialport::TTYPort::from_raw_fd(fd) }, timeout))
        .collect();
    let Verdict::SwitchedOff(results) = watchdog::serve(watch, lines) else {
        return Ok(());
    };
    let mut danger = Vec::new();
    for (i, r) in results.iter().enumerate() {
        let port = args.name.get(i).map_or("a supply", String::as_str);
        match r {
            Ok(()) => warn(format!(
                "smartjoint: output guard: the control process ended without switching the outputs off; {port}: both outputs switched off and confirmed"
            )),
            Err(e) => danger.push(format!("{port}: {e}")),
        }
    }
    if danger.is_empty() {
        Ok(())
    } else {
        Err(CliError::Danger(format!(
            "output guard: the control process ended with outputs on, and they could NOT be confirmed off: {}",
            danger.join("; ")
        )))
    }
}
