//! Device emulators on real pseudo-terminals: a client opens [`Emulator::path`]
//! like a serial port. The emulator holds the master end and keeps its own
//! slave fd open (reading a master whose slave nobody holds fails with EIO).

use crate::aurora::device::AuroraDevice;
use crate::cpx::device::CpxDevice;
use serialport::{SerialPort, TTYPort};
use std::io::{self, Read, Write};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::Duration;

/// A device that answers command lines. Two exist: the CPX200DP and the Aurora.
pub trait LineDevice: Send + 'static {
    /// The byte that ends a command (LF for the supply, CR for the tracker).
    const TERMINATOR: u8;
    /// The longest line the device takes, bytes; a longer one is rejected whole.
    const MAX_LINE: usize = 4096;
    /// The bytes to send back for one line (framed; empty for no reply). An
    /// error stops the emulator (e.g. its log cannot be written).
    fn reply(&mut self, line: &[u8]) -> io::Result<Vec<u8>>;
    /// What the device does with a line longer than [`Self::MAX_LINE`]: it is
    /// never cut into a shorter, valid command.
    fn reply_overlong(&mut self) -> Vec<u8>;
    /// A one-line summary of the device's state for the log (`None`: nothing to add).
    fn status(&self) -> Option<String> {
        None
    }
}

impl LineDevice for CpxDevice {
    const TERMINATOR: u8 = b'\n';
    fn reply(&mut self, line: &[u8]) -> io::Result<Vec<u8>> {
        Ok(self
            .handle_line(line)
            .into_iter()
            .flat_map(|r| format!("{r}\r\n").into_bytes())
            .collect())
    }
    fn reply_overlong(&mut self) -> Vec<u8> {
        // As for any malformed command: no reply, ESR bit 5 (command error).
        self.esr |= crate::cpx::device::ESR_COMMAND_ERROR;
        Vec::new()
    }
    fn status(&self) -> Option<String> {
        let [one, two] = &self.outputs;
        let amps = |o: &crate::cpx::device::OutputChannel| o.measured().1;
        Some(format!(
            "OP1 {} OP2 {} I1O {:.3} A I2O {:.3} A",
            u8::from(one.on),
            u8::from(two.on),
            amps(one),
            amps(two)
        ))
    }
}

impl LineDevice for AuroraDevice {
    const TERMINATOR: u8 = b'\r';
    fn reply(&mut self, line: &[u8]) -> io::Result<Vec<u8>> {
        Ok(self.handle_line(line))
    }
    fn reply_overlong(&mut self) -> Vec<u8> {
        crate::aurora::frame_reply(&format!(
            "ERROR{:02X}",
            crate::aurora::device::code::TOO_LONG
        ))
    }
}

/// A device that also writes every line it receives to stderr (`emulate --log`),
/// with the device's state after it (the supply: both outputs and currents).
/// A failed write to stderr stops the emulator with that error.
pub struct Logged<D>(pub D);

impl<D: LineDevice> Logged<D> {
    fn log(&self, received: &str) -> io::Result<()> {
        let mut err = io::stderr().lock();
        match self.0.status() {
            Some(state) => writeln!(err, "rx {received} | {state}"),
            None => writeln!(err, "rx {received}"),
        }
        .and_then(|()| err.flush())
        .map_err(|e| io::Error::new(e.kind(), format!("log to stderr: {e}")))
    }
}

impl<D: LineDevice> LineDevice for Logged<D> {
    const TERMINATOR: u8 = D::TERMINATOR;
    const MAX_LINE: usize = D::MAX_LINE;
    fn reply(&mut self, line: &[u8]) -> io::Result<Vec<u8>> {
        let reply = self.0.reply(line)?;
        self.log(String::from_utf8_lossy(line).trim_end())?;
        Ok(reply)
    }
    fn reply_overlong(&mut self) -> Vec<u8> {
        let reply = self.0.reply_overlong();
        // The reply stands; a log failure shows at the next ordinary line.
        let _ = self.log(&format!("(line over {} bytes, rejected)", D::MAX_LINE));
        reply
    }
    fn status(&self) -> Option<String> {
        self.0.status()
    }
}

/// `TTYPort::pair` is not thread-safe (serialport's own note): one at a time.
static PAIR_LOCK: Mutex<()> = Mutex::new(());

/// Locks a mutex even if a panicking thread poisoned it (the data is plain state).
pub fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// A device served on a pseudo-terminal by a background thread.
pub struct Emulator<D: LineDevice> {
    path: String,
    device: Arc<Mutex<D>>,
    stop: Arc<AtomicBool>,
    delay_ms: Arc<AtomicU64>,
    thread: Option<JoinHandle<io::Result<()>>>,
    _slave: Option<TTYPort>,
}

impl<D: LineDevice> Emulator<D> {
    /// Opens a pty pair and starts serving `device` on it.
    pub fn spawn(device: D) -> io::Result<Self> {
        let (mut master, slave) = {
            let _guard = lock(&PAIR_LOCK);
            TTYPort::pair().map_err(io::Error::other)?
        };
        let path = slave
            .name()
            .ok_or_else(|| io::Error::other("pty has no name"))?;
        master
            .set_timeout(Duration::from_millis(20))
            .map_err(io::Error::other)?;
        let device = Arc::new(Mutex::new(device));
        let stop = Arc::new(AtomicBool::new(false));
        let delay_ms = Arc::new(AtomicU64::new(0));
        let thread = {
            let (device, stop, delay_ms) = (device.clone(), stop.clone(), delay_ms.clone());
            std::thread::spawn(move || serve(&mut master, &device, &stop, &delay_ms))
        };
        Ok(Self {
            path,
            device,
            stop,
            delay_ms,
            thread: Some(thread),
            _slave: Some(slave),
        })
    }

    /// The device path a client opens (e.g. `/dev/pts/7`).
    pub fn path(&self) -> &str {
        &self.path
    }

    /// The served device, to read its state or inject faults.
    pub fn device(&self) -> &Arc<Mutex<D>> {
        &self.device
    }

    /// Delays every reply by `delay` (fault injection: past the client's timeout).
    pub fn set_reply_delay(&self, delay: Duration) {
        self.delay_ms
            .store(delay.as_millis() as u64, Ordering::Relaxed);
    }

    /// Stops answering and closes the device end, as an unplugged cable.
    pub fn disconnect(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
        self._slave = None;
    }

    /// Blocks while the emulator serves; returns why it stopped serving (an
    /// I/O error of the pty or of the log, or a panic of the serve thread).
    pub fn wait(&mut self) -> io::Result<()> {
        let Some(t) = self.thread.take() else {
            return Ok(());
        };
        match t.join() {
            Ok(result) => result,
            Err(_) => Err(io::Error::other("the serve thread panicked")),
        }
    }
}

impl<D: LineDevice> Drop for Emulator<D> {
    fn drop(&mut self) {
        self.disconnect();
    }
}

fn serve<D: LineDevice>(
    master: &mut TTYPort,
    device: &Mutex<D>,
    stop: &AtomicBool,
    delay_ms: &AtomicU64,
) -> io::Result<()> {
    let mut line = Vec::new();
    let mut overlong = false;
    let mut buf = [0u8; 256];
    while !stop.load(Ordering::Relaxed) {
        let n = match master.read(&mut buf) {
            Ok(0) => continue,
            Ok(n) => n,
            Err(e) if is_transient(&e) => continue,
            // EIO while no client holds the slave: wait for one.
            Err(_) => {
                std::thread::sleep(Duration::from_millis(10));
                continue;
            }
        };
        for &b in buf.get(..n).unwrap_or_default() {
            if b == D::TERMINATOR {
                let reply = if std::mem::take(&mut overlong) {
                    lock(device).reply_overlong()
                } else {
                    lock(device).reply(&line)?
                };
                line.clear();
                let delay = delay_ms.load(Ordering::Relaxed);
                if delay > 0 {
                    std::thread::sleep(Duration::from_millis(delay));
                }
                write_back(master, &reply, stop)?;
            } else if line.len() < D::MAX_LINE {
                line.push(b);
            } else {
                // Too long: the whole line is rejected at its terminator.
                overlong = true;
                line.clear();
            }
        }
    }
    Ok(())
}

fn is_transient(e: &io::Error) -> bool {
    matches!(
        e.kind(),
        io::ErrorKind::TimedOut | io::ErrorKind::WouldBlock | io::ErrorKind::Interrupted
    )
}

/// Writes a whole reply, waiting while the client does not read (back-pressure,
/// as a line with flow control: no further command is read until the reply is
/// out, so none is dropped).
fn write_back(master: &mut TTYPort, mut reply: &[u8], stop: &AtomicBool) -> io::Result<()> {
    while !reply.is_empty() && !stop.load(Ordering::Relaxed) {
        match master.write(reply) {
            Ok(n) => reply = reply.get(n..).unwrap_or_default(),
            Err(e) if is_transient(&e) => std::thread::sleep(Duration::from_millis(1)),
            Err(e) => return Err(e),
        }
    }
    master
        .flush()
        .or_else(|e| if is_transient(&e) { Ok(()) } else { Err(e) })
}
