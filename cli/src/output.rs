//! Writing to stdout and stderr without panicking: a closed or full stdout
//! ends the command with exit 5; a closed stderr loses the message, not the
//! exit code.

use crate::error::CliError;
use std::fmt::Display;
use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};

/// Whether descriptor 1 was closed when the process started.
static STDOUT_CLOSED: AtomicBool = AtomicBool::new(false);

/// Runs before `main` and before Rust's runtime, which reopens a closed
/// descriptor 1 on /dev/null (so every later write "succeeds" and the output
/// is lost): the only moment a closed stdout can still be seen.
#[cfg(target_os = "linux")]
#[used]
#[link_section = ".init_array"]
static SEE_STDOUT: extern "C" fn() = {
    extern "C" fn see_stdout() {
        // SAFETY: F_GETFD only reads the descriptor's flags.
        if unsafe { libc::fcntl(1, libc::F_GETFD) } == -1 {
            STDOUT_CLOSED.store(true, Ordering::SeqCst);
        }
    }
    see_stdout
};

/// A closed stdout is exit 5 like a full one, before any work is done.
pub fn check_stdout_open() -> Result<(), CliError> {
    if STDOUT_CLOSED.load(Ordering::SeqCst) {
        return Err(CliError::Output(
            "stdout is closed: the command's output would be lost".into(),
        ));
    }
    Ok(())
}

/// One line on stdout.
pub fn say(text: impl Display) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    writeln!(out, "{text}")
        .and_then(|()| out.flush())
        .map_err(|e| CliError::Output(format!("stdout: {e}")))
}

/// A JSON value, pretty-printed, on stdout.
pub fn json(value: &impl serde::Serialize) -> Result<(), CliError> {
    let text =
        serde_json::to_string_pretty(value).map_err(|e| CliError::Failed(format!("JSON: {e}")))?;
    say(text)
}

/// One line on stderr (lost if stderr is closed: there is nowhere else to say it).
pub fn warn(text: impl Display) {
    let _ = writeln!(std::io::stderr(), "{text}");
}
