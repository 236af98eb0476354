//! The CPX200DP driver: both outputs in constant-current mode over any transport.

use super::{parse_reply, Command, Identity, Output, Reply};
use crate::transport::{clear_line, read_until_into, ErrorKind, TransportError};
use std::io::{Read, Write};
use std::time::{Duration, Instant};

/// Why a call to the supply failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The line failed (timeout, corrupt reply, port gone).
    #[error(transparent)]
    Transport(#[from] TransportError),
    /// The supply's reply did not parse as the answer to the command sent.
    #[error(transparent)]
    Reply(#[from] super::ParseError),
    /// The device is not a CPX200DP, or answered as another instrument would.
    #[error("unsupported device: {0}")]
    WrongDevice(String),
    /// An output did not read back as off after switching off (its number).
    #[error("output {0} still reads on after switching off")]
    StillOn(u8),
}

impl From<std::io::Error> for Error {
    fn from(e: std::io::Error) -> Self {
        Self::Transport(e.into())
    }
}

impl Error {
    /// What the error is about.
    pub fn kind(&self) -> ErrorKind {
        match self {
            Self::Transport(t) => t.kind(),
            Self::Reply(_) => ErrorKind::Corrupt,
            Self::WrongDevice(_) => ErrorKind::WrongDevice,
            Self::StillOn(_) => ErrorKind::StillOn,
        }
    }
}

/// The Aim-TTi CPX200DP as the joint's current source: output 1 drives SMA_B,
/// output 2 SMA_R, both in constant-current mode (voltage at a compliance value,
/// current limit = the requested current).
pub struct CpxSupply<P> {
    port: P,
    timeout: Duration,
    /// The last line sent and the last reply read, kept so that driving and
    /// reading back cost no allocation once running.
    tx: String,
    rx: Vec<u8>,
}

impl<P: Read + Write> CpxSupply<P> {
    /// Clears the line of what an earlier client left in it, identifies the
    /// supply (refusing anything but a CPX200DP-family unit), switches both
    /// outputs off and sets both voltages to `compliance_volts`.
    pub fn connect(port: P, compliance_volts: f64, timeout: Duration) -> Result<Self, Error> {
        let mut s = Self::attach(port, timeout);
        clear_line(&mut s.port, b"\n", timeout.min(Duration::from_millis(50)))?;
        let id = s.identify()?;
        if !id.is_supported() {
            return Err(Error::WrongDevice(id.to_string()));
        }
        s.all_off()?;
        for output in [Output::One, Output::Two] {
            s.send(&Command::SetVoltage {
                output,
                volts: compliance_volts,
                verify: false,
            })?;
            s.send(&Command::SetCurrent { output, amps: 0.0 })?;
        }
        Ok(s)
    }

    /// Takes over a line that is already connected, without identifying the
    /// supply again (the output guard, on its duplicate of the control
    /// process's port: [`crate::bench::watchdog`]).
    pub fn attach(port: P, timeout: Duration) -> Self {
        Self {
            port,
            timeout,
            tx: String::new(),
            rx: Vec::new(),
        }
    }

    /// The line, e.g. for its file descriptor.
    pub fn port(&self) -> &P {
        &self.port
    }

    /// [`Self::all_off`] on a line another client may have left mid-command
    /// (a process killed while writing): a newline ends any half-written
    /// command first (the supply ignores an empty line; whatever the half
    /// command was, switching off comes after it).
    pub fn take_over_off(&mut self) -> Result<(), Error> {
        self.port.write_all(b"\n")?;
        self.all_off()
    }

    fn send(&mut self, c: &Command) -> Result<(), Error> {
        c.encode_into(&mut self.tx);
        self.port.write_all(self.tx.as_bytes())?;
        self.port.flush()?;
        Ok(())
    }

    /// Reads one reply line into the receive buffer, within `timeout`.
    fn read_line(&mut self, timeout: Duration) -> Result<(), Error> {
        self.rx.clear();
        Ok(read_until_into(
            &mut self.port,
            b'\n',
            timeout,
            &mut self.rx,
        )?)
    }

    fn query(&mut self, c: &Command) -> Result<Reply, Error> {
        self.send(c)?;
        self.read_line(self.timeout)?;
        // Borrowed when the reply is UTF-8 (always, from a healthy supply).
        Ok(parse_reply(c, &String::from_utf8_lossy(&self.rx))?)
    }

    /// `*IDN?`.
    pub fn identify(&mut self) -> Result<Identity, Error> {
        match self.query(&Command::Identify)? {
            Reply::Identity(i) => Ok(i),
            other => Err(Error::WrongDevice(format!("{other:?}"))),
        }
    }

    /// Drives `amps` through `output` (0 switches it off).
    pub fn set_current(&mut self, output: Output, amps: f64) -> Result<(), Error> {
        if !(amps.is_finite() && amps > 0.0) {
            return self.send(&Command::SetOutput { output, on: false });
        }
        self.send(&Command::SetCurrent { output, amps })?;
        self.send(&Command::SetOutput { output, on: true })
    }

    /// Measured (volts, amps) of `output`.
    pub fn measured(&mut self, output: Output) -> Result<(f64, f64), Error> {
        let v = match self.query(&Command::VoltageOutput(output))? {
            Reply::Measured(v) => v,
            other => return Err(Error::WrongDevice(format!("{other:?}"))),
        };
        let a = match self.query(&Command::CurrentOutput(output))? {
            Reply::Measured(a) => a,
            other => return Err(Error::WrongDevice(format!("{other:?}"))),
        };
        Ok((v, a))
    }

    /// Whether `output` is on, as the supply reports it.
    pub fn is_on(&mut self, output: Output) -> Result<bool, Error> {
        match self.query(&Command::OutputState(output))? {
            Reply::OutputOn(on) => Ok(on),
            other => Err(Error::WrongDevice(format!("{other:?}"))),
        }
    }

    /// Switches both outputs off and confirms both read back off. Used on
    /// the way out, often after a fault: it waits up to 5× the timeout for each
    /// answer and skips stale replies to earlier queries still in the line.
    pub fn all_off(&mut self) -> Result<(), Error> {
        self.send(&Command::SetAllOutputs(false))?;
        for output in [Output::One, Output::Two] {
            let query = Command::OutputState(output);
            self.send(&query)?;
            let deadline = Instant::now() + self.timeout * 5;
            let on = loop {
                let left = deadline.saturating_duration_since(Instant::now());
                if left.is_zero() {
                    return Err(Error::Transport(TransportError::Timeout(self.timeout * 5)));
                }
                self.read_line(left)?;
                if let Ok(Reply::OutputOn(on)) =
                    parse_reply(&query, &String::from_utf8_lossy(&self.rx))
                {
                    break on;
                }
            };
            if on {
                return Err(Error::StillOn(output.number()));
            }
        }
        Ok(())
    }
}
