//! Stop requests.
//!
//! Every catchable signal whose default action ends or stops the process is a
//! stop request ([`STOP_SIGNALS`]): HUP, INT, QUIT, USR1, USR2, ALRM, TERM,
//! STKFLT, TSTP, TTIN, TTOU, XCPU, VTALRM, PROF, IO and PWR. The first one
//! received sets the flag to its number; a later one never overwrites it, so
//! SIGTERM followed by Ctrl-Z still ends as SIGTERM. SIGXFSZ is ignored
//! ([`ignore_file_size_signal`]): a write over `ulimit -f` then fails with
//! EFBIG and the command ends as on a full disk (exit 5), instead of dying
//! mid-write.
//!
//! The bench commands poll the flag every period and before each setup step:
//! both outputs are switched off, confirmed by readback, and the log is
//! complete. For SIGTSTP the process stops only after that ([`suspend`]);
//! when continued the run ends as interrupted (exit 148). `thesis` and
//! `robustness` stop between runs ([`interrupt_flag`]: the same signals but
//! TSTP, TTIN and TTOU, which suspend them as usual).
//!
//! Not catchable here: SIGKILL and SIGSTOP, and the signals of a broken
//! process (ILL, TRAP, ABRT, BUS, FPE, SEGV, SYS), which keep their default
//! action. On a real bench the output guard (a second process,
//! `smartjoint_hw::bench::watchdog`) switches the outputs off when the
//! control process dies of any of them.

use crate::error::CliError;
use libc::{
    SIGALRM, SIGHUP, SIGINT, SIGIO, SIGPROF, SIGPWR, SIGQUIT, SIGSTKFLT, SIGTERM, SIGTSTP, SIGTTIN,
    SIGTTOU, SIGUSR1, SIGUSR2, SIGVTALRM, SIGXCPU, SIGXFSZ,
};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

/// The signals that request a safe stop of a bench command.
pub const STOP_SIGNALS: [i32; 16] = [
    SIGHUP, SIGINT, SIGQUIT, SIGUSR1, SIGUSR2, SIGALRM, SIGTERM, SIGSTKFLT, SIGTSTP, SIGTTIN,
    SIGTTOU, SIGXCPU, SIGVTALRM, SIGPROF, SIGIO, SIGPWR,
];

/// Whose default action suspends the process (left to it for work that holds no device).
const SUSPENDING: [i32; 3] = [SIGTSTP, SIGTTIN, SIGTTOU];

/// Registers the stop signals; the flag holds 0 or the first signal's number.
/// Also counts SIGCONT ([`was_continued`]), so a bench fault that follows a
/// SIGSTOP can say so.
pub fn stop_flag() -> Result<Arc<AtomicUsize>, CliError> {
    // SAFETY: the handler does one atomic increment, which is async-signal-safe.
    let _ = unsafe {
        signal_hook::low_level::register(libc::SIGCONT, || {
            CONTINUED.fetch_add(1, Ordering::SeqCst);
        })
    };
    flag_for(&STOP_SIGNALS)
}

/// SIGCONTs received since [`stop_flag`].
static CONTINUED: AtomicUsize = AtomicUsize::new(0);

/// Whether the process was stopped and continued (SIGSTOP, a debugger, or
/// Ctrl-Z from outside) since the bench command began.
pub fn was_continued() -> bool {
    CONTINUED.load(Ordering::SeqCst) > 0
}

/// Registers the stop signals but those that suspend, for work that holds no device.
pub fn interrupt_flag() -> Result<Arc<AtomicUsize>, CliError> {
    let signals: Vec<i32> = STOP_SIGNALS
        .into_iter()
        .filter(|s| !SUSPENDING.contains(s))
        .collect();
    flag_for(&signals)
}

fn flag_for(signals: &[i32]) -> Result<Arc<AtomicUsize>, CliError> {
    let flag = Arc::new(AtomicUsize::new(0));
    for &sig in signals {
        let value = usize::try_from(sig).unwrap_or(usize::MAX);
        let slot = Arc::clone(&flag);
        // SAFETY: the handler does one atomic compare-exchange, which is async-signal-safe.
        let registered = unsafe {
            signal_hook::low_level::register(sig, move || {
                let _ = slot.compare_exchange(0, value, Ordering::SeqCst, Ordering::SeqCst);
            })
        };
        registered.map_err(|e| CliError::Failed(format!("cannot handle {}: {e}", name(sig))))?;
    }
    Ok(flag)
}

/// Makes SIGXFSZ harmless: a write past the file-size limit fails with EFBIG
/// (an error the command reports, exit 5) instead of killing the process.
pub fn ignore_file_size_signal() {
    // SAFETY: the handler does nothing, which is async-signal-safe.
    let _ = unsafe { signal_hook::low_level::register(SIGXFSZ, || {}) };
}

/// Ends the command at once if a stop was requested while it was setting up
/// (reading a file, connecting a device): nothing has been switched on yet.
pub fn check_before_start(flag: &AtomicUsize, what: &str) -> Result<(), CliError> {
    match from_flag(flag.load(Ordering::SeqCst)) {
        0 => Ok(()),
        sig => {
            crate::output::warn(format!(
                "smartjoint: stopped by {} while {what}: no output was switched on",
                name(sig)
            ));
            Err(CliError::Interrupted(sig))
        }
    }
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

pub use crate::error::signal_name as name;
