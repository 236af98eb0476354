//! Transport for the drivers: any `Read + Write` (a serial port, an
//! emulator's pty), a deadline on every read, and the drivers' one error type.

use std::io::{self, Read};
use std::time::{Duration, Instant};

/// Why a driver call failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DriverError {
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
    /// The supply's reply did not parse.
    #[cfg(feature = "cpx")]
    #[error(transparent)]
    Supply(#[from] crate::cpx::ParseError),
    /// The tracker's reply did not parse or was an error.
    #[cfg(feature = "aurora")]
    #[error(transparent)]
    Tracker(#[from] crate::aurora::AuroraError),
    /// The device is not the one expected.
    #[error("unsupported device: {0}")]
    WrongDevice(String),
    /// The output guard process (its pid) has ended: no current may be set
    /// without it.
    #[error("the output guard (pid {0}) has ended: no current is set without it")]
    GuardGone(u32),
    /// An output did not read back as off after switching off.
    #[error("output {0} still reads on after switching off")]
    StillOn(u8),
}

/// One read into `buf` before `deadline`: the byte count, 0 when the port's
/// own timeout passed with nothing, or the error that ends the attempt.
pub(crate) fn read_some<P: Read>(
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

/// Ends whatever a previous client of the line left half-written (a process
/// killed mid-command) with `terminator` (if any), then discards every byte that
/// arrives until the line has been quiet for `quiet` (at most 20 × `quiet`):
/// a stale reply to that client's last query must not be read as the answer
/// to ours.
pub(crate) fn clear_line<P: Read + std::io::Write>(
    port: &mut P,
    terminator: &[u8],
    quiet: Duration,
) -> Result<(), DriverError> {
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
            Err(DriverError::Timeout(_)) => break,
            Err(e) => return Err(e),
        }
    }
    Ok(())
}

/// Reads until `terminator` (included) or the deadline.
pub(crate) fn read_until<P: Read>(
    port: &mut P,
    terminator: u8,
    timeout: Duration,
) -> Result<Vec<u8>, DriverError> {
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
) -> Result<(), DriverError> {
    let deadline = Instant::now() + timeout;
    let start = out.len();
    let mut byte = [0u8; 1];
    loop {
        let n = match read_some(port, &mut byte, deadline, timeout) {
            Err(DriverError::Timeout(_)) if out.len() > start => {
                return Err(DriverError::Unterminated(out.len() - start))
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
) -> Result<(), DriverError> {
    let start = out.len();
    out.resize(start + n, 0);
    let mut got = 0;
    while got < n {
        let dest = out.get_mut(start + got..).unwrap_or_default();
        got += match read_some(port, dest, deadline, timeout) {
            Err(DriverError::Timeout(_)) if got > 0 => {
                out.truncate(start + got);
                return Err(DriverError::Incomplete { expected: n, got });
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
