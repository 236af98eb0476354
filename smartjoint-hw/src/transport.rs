//! Transport for the drivers: any `Read + Write` (a serial port, an
//! emulator's pty), a deadline on every read, the line's errors
//! ([`TransportError`]) and the kinds every device error maps to ([`ErrorKind`]).

use std::io::{self, Read};
use std::time::{Duration, Instant};

/// What a device's error is about, for callers that branch on it (as
/// embedded-hal's `ErrorKind`): every device error of this crate has a `kind()`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum ErrorKind {
    /// No complete reply before the deadline (device off, cable out, wrong rate).
    Timeout,
    /// A reply came but was damaged or cut off (noise, a wrong length, a bad CRC).
    Corrupt,
    /// The line itself failed (device gone, port closed).
    Disconnected,
    /// A device answered, but not the one expected (or not as that device does).
    WrongDevice,
    /// The device reported an error of its own (e.g. an Aurora `ERRORxx`).
    DeviceReported,
    /// An output read back on after switching off: the caller must say so loudly.
    StillOn,
}

/// Why the line failed, whatever the device: shared by [`crate::cpx::Error`]
/// and [`crate::aurora::Error`].
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TransportError {
    /// No complete reply before the deadline.
    #[error("timed out after {0:?} waiting for a reply")]
    Timeout(Duration),
    /// Part of a reply came, not the rest, before the deadline: corrupt
    /// framing (a wrong length) or a device cut off mid-reply.
    #[error("corrupt or incomplete reply: {got} of {expected} bytes before the deadline")]
    Incomplete {
        /// Bytes the reply's framing announced.
        expected: usize,
        /// Bytes received.
        got: usize,
    },
    /// Bytes came but never the line end before the deadline: a corrupt reply.
    #[error("corrupt reply: {0} bytes without a line end before the deadline")]
    Unterminated(usize),
    /// The transport failed (device gone, port closed).
    #[error("transport: {0}")]
    Io(#[from] io::Error),
}

impl TransportError {
    /// What the error is about.
    pub fn kind(&self) -> ErrorKind {
        match self {
            Self::Timeout(_) => ErrorKind::Timeout,
            Self::Incomplete { .. } | Self::Unterminated(_) => ErrorKind::Corrupt,
            Self::Io(_) => ErrorKind::Disconnected,
        }
    }
}

/// One read into `buf` before `deadline`: the byte count, 0 when the port's
/// own timeout passed with nothing, or the error that ends the attempt.
pub(crate) fn read_some<P: Read>(
    port: &mut P,
    buf: &mut [u8],
    deadline: Instant,
    timeout: Duration,
) -> Result<usize, TransportError> {
    if Instant::now() > deadline {
        return Err(TransportError::Timeout(timeout));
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

/// Ends whatever a previous client of the line left half-written (a process
/// killed mid-command) with `terminator` (if any), then discards every byte that
/// arrives until the line has been quiet for `quiet` (at most 20 × `quiet`):
/// a stale reply to that client's last query must not be read as the answer
/// to ours.
pub(crate) fn clear_line<P: Read + std::io::Write>(
    port: &mut P,
    terminator: &[u8],
    quiet: Duration,
) -> Result<(), TransportError> {
    if !terminator.is_empty() {
        port.write_all(terminator)?;
        port.flush()?;
    }
    let start = Instant::now();
    let deadline = start + quiet * 20;
    let mut last = start;
    let mut buf = [0u8; 256];
    while last.elapsed() < quiet {
        match read_some(port, &mut buf, deadline, quiet) {
            Ok(0) => {}
            Ok(_) => last = Instant::now(),
            Err(TransportError::Timeout(_)) => break,
            Err(e) => return Err(e),
        }
    }
    Ok(())
}

/// Reads until `terminator` (included) or the deadline.
#[cfg(feature = "aurora")]
pub(crate) fn read_until<P: Read>(
    port: &mut P,
    terminator: u8,
    timeout: Duration,
) -> Result<Vec<u8>, TransportError> {
    let mut out = Vec::new();
    read_until_into(port, terminator, timeout, &mut out)?;
    Ok(out)
}

/// [`read_until`] appending to `out` (whose capacity a driver keeps: no
/// allocation per reply once it has held the longest).
pub(crate) fn read_until_into<P: Read>(
    port: &mut P,
    terminator: u8,
    timeout: Duration,
    out: &mut Vec<u8>,
) -> Result<(), TransportError> {
    let deadline = Instant::now() + timeout;
    let start = out.len();
    let mut byte = [0u8; 1];
    loop {
        let n = match read_some(port, &mut byte, deadline, timeout) {
            Err(TransportError::Timeout(_)) if out.len() > start => {
                return Err(TransportError::Unterminated(out.len() - start))
            }
            other => other?,
        };
        if n == 1 {
            out.push(byte[0]);
            if byte[0] == terminator {
                return Ok(());
            }
        }
    }
}

/// Reads exactly `n` more bytes onto the end of `out`, or fails at the deadline
/// (`out` keeps its capacity across calls: no allocation once it has held the longest).
#[cfg(feature = "aurora")]
pub(crate) fn read_exact_into<P: Read>(
    port: &mut P,
    n: usize,
    deadline: Instant,
    timeout: Duration,
    out: &mut Vec<u8>,
) -> Result<(), TransportError> {
    let start = out.len();
    out.resize(start + n, 0);
    let mut got = 0;
    while got < n {
        let dest = out.get_mut(start + got..).unwrap_or_default();
        got += match read_some(port, dest, deadline, timeout) {
            Err(TransportError::Timeout(_)) if got > 0 => {
                out.truncate(start + got);
                return Err(TransportError::Incomplete { expected: n, got });
            }
            Err(e) => {
                out.truncate(start + got);
                return Err(e);
            }
            Ok(k) => k,
        };
    }
    Ok(())
}
