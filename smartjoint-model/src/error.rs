//! Errors of the simulated rig: never a panic, always a value that says why.

/// What can go wrong while building or stepping the simulated rig.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// A parameter is invalid; the string names the field.
    #[error("invalid parameter `{field}`: {reason}")]
    Parameter {
        /// Field name as in the parameter struct / TOML file.
        field: &'static str,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// The core rejected a parameter (its error names the field).
    #[error(transparent)]
    Core(#[from] smartjoint_core::ConfigError),
    /// No angle in the admissible range balances the moments.
    #[error("no moment balance in [{min_rad:.3}, {max_rad:.3}] rad (net moment {low_nm:.3e} .. {high_nm:.3e} N·m)")]
    NoEquilibrium {
        /// Lower end of the searched range, rad.
        min_rad: f64,
        /// Upper end of the searched range, rad.
        max_rad: f64,
        /// Net moment at the lower end, N·m.
        low_nm: f64,
        /// Net moment at the upper end, N·m.
        high_nm: f64,
    },
    /// A bounded solver ran out of iterations.
    #[error("{solver} did not converge in {iterations} iterations")]
    NotConverged {
        /// Which solver.
        solver: &'static str,
        /// Its iteration limit.
        iterations: u32,
    },
    /// Writing an output file failed.
    #[error("output: {0}")]
    Io(String),
    /// A state or input became NaN or ±∞.
    #[error("non-finite {0}")]
    NonFinite(&'static str),
    /// The caller asked the work to stop (a signal): runs under way
    /// finished, no further one started, no completion file written.
    #[error("stopped on request")]
    Stopped,
}

/// Checks that `v` is finite (and > 0 when `positive`), naming the field.
pub(crate) fn check(v: f64, field: &'static str, positive: bool) -> Result<f64, ModelError> {
    if !v.is_finite() {
        return Err(ModelError::Parameter {
            field,
            reason: "must be finite",
        });
    }
    if positive && v <= 0.0 {
        return Err(ModelError::Parameter {
            field,
            reason: "must be > 0",
        });
    }
    Ok(v)
}
