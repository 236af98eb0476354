//! The Aurora driver: the connect sequence, tracking frames, tracking stop.

use super::{
    parse_bx_into, parse_phsr, parse_text_reply, parse_tx, Command, Frame, PhsrFilter, Priority,
    BX_START,
};
use crate::transport::{
    clear_line, read_exact_into, read_until, read_until_into, ErrorKind, TransportError,
};
use std::io::{Read, Write};
use std::time::{Duration, Instant};

/// Reply options of every frame: transforms (0x0001) of all handles, out of volume too (0x0800).
const FRAME_OPTIONS: u16 = 0x0801;

/// Why a call to the tracker failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The line failed (timeout, corrupt reply, port gone).
    #[error(transparent)]
    Transport(#[from] TransportError),
    /// The tracker's reply did not parse, failed its CRC, or was an `ERRORxx`.
    #[error(transparent)]
    Reply(#[from] super::AuroraError),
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
            Self::Reply(super::AuroraError::Device(_)) => ErrorKind::DeviceReported,
            Self::Reply(_) => ErrorKind::Corrupt,
        }
    }
}

/// The NDI Aurora: connect sequence, tracking start/stop, frames.
pub struct AuroraTracker<P> {
    port: P,
    timeout: Duration,
    handles: Vec<u8>,
    binary: bool,
    /// The last command sent and the last reply read, kept so that a BX
    /// frame costs no allocation once running.
    tx: Vec<u8>,
    rx: Vec<u8>,
}

impl<P: Read + Write> AuroraTracker<P> {
    /// Clears the line of what an earlier client left in it, then INIT,
    /// initialise and enable every handle (as scikit-surgerynditracker does),
    /// and start tracking. `binary` selects BX frames (else TX).
    pub fn connect(port: P, binary: bool, timeout: Duration) -> Result<Self, Error> {
        let mut t = Self {
            port,
            timeout,
            handles: Vec::new(),
            binary,
            tx: Vec::new(),
            rx: Vec::new(),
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
    pub fn command(&mut self, command: &Command) -> Result<String, Error> {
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
    pub fn frame(&mut self) -> Result<Frame, Error> {
        let mut frame = Frame {
            handles: Vec::new(),
            system_status: 0,
        };
        self.frame_into(&mut frame)?;
        Ok(frame)
    }

    /// [`Self::frame`] into `frame`, reusing its handle list: in BX mode no
    /// allocation per frame once running (TX text frames allocate).
    pub fn frame_into(&mut self, frame: &mut Frame) -> Result<(), Error> {
        if !self.binary {
            let body = self.command(&Command::Tx(FRAME_OPTIONS))?;
            *frame = parse_tx(&body)?;
            return Ok(());
        }
        Command::Bx(FRAME_OPTIONS).encode_into(true, &mut self.tx);
        self.port.write_all(&self.tx)?;
        self.port.flush()?;
        let deadline = Instant::now() + self.timeout;
        self.rx.clear();
        read_exact_into(&mut self.port, 6, deadline, self.timeout, &mut self.rx)?;
        let head = [self.rx[0], self.rx[1], self.rx[2], self.rx[3]];
        if u16::from_le_bytes([head[0], head[1]]) != BX_START {
            // A text error reply (e.g. ERROR0C outside tracking).
            if !self.rx.ends_with(b"\r") {
                read_until_into(&mut self.port, b'\r', self.timeout, &mut self.rx)?;
            }
            return Ok(parse_bx_into(&self.rx, frame)?);
        }
        let len = usize::from(u16::from_le_bytes([head[2], head[3]]));
        read_exact_into(
            &mut self.port,
            len + 2,
            deadline,
            self.timeout,
            &mut self.rx,
        )?;
        Ok(parse_bx_into(&self.rx, frame)?)
    }

    /// Stops tracking.
    pub fn stop(&mut self) -> Result<(), Error> {
        self.command(&Command::Tstop).map(|_| ())
    }
}
