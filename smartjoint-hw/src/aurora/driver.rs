//! The Aurora driver: the connect sequence, tracking frames, tracking stop.

use super::{
    parse_bx, parse_phsr, parse_text_reply, parse_tx, Command, Frame, PhsrFilter, Priority,
    BX_START,
};
use crate::transport::{clear_line, read_exact_by, read_until, DriverError};
use std::io::{Read, Write};
use std::time::{Duration, Instant};

/// Reply options of every frame: transforms (0x0001) of all handles, out of volume too (0x0800).
const FRAME_OPTIONS: u16 = 0x0801;

/// The NDI Aurora: connect sequence, tracking start/stop, frames.
pub struct AuroraTracker<P> {
    port: P,
    timeout: Duration,
    handles: Vec<u8>,
    binary: bool,
}

impl<P: Read + Write> AuroraTracker<P> {
    /// Clears the line of what an earlier client left in it, then INIT,
    /// initialise and enable every handle (as scikit-surgerynditracker does),
    /// and start tracking. `binary` selects BX frames (else TX).
    pub fn connect(port: P, binary: bool, timeout: Duration) -> Result<Self, DriverError> {
        let mut t = Self {
            port,
            timeout,
            handles: Vec::new(),
            binary,
        };
        // No terminator: the Aurora answers a bare CR with an error, which a
        // slow device would send after the line looked quiet.
        clear_line(&mut t.port, b"", timeout.min(Duration::from_millis(50)))?;
        t.command(&Command::Init)?;
        for _ in 0..10 {
            let waiting = parse_phsr(&t.command(&Command::Phsr(PhsrFilter::NotInitialised))?)?;
            if waiting.is_empty() {
                break;
            }
            for h in waiting {
                t.command(&Command::Pinit(h.handle))?;
            }
        }
        for h in parse_phsr(&t.command(&Command::Phsr(PhsrFilter::NotEnabled))?)? {
            t.command(&Command::Pena(h.handle, Priority::Dynamic))?;
        }
        t.handles = parse_phsr(&t.command(&Command::Phsr(PhsrFilter::Enabled))?)?
            .into_iter()
            .map(|h| h.handle)
            .collect();
        t.command(&Command::Tstart)?;
        Ok(t)
    }

    /// Sends a command (with CRC) and returns the checked text body.
    pub fn command(&mut self, command: &Command) -> Result<String, DriverError> {
        self.port.write_all(&command.encode(true))?;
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
            let body = self.command(&Command::Tx(FRAME_OPTIONS))?;
            return Ok(parse_tx(&body)?);
        }
        self.port
            .write_all(&Command::Bx(FRAME_OPTIONS).encode(true))?;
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
        self.command(&Command::Tstop).map(|_| ())
    }
}
