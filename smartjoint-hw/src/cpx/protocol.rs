//! The protocol, sans-IO: commands to bytes, reply lines to values.

use std::fmt;

/// One of the two outputs (one per wire: 1 → SMA_B, 2 → SMA_R); exhaustive
/// on purpose: the CPX200DP has two.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Output {
    /// Output 1.
    One,
    /// Output 2.
    Two,
}

impl Output {
    /// 1 or 2.
    pub fn number(self) -> u8 {
        match self {
            Self::One => 1,
            Self::Two => 2,
        }
    }

    /// From 1 or 2.
    pub fn from_number(n: u8) -> Option<Self> {
        match n {
            1 => Some(Self::One),
            2 => Some(Self::Two),
            _ => None,
        }
    }
}

/// The commands the driver uses (a subset of the CPX200DP set).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Command {
    /// `V<n> <v>` (or the verify form `V<n>V <v>`): voltage setpoint, V.
    SetVoltage {
        /// Output.
        output: Output,
        /// Volts.
        volts: f64,
        /// Use `V<n>V`, which completes when the output has settled.
        verify: bool,
    },
    /// `I<n> <a>`: current limit, A.
    SetCurrent {
        /// Output.
        output: Output,
        /// Amperes.
        amps: f64,
    },
    /// `OP<n> 0|1`.
    SetOutput {
        /// Output.
        output: Output,
        /// On.
        on: bool,
    },
    /// `OPALL 0|1`: both outputs at once.
    SetAllOutputs(bool),
    /// `V<n>?` → `V1 12.00`.
    VoltageSetpoint(Output),
    /// `I<n>?` → `I1 0.500`.
    CurrentSetpoint(Output),
    /// `V<n>O?` → `12.00V` (measured).
    VoltageOutput(Output),
    /// `I<n>O?` → `0.512A` (measured).
    CurrentOutput(Output),
    /// `OP<n>?` → `1` or `0`.
    OutputState(Output),
    /// `LSR<n>?` → limit event status register (read and clear).
    LimitStatus(Output),
    /// `*IDN?`.
    Identify,
    /// `TRIPRST`.
    ResetTrips,
    /// `*CLS`.
    ClearStatus,
    /// `EER?` → execution error register (read and clear).
    ExecutionError,
    /// `LOCAL`.
    Local,
}

impl Command {
    /// The line to send, LF-terminated.
    pub fn encode(&self) -> String {
        let mut out = String::new();
        self.encode_into(&mut out);
        out
    }

    /// [`Self::encode`] into `out` (cleared first; no allocation once its
    /// capacity holds the line).
    pub fn encode_into(&self, out: &mut String) {
        use std::fmt::Write as _;
        out.clear();
        let n = |o: &Output| o.number();
        // Writing to a String cannot fail.
        let _ = match self {
            Self::SetVoltage {
                output,
                volts,
                verify,
            } => {
                writeln!(
                    out,
                    "V{}{} {:.2}",
                    n(output),
                    if *verify { "V" } else { "" },
                    volts
                )
            }
            Self::SetCurrent { output, amps } => writeln!(out, "I{} {:.3}", n(output), amps),
            Self::SetOutput { output, on } => writeln!(out, "OP{} {}", n(output), u8::from(*on)),
            Self::SetAllOutputs(on) => writeln!(out, "OPALL {}", u8::from(*on)),
            Self::VoltageSetpoint(o) => writeln!(out, "V{}?", n(o)),
            Self::CurrentSetpoint(o) => writeln!(out, "I{}?", n(o)),
            Self::VoltageOutput(o) => writeln!(out, "V{}O?", n(o)),
            Self::CurrentOutput(o) => writeln!(out, "I{}O?", n(o)),
            Self::OutputState(o) => writeln!(out, "OP{}?", n(o)),
            Self::LimitStatus(o) => writeln!(out, "LSR{}?", n(o)),
            Self::Identify => writeln!(out, "*IDN?"),
            Self::ResetTrips => writeln!(out, "TRIPRST"),
            Self::ClearStatus => writeln!(out, "*CLS"),
            Self::ExecutionError => writeln!(out, "EER?"),
            Self::Local => writeln!(out, "LOCAL"),
        };
    }

    /// Whether the unit answers this command (queries do; settings do not).
    pub fn expects_reply(&self) -> bool {
        matches!(
            self,
            Self::VoltageSetpoint(_)
                | Self::CurrentSetpoint(_)
                | Self::VoltageOutput(_)
                | Self::CurrentOutput(_)
                | Self::OutputState(_)
                | Self::LimitStatus(_)
                | Self::Identify
                | Self::ExecutionError
        )
    }
}

/// A parsed reply.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Reply {
    /// A setpoint echo (`V1 12.00`, `I1 0.500`), V or A.
    Setpoint(f64),
    /// A measurement (`12.00V`, `0.512A`), V or A.
    Measured(f64),
    /// `OP<n>?`: output on.
    OutputOn(bool),
    /// A register value (`LSR`, `EER`).
    Register(u32),
    /// `*IDN?`.
    Identity(Identity),
}

/// The four fields of `*IDN?`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Identity {
    /// e.g. "THURLBY THANDAR" or "AIM-TTI".
    pub manufacturer: String,
    /// e.g. "CPX200DP".
    pub model: String,
    /// Serial number.
    pub serial: String,
    /// Firmware versions.
    pub firmware: String,
}

impl Identity {
    /// A CPX200DP or a sibling with the same command set (CPX400SP/DP).
    pub fn is_supported(&self) -> bool {
        let m = self.model.to_ascii_uppercase();
        m.starts_with("CPX200DP") || m.starts_with("CPX400DP") || m.starts_with("CPX400SP")
    }
}

/// A reply that does not fit the command.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ParseError {
    /// The command gets no reply.
    #[error("`{0}` gets no reply")]
    NoReplyExpected(String),
    /// The text is not what the command answers.
    #[error("unexpected reply {reply:?} to `{command}`")]
    Unexpected {
        /// The command, as sent.
        command: String,
        /// The reply line.
        reply: String,
    },
}

impl fmt::Display for Identity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} {} (serial {}, firmware {})",
            self.manufacturer, self.model, self.serial, self.firmware
        )
    }
}

/// Parses the reply line (CR LF optional) to `command`.
pub fn parse_reply(command: &Command, line: &str) -> Result<Reply, ParseError> {
    let text = line.trim_matches(|c: char| c == '\r' || c == '\n' || c == ' ');
    let bad = || ParseError::Unexpected {
        command: command.encode().trim_end().to_string(),
        reply: line.to_string(),
    };
    let number = |s: &str| {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(bad)
    };
    match command {
        Command::VoltageSetpoint(o) | Command::CurrentSetpoint(o) => {
            let prefix = if matches!(command, Command::VoltageSetpoint(_)) {
                'V'
            } else {
                'I'
            };
            let rest = text.strip_prefix(prefix).ok_or_else(bad)?;
            let rest = rest
                .strip_prefix(char::from(b'0' + o.number()))
                .ok_or_else(bad)?;
            Ok(Reply::Setpoint(number(rest)?))
        }
        Command::VoltageOutput(_) => Ok(Reply::Measured(number(
            text.strip_suffix(['V', 'v']).ok_or_else(bad)?,
        )?)),
        Command::CurrentOutput(_) => Ok(Reply::Measured(number(
            text.strip_suffix(['A', 'a']).ok_or_else(bad)?,
        )?)),
        Command::OutputState(_) => match text {
            "1" => Ok(Reply::OutputOn(true)),
            "0" => Ok(Reply::OutputOn(false)),
            _ => Err(bad()),
        },
        Command::LimitStatus(_) | Command::ExecutionError => {
            text.parse::<u32>().map(Reply::Register).map_err(|_| bad())
        }
        Command::Identify => {
            let fields: Vec<&str> = text.split(',').map(str::trim).collect();
            match fields.as_slice() {
                [manufacturer, model, serial, firmware] if !model.is_empty() => {
                    Ok(Reply::Identity(Identity {
                        manufacturer: manufacturer.to_string(),
                        model: model.to_string(),
                        serial: serial.to_string(),
                        firmware: firmware.to_string(),
                    }))
                }
                _ => Err(bad()),
            }
        }
        other => Err(ParseError::NoReplyExpected(
            other.encode().trim_end().to_string(),
        )),
    }
}
