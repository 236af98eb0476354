//! The command's one error type and its exit codes (listed in README.md).

use smartjoint::core::ConfigError;
use smartjoint::experiments::config::FileError;
use smartjoint::model::ModelError;
use std::process::ExitCode;

/// Why a command ended without success; each kind has its exit code.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// The rig, a scenario or an output file failed (exit 2, 5 or 1: see [`CliError::exit_code`]).
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A parameter file is unusable (exit 2).
    #[error(transparent)]
    File(#[from] FileError),
    /// A controller configuration is invalid (exit 2).
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A bad argument or scenario name (exit 2).
    #[error("{0}")]
    Usage(String),
    /// A simulation, study or emulator failed (exit 1).
    #[error("{0}")]
    Failed(String),
    /// A bench run ended on a fault; both outputs were confirmed off (exit 3).
    #[error("{0}")]
    Bench(String),
    /// Both outputs could NOT be confirmed off (exit 4).
    #[error("DANGER: {0}")]
    Danger(String),
    /// A result, log or stdout could not be written (exit 5).
    #[error("{0}")]
    Output(String),
    /// Stopped by a signal (its number): a bench with both outputs confirmed
    /// off, or `thesis` between runs; the command has said so (exit 128 + N).
    #[error("stopped by {}", signal_name(*.0))]
    Interrupted(i32),
}

impl From<smartjoint::hw::bench::SetupError> for CliError {
    fn from(e: smartjoint::hw::bench::SetupError) -> Self {
        if e.is_usage() {
            Self::Usage(e.to_string())
        } else {
            Self::Failed(e.to_string())
        }
    }
}

impl CliError {
    /// The process exit code: 1 failed, 2 bad input, 3 bench fault, 4 danger,
    /// 5 output not written, 128 + N signal N.
    pub fn exit_code(&self) -> ExitCode {
        ExitCode::from(match self {
            Self::Model(ModelError::Io(_)) | Self::Output(_) => 5,
            Self::Model(ModelError::Parameter { .. } | ModelError::Core(_))
            | Self::File(_)
            | Self::Config(_)
            | Self::Usage(_) => 2,
            Self::Model(_) | Self::Failed(_) => 1,
            Self::Bench(_) => 3,
            Self::Danger(_) => 4,
            Self::Interrupted(n) => u8::try_from(128 + n).unwrap_or(128),
        })
    }
}

/// `SIGTERM`, `SIGINT`, … (or `signal N`).
pub fn signal_name(sig: i32) -> String {
    match sig {
        libc::SIGSTKFLT => return "SIGSTKFLT".into(),
        libc::SIGPWR => return "SIGPWR".into(),
        _ => {}
    }
    signal_hook::low_level::signal_name(sig).map_or_else(|| format!("signal {sig}"), String::from)
}
