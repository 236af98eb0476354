//! Writing to stdout and stderr without panicking: a closed or full stdout
//! ends the command with exit 5; a closed stderr loses the message, not the
//! exit code.

use crate::error::CliError;
use std::fmt::Display;
use std::io::Write;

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
