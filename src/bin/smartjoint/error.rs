//! The command's errors and exit codes (listed in README.md).

use std::fmt;
use std::process::ExitCode;

/// Why a command ended without success; each kind has its own exit code.
#[derive(Debug)]
pub enum CliError {
    /// A bad argument, parameter file or scenario name: exit 2.
    Usage(String),
    /// A simulation, study or emulator failed: exit 1.
    Failed(String),
    /// A bench run ended on a fault; both outputs were confirmed off: exit 3.
    Bench(String),
    /// Both outputs could NOT be confirmed off: exit 4.
    Danger(String),
    /// A result, log or stdout could not be written: exit 5.
    Output(String),
    /// Stopped by a signal (its number); outputs confirmed off: exit 128 + N.
    Interrupted(i32),
}

impl CliError {
    /// The process exit code.
    pub fn exit_code(&self) -> ExitCode {
        ExitCode::from(match self {
            Self::Failed(_) => 1,
            Self::Usage(_) => 2,
            Self::Bench(_) => 3,
            Self::Danger(_) => 4,
            Self::Output(_) => 5,
            Self::Interrupted(n) => u8::try_from(128 + n).unwrap_or(128),
        })
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Usage(m) | Self::Failed(m) | Self::Bench(m) | Self::Output(m) => f.write_str(m),
            Self::Danger(m) => write!(f, "DANGER: {m}"),
            Self::Interrupted(n) => write!(f, "stopped by {}", crate::signals::name(*n)),
        }
    }
}

impl From<smartjoint::model::ModelError> for CliError {
    fn from(e: smartjoint::model::ModelError) -> Self {
        match e {
            smartjoint::model::ModelError::Io(m) => Self::Output(m),
            smartjoint::model::ModelError::Parameter { .. }
            | smartjoint::model::ModelError::Core(_) => Self::Usage(e.to_string()),
            other => Self::Failed(other.to_string()),
        }
    }
}

impl From<smartjoint::model::config::FileError> for CliError {
    fn from(e: smartjoint::model::config::FileError) -> Self {
        Self::Usage(e.to_string())
    }
}
