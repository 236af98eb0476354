//! Drivers over any `Read + Write` transport (a serial port, or an emulator's
//! pty). Every read has a deadline; every failure is a typed error.

use crate::aurora::{
    encode_command, parse_bx, parse_phsr, parse_text_reply, parse_tx, AuroraError, Frame, BX_START,
};
use crate::cpx::{parse_reply, Command, Identity, Output, ParseError, Reply};
use std::io::{self, Read, Write};
use std::time::{Duration, Instant};

/// Why a driver call failed.
#[derive(Debug, thiserror::Error)]
pub enum DriverError {
    /// No complete reply before the deadline.
    #[error("timed out after {0:?} waiting for a reply")]
    Timeout(Duration),
    /// The transport failed (device gone, port closed).
    #[error("transport: {0}")]
    Io(#[from] io::Error),
    /// The supply's reply did not parse.
    #[error(transparent)]
    Supply(#[from] ParseError),
    /// The tracker's reply did not parse or was an error.
    #[error(transparent)]
    Tracker(#[from] AuroraError),
    /// The device is not the one expected.
    #[error("unsupported device: {0}")]
    WrongDevice(String),
    /// An output did not read back as off after switching off.
    #[error("output {0} still reads on after switching off")]
    StillOn(u8),
}

/// One read into `buf` before `deadline`: the byte count, 0 when the port's
/// own timeout passed with nothing, or the error that ends the attempt.
fn read_some<P: Read>(
    port: &mut P,
    buf: &mut [u8],
    deadline: Instant,
    timeout: Duration,
) -> Result<usize, DriverError> {
    if Instant::now() > deadline {
        return Err(DriverError::Timeout(timeout));
    }
    match port.read(buf) {
        Ok(0) => {
            std::thread::sleep(Duration::from_millis(1));
            Ok(0)
        }
        Ok(n) => Ok(n),
        Err(e)
            if matches!(
                e.kind(),
                io::ErrorKind::TimedOut | io::ErrorKind::WouldBlock | io::ErrorKind::Interrupted
            ) =>
        {
            Ok(0)
        }
        Err(e) => Err(e.into()),
    }
}

/// Reads until `terminator` (included) or the deadline.
fn read_until<P: Read>(
    port: &mut P,
    terminator: u8,
    timeout: Duration,
) -> Result<Vec<u8>, DriverError> {
    let deadline = Instant::now() + timeout;
    let mut out = Vec::new();
    let mut byte = [0u8; 1];
    loop {
        if read_some(port, &mut byte, deadline, timeout)? == 1 {
            out.push(byte[0]);
            if byte[0] == terminator {
                return Ok(out);
            }
        }
    }
}

/// Reads exactly `n` bytes or fails at the deadline.
fn read_exact_by<P: Read>(
    port: &mut P,
    n: usize,
    deadline: Instant,
    timeout: Duration,
) -> Result<Vec<u8>, DriverError> {
    let mut out = vec![0u8; n];
    let mut got = 0;
    while got < n {
        got += read_some(port, &mut out[got..], deadline, timeout)?;
    }
    Ok(out)
}

/// The Aim-TTi CPX200DP as the joint's current source: output 1 drives SMA_B,
/// output 2 SMA_R, both in constant-current mode (voltage at a compliance value,
/// current limit = the requested current).
pub struct CpxSupply<P> {
    port: P,
    timeout: Duration,
}

impl<P: Read + Write> CpxSupply<P> {
    /// Identifies the supply (refusing anything but a CPX200DP-family unit),
    /// switches both outputs off and sets both voltages to `compliance_volts`.
    pub fn connect(port: P, compliance_volts: f64, timeout: Duration) -> Result<Self, DriverError> {
        let mut s = Self { port, timeout };
        let id = s.identify()?;
        if !id.is_supported() {
            return Err(DriverError::WrongDevice(id.to_string()));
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

    fn send(&mut self, c: &Command) -> Result<(), DriverError> {
        self.port.write_all(c.encode().as_bytes())?;
        self.port.flush()?;
        Ok(())
    }

    fn query(&mut self, c: &Command) -> Result<Reply, DriverError> {
        self.send(c)?;
        let line = read_until(&mut self.port, b'\n', self.timeout)?;
        Ok(parse_reply(c, &String::from_utf8_lossy(&line))?)
    }

    /// `*IDN?`.
    pub fn identify(&mut self) -> Result<Identity, DriverError> {
        match self.query(&Command::Identify)? {
            Reply::Identity(i) => Ok(i),
            other => Err(DriverError::WrongDevice(format!("{other:?}"))),
        }
    }

    /// Drives `amps` through `output` (0 switches it off).
    pub fn set_current(&mut self, output: Output, amps: f64) -> Result<(), DriverError> {
        if !(amps.is_finite() && amps > 0.0) {
            return self.send(&Command::SetOutput { output, on: false });
        }
        self.send(&Command::SetCurrent { output, amps })?;
        self.send(&Command::SetOutput { output, on: true })
    }

    /// Measured (volts, amps) of `output`.
    pub fn measured(&mut self, output: Output) -> Result<(f64, f64), DriverError> {
        let v = match self.query(&Command::VoltageOutput(output))? {
            Reply::Measured(v) => v,
            other => return Err(DriverError::WrongDevice(format!("{other:?}"))),
        };
        let a = match self.query(&Command::CurrentOutput(output))? {
            Reply::Measured(a) => a,
            other => return Err(DriverError::WrongDevice(format!("{other:?}"))),
        };
        Ok((v, a))
    }

    /// Whether `output` is on, as the supply reports it.
    pub fn is_on(&mut self, output: Output) -> Result<bool, DriverError> {
        match self.query(&Command::OutputState(output))? {
            Reply::OutputOn(on) => Ok(on),
            other => Err(DriverError::WrongDevice(format!("{other:?}"))),
        }
    }

    /// Switches both outputs off and confirms both read back off. Used on
    /// the way out, often after a fault: it waits up to 5× the timeout for each
    /// answer and skips stale replies to earlier queries still in the line.
    pub fn all_off(&mut self) -> Result<(), DriverError> {
        self.send(&Command::SetAllOutputs(false))?;
        for output in [Output::One, Output::Two] {
            let query = Command::OutputState(output);
            self.send(&query)?;
            let deadline = Instant::now() + self.timeout * 5;
            let on = loop {
                let left = deadline.saturating_duration_since(Instant::now());
                if left.is_zero() {
                    return Err(DriverError::Timeout(self.timeout * 5));
                }
                let line = read_until(&mut self.port, b'\n', left)?;
                if let Ok(Reply::OutputOn(on)) =
                    parse_reply(&query, &String::from_utf8_lossy(&line))
                {
                    break on;
                }
            };
            if on {
                return Err(DriverError::StillOn(output.number()));
            }
        }
        Ok(())
    }
}

/// The NDI Aurora: connect sequence, tracking start/stop, frames.
pub struct AuroraTracker<P> {
    port: P,
    timeout: Duration,
    handles: Vec<u8>,
    binary: bool,
}

impl<P: Read + Write> AuroraTracker<P> {
    /// INIT, initialise and enable every handle (as scikit-surgerynditracker
    /// does), and start tracking. `binary` selects BX frames (else TX).
    pub fn connect(port: P, binary: bool, timeout: Duration) -> Result<Self, DriverError> {
        let mut t = Self {
            port,
            timeout,
            handles: Vec::new(),
            binary,
        };
        t.command("INIT", "")?;
        for _ in 0..10 {
            let waiting = parse_phsr(&t.command("PHSR", "02")?)?;
            if waiting.is_empty() {
                break;
            }
            for h in waiting {
                t.command("PINIT", &format!("{:02X}", h.handle))?;
            }
        }
        for h in parse_phsr(&t.command("PHSR", "03")?)? {
            t.command("PENA", &format!("{:02X}D", h.handle))?;
        }
        t.handles = parse_phsr(&t.command("PHSR", "04")?)?
            .into_iter()
            .map(|h| h.handle)
            .collect();
        t.command("TSTART", "")?;
        Ok(t)
    }

    /// Sends a command (with CRC) and returns the checked text body.
    pub fn command(&mut self, name: &str, args: &str) -> Result<String, DriverError> {
        self.port.write_all(&encode_command(name, args, true))?;
        self.port.flush()?;
        let reply = read_until(&mut self.port, b'\r', self.timeout)?;
        Ok(parse_text_reply(&reply)?)
    }

    /// The enabled handles, in the order the tracker listed them.
    pub fn handles(&self) -> &[u8] {
        &self.handles
    }

    /// One tracking frame (MISSING and DISABLED handles are values, not errors).
    pub fn frame(&mut self) -> Result<Frame, DriverError> {
        if !self.binary {
            let body = self.command("TX", "0801")?;
            return Ok(parse_tx(&body)?);
        }
        self.port.write_all(&encode_command("BX", "0801", true))?;
        self.port.flush()?;
        let deadline = Instant::now() + self.timeout;
        let head = read_exact_by(&mut self.port, 6, deadline, self.timeout)?;
        if u16::from_le_bytes([head[0], head[1]]) != BX_START {
            // A text error reply (e.g. ERROR0C outside tracking).
            let mut text = head;
            if !text.ends_with(b"\r") {
                text.extend(read_until(&mut self.port, b'\r', self.timeout)?);
            }
            return Ok(parse_bx(&text)?);
        }
        let len = usize::from(u16::from_le_bytes([head[2], head[3]]));
        let mut all = head;
        all.extend(read_exact_by(
            &mut self.port,
            len + 2,
            deadline,
            self.timeout,
        )?);
        Ok(parse_bx(&all)?)
    }

    /// Stops tracking.
    pub fn stop(&mut self) -> Result<(), DriverError> {
        self.command("TSTOP", "").map(|_| ())
    }
}
