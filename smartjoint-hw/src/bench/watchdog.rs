//! The output guard: a second process that switches every supply output off
//! when the control process dies without having done so (SIGKILL, the OOM
//! killer, an abort, a segfault, a panic that aborts).
//!
//! The pair, as [`OutputGuard::spawn`] sets it up:
//! - the guard inherits a duplicate of every supply's line (the same open
//!   port: a locked port is never opened twice) and the read end of a pipe
//!   whose only write end the control process holds;
//! - whatever ends the control process, the kernel closes that write end, and
//!   the guard's read returns. If the control process wrote `off` first
//!   ([`OutputGuard::disarm`]: its outputs are confirmed off and it sets no
//!   current again) the guard exits quietly; otherwise it terminates any
//!   half-written command, switches every output off and reads each back
//!   ([`serve`]);
//! - the guard ignores every catchable stop signal (Ctrl-C and Ctrl-Z reach
//!   the whole job: the control process handles them), and the control
//!   process checks before every current it sets that the guard is still
//!   there ([`Guarded`]): a guard that died ends the run, outputs off.
//!
//! What still defeats it: SIGKILL of both processes (`kill -9 -PGID`, a
//! cgroup kill), SIGSTOP of the control process (the outputs stay as they
//! are until it is continued, when the first late period is a fault), power
//! loss of the computer, a cable pulled out. A bench should add what no
//! software can replace: the supply's own current limit set at the wire's
//! safe current, and a hardware watchdog relay in the heater circuit.

use super::io::DeviceError;
use super::io::{CurrentSource, Reading};
use crate::cpx::driver::CpxSupply;
use std::io::{self, PipeWriter, Read, Write};
use std::os::fd::{AsRawFd, BorrowedFd, RawFd};
use std::os::unix::process::CommandExt;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// What the control process writes before it lets the guard go.
const DISARM: &[u8] = b"off\n";

/// The signals the guard ignores: every catchable one whose default action
/// ends or stops a process, but the signals of a broken process.
const IGNORED: [libc::c_int; 18] = [
    libc::SIGHUP,
    libc::SIGINT,
    libc::SIGQUIT,
    libc::SIGUSR1,
    libc::SIGUSR2,
    libc::SIGPIPE,
    libc::SIGALRM,
    libc::SIGTERM,
    libc::SIGSTKFLT,
    libc::SIGTSTP,
    libc::SIGTTIN,
    libc::SIGTTOU,
    libc::SIGXCPU,
    libc::SIGXFSZ,
    libc::SIGVTALRM,
    libc::SIGPROF,
    libc::SIGIO,
    libc::SIGPWR,
];

/// The control process's end of the pair.
#[derive(Debug)]
pub struct OutputGuard {
    child: Child,
    disarm: Option<PipeWriter>,
}

impl OutputGuard {
    /// Starts the guard: `program` with `--watch-fd N` and one `--line-fd N`
    /// per line appended, each descriptor inherited under its own number; the
    /// program must hand them to [`serve`] (the `smartjoint` binary does
    /// this in a hidden subcommand). Call it once the supplies are connected
    /// and before any output is switched on.
    pub fn spawn(mut program: Command, lines: &[BorrowedFd<'_>]) -> io::Result<Self> {
        let (read, write) = io::pipe()?;
        let mut keep: Vec<RawFd> = vec![read.as_raw_fd()];
        keep.extend(lines.iter().map(AsRawFd::as_raw_fd));
        program.arg("--watch-fd").arg(keep[0].to_string());
        for fd in &keep[1..] {
            program.arg("--line-fd").arg(fd.to_string());
        }
        program.stdin(Stdio::null()).stdout(Stdio::null());
        // SAFETY: between fork and exec the closure calls only fcntl and
        // signal, both async-signal-safe, and allocates nothing (`keep` is
        // moved in whole).
        unsafe {
            program.pre_exec(move || {
                for &fd in &keep {
                    // Inherited across exec: every other descriptor (the
                    // pipe's write end among them) is close-on-exec.
                    if libc::fcntl(fd, libc::F_SETFD, 0) == -1 {
                        return Err(io::Error::last_os_error());
                    }
                }
                for sig in IGNORED {
                    libc::signal(sig, libc::SIG_IGN);
                }
                Ok(())
            });
        }
        let child = program.spawn()?;
        drop(read);
        Ok(Self {
            child,
            disarm: Some(write),
        })
    }

    /// The guard's process id.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// Whether the guard is still running (it may not be: `kill -9` of it alone).
    pub fn is_alive(&mut self) -> bool {
        matches!(self.child.try_wait(), Ok(None))
    }

    /// Lets the guard go: call only with every output confirmed off and none
    /// to be switched on again. Waits up to 2 s for it to exit, so the lines
    /// are free when the command returns.
    pub fn disarm(&mut self) {
        if let Some(mut w) = self.disarm.take() {
            let _ = w.write_all(DISARM);
        }
        let start = Instant::now();
        while self.is_alive() && start.elapsed() < Duration::from_secs(2) {
            std::thread::sleep(Duration::from_millis(2));
        }
    }
}

/// What the guard did.
#[derive(Debug)]
#[non_exhaustive]
pub enum Verdict {
    /// The control process confirmed its outputs off: nothing to do.
    Disarmed,
    /// The control process ended without confirming: each line's switch-off.
    SwitchedOff(Vec<Result<(), crate::cpx::Error>>),
}

/// The guard's side: waits until the control process ends (`watch` reads
/// end of file), then, unless it disarmed the guard, switches every output
/// of every supply off and confirms each by readback. Returns at once after
/// the control process ends.
pub fn serve<W: Read, P: Read + Write>(mut watch: W, lines: Vec<CpxSupply<P>>) -> Verdict {
    let mut said = Vec::new();
    let mut buf = [0u8; 64];
    loop {
        match watch.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => said.extend_from_slice(&buf[..n]),
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            // A pipe that cannot be read is taken as the control process gone.
            Err(_) => break,
        }
    }
    if said.ends_with(DISARM) {
        return Verdict::Disarmed;
    }
    Verdict::SwitchedOff(lines.into_iter().map(|mut s| s.take_over_off()).collect())
}

/// A current source whose outputs the guard watches: before every current it
/// sets it checks the guard is alive, and once its outputs are confirmed off
/// it disarms the guard. Dropped without ever having set a current (a setup
/// step failed after the guard started), it disarms the guard too: the
/// supplies were switched off when they connected and nothing switched them on.
pub struct Guarded<S> {
    source: S,
    guard: OutputGuard,
    driven: bool,
}

impl<S: CurrentSource> Guarded<S> {
    /// `source`, watched by `guard` (spawned on `source`'s lines).
    pub fn new(source: S, guard: OutputGuard) -> Self {
        Self {
            source,
            guard,
            driven: false,
        }
    }
}

impl<S> Drop for Guarded<S> {
    fn drop(&mut self) {
        if !self.driven {
            self.guard.disarm();
        }
    }
}

impl<S: CurrentSource> CurrentSource for Guarded<S> {
    fn joints(&self) -> usize {
        self.source.joints()
    }
    fn drive(
        &mut self,
        currents_a: &[(f64, f64)],
        readings: &mut [[Reading; 2]],
    ) -> Result<(), DeviceError> {
        if !self.guard.is_alive() {
            return Err(DeviceError::GuardGone(self.guard.pid()));
        }
        self.driven = true;
        self.source.drive(currents_a, readings)
    }
    fn all_off(&mut self) -> Result<(), DeviceError> {
        self.source.all_off()?;
        self.guard.disarm();
        Ok(())
    }
}
