//! Stop requests. `thesis` stops between runs on SIGINT, SIGTERM, SIGHUP or
//! SIGQUIT ([`interrupt_flag`]; Ctrl-Z suspends it as usual).
//!
//! The bench commands: SIGINT, SIGTERM, SIGHUP, SIGQUIT and
//! SIGTSTP each set one flag (to the signal's number) that the real-time loop
//! polls every period: the loop then switches both outputs off, confirms
//! them by readback and ends with its log complete. For SIGTSTP the process
//! stops only after that ([`suspend`]), and when continued the run ends as
//! interrupted (exit 148): it never resumes into a catch-up burst. SIGSTOP and
//! SIGKILL cannot be caught: after a SIGSTOP the first late period is a
//! deadline fault (outputs off); after SIGKILL nothing runs, and the supply
//! keeps its last setting.

use crate::error::CliError;
use signal_hook::consts::signal::{SIGHUP, SIGINT, SIGQUIT, SIGTERM, SIGTSTP};
use std::sync::atomic::AtomicUsize;
use std::sync::Arc;

/// The signals that request a safe stop.
pub const STOP_SIGNALS: [i32; 5] = [SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGTSTP];

/// Registers the stop signals; the flag holds 0 or the last signal's number.
pub fn stop_flag() -> Result<Arc<AtomicUsize>, CliError> {
    flag_for(&STOP_SIGNALS)
}

/// Registers the stop signals but SIGTSTP, for work that holds no device.
pub fn interrupt_flag() -> Result<Arc<AtomicUsize>, CliError> {
    flag_for(&[SIGINT, SIGTERM, SIGHUP, SIGQUIT])
}

fn flag_for(signals: &[i32]) -> Result<Arc<AtomicUsize>, CliError> {
    let flag = Arc::new(AtomicUsize::new(0));
    for &sig in signals {
        let value = usize::try_from(sig).unwrap_or(usize::MAX);
        signal_hook::flag::register_usize(sig, Arc::clone(&flag), value)
            .map_err(|e| CliError::Failed(format!("cannot handle {}: {e}", name(sig))))?;
    }
    Ok(flag)
}

/// The signal number a stop flag value stands for.
pub fn from_flag(value: usize) -> i32 {
    i32::try_from(value).unwrap_or(0)
}

/// Whether `sig` is the terminal's stop request (Ctrl-Z).
pub fn is_terminal_stop(sig: i32) -> bool {
    sig == SIGTSTP
}

/// Stops the process as SIGTSTP would have (call only with the outputs
/// confirmed off); returns once it is continued.
pub fn suspend() -> Result<(), CliError> {
    signal_hook::low_level::emulate_default_handler(SIGTSTP)
        .map_err(|e| CliError::Failed(format!("cannot stop the process: {e}")))
}

/// `SIGTERM`, `SIGINT`, … (or `signal N`).
pub fn name(sig: i32) -> String {
    signal_hook::low_level::signal_name(sig).map_or_else(|| format!("signal {sig}"), String::from)
}
