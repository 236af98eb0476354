//! Outputs off whatever ends a bench command, as the supply emulator itself
//! reports over its line: every signal 1–31 but SIGKILL and SIGSTOP at random
//! moments (in the first 200 ms, any time, or during the shutdown that an
//! earlier SIGTERM began) sent to `run`, `calibrate-axis` and the two-joint
//! bench; SIGKILL of the control process, after which the output guard
//! switches every output off within two sample periods; the guard killed
//! alone. The real binary against the real binary's emulators, each in its
//! own process, on real pseudo-terminals.

mod bench_support;

use bench_support::*;
use std::io::{BufRead, BufReader, Read};
use std::os::unix::process::ExitStatusExt;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// A seeded generator: the cases are random but reproducible (the seed is printed).
struct Lcg(u64);

impl Lcg {
    fn below(&mut self, n: u64) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 33) % n.max(1)
    }
}

fn seed() -> u64 {
    std::env::var("SMARTJOINT_TEST_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0x5eed)
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    Run,
    CalibrateAxis,
    TwoJoints,
}

const AXIS: &str = "joint_axis = [1.0, 0.0, 0.0]\nzero_rad = 0.0\nplane_rms_deg = 0.0\nmax_bend_deg = 40.0\nbase_motion_deg = 0.0\nsamples = 100\n";

/// The emulated devices of one kind of bench command, started once for many cases.
struct Bench {
    kind: Kind,
    supplies: Vec<Emulator>,
    tracker: Emulator,
    dir: PathBuf,
}

impl Bench {
    fn new(kind: Kind) -> Self {
        let joints = if kind == Kind::TwoJoints { 2 } else { 1 };
        let supplies: Vec<Emulator> = (0..joints).map(|_| Emulator::start(&["psu"])).collect();
        // The coils read 10° while the reference starts at 0°: a loop heats SMA_R at once.
        let sensors = (joints + 1).to_string();
        let tracker = Emulator::start(&["aurora", "--sensors", &sensors, "--bend-deg", "10"]);
        let dir = scratch(&format!("guard-{kind:?}"));
        std::fs::write(dir.join("axis.toml"), AXIS).expect("axis file");
        let mut bench = format!(
            "supplies = [{}]\ntracker = {:?}\nchain = [10, 11, 12]\n",
            supplies
                .iter()
                .map(|s| format!("{:?}", s.path))
                .collect::<Vec<_>>()
                .join(", "),
            tracker.path
        );
        for j in 0..joints {
            bench.push_str(&format!(
                "\n[[joint]]\nsma_b = {{ supply = {j}, output = 1 }}\nsma_r = {{ supply = {j}, output = 2 }}\naxis = \"axis.toml\"\n"
            ));
        }
        std::fs::write(dir.join("bench.toml"), bench).expect("bench file");
        Self {
            kind,
            supplies,
            tracker,
            dir,
        }
    }

    /// The command, without core dumps (the fatal signals would write them).
    fn command(&self, extra: &[&str]) -> Command {
        let mut c = Command::new("sh");
        c.arg("-c")
            .arg("ulimit -c 0; exec \"$0\" \"$@\"")
            .arg(env!("CARGO_BIN_EXE_smartjoint"));
        let (psu, tracker) = (&self.supplies[0].path, &self.tracker.path);
        let out = self.dir.join("out");
        match self.kind {
            Kind::Run => {
                c.args(["run", "--psu", psu, "--tracker", tracker, "--axis"])
                    .arg(self.dir.join("axis.toml"))
                    .args(["--scenario", "sine-0.04", "--out"])
                    .arg(out);
            }
            Kind::TwoJoints => {
                c.args(["run", "--bench"])
                    .arg(self.dir.join("bench.toml"))
                    .args(["--scenario", "two-joints", "--out"])
                    .arg(out);
            }
            Kind::CalibrateAxis => {
                c.args(["calibrate-axis", "--psu", psu, "--tracker", tracker])
                    .args(["--bend-s", "1", "--reset-s", "1", "--out"])
                    .arg(self.dir.join("fitted-axis.toml"));
            }
        }
        c.args(extra)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        c
    }

    fn log(&self) -> Option<PathBuf> {
        match self.kind {
            Kind::Run => Some(self.dir.join("out/run-sine-0.04.csv")),
            Kind::TwoJoints => Some(self.dir.join("out/run-two-joints.csv")),
            Kind::CalibrateAxis => None,
        }
    }

    fn log_lines(&self) -> Vec<usize> {
        self.supplies
            .iter()
            .map(|s| s.log.lock().expect("log").len())
            .collect()
    }

    /// Whether any output was on in the emulators' logs since `from`.
    fn heated_since(&self, from: &[usize]) -> bool {
        // The emulators' logs reach us through pipes: let their last lines arrive.
        std::thread::sleep(Duration::from_millis(30));
        self.supplies.iter().zip(from).any(|(s, &n)| {
            s.log.lock().expect("log")[n..]
                .iter()
                .filter_map(|l| l.split_once(" | ").map(|(_, st)| st.to_string()))
                .any(|st| heater_on(&st))
        })
    }

    /// Every output of every supply reads off, asked over its own line.
    fn assert_all_off(&self, case: &str) {
        for (i, s) in self.supplies.iter().enumerate() {
            let (op1, op2) = (s.query("OP1?"), s.query("OP2?"));
            assert_eq!(
                (op1.as_str(), op2.as_str()),
                ("0", "0"),
                "{case}: supply {i} says"
            );
        }
    }
}

/// Every row of the log is whole: 15 fields and a final newline.
fn assert_log_complete(path: &Option<PathBuf>, case: &str) -> usize {
    let Some(text) = path.as_ref().and_then(|p| std::fs::read_to_string(p).ok()) else {
        return 0;
    };
    if text.is_empty() {
        return 0;
    }
    assert!(text.ends_with('\n'), "{case}: the last row is complete");
    for row in text.lines() {
        assert_eq!(row.split(',').count(), 15, "{case}: complete row {row}");
    }
    text.lines().count() - 1
}

fn kill(child: &Child, sig: i32) {
    let pid = i32::try_from(child.id()).expect("pid");
    // SAFETY: kill(2) on our own child's pid.
    let r = unsafe { libc::kill(pid, sig) };
    assert_eq!(r, 0, "kill {sig}");
}

/// Whether the process `child` is stopped (state `T`).
fn stopped(child: &Child) -> bool {
    proc_state(child) == 'T'
}

/// The signals whose default action ends or stops a process and that a
/// bench command turns into a safe stop (exit 128 + N).
const STOPS: [i32; 16] = [1, 2, 3, 10, 12, 14, 15, 16, 20, 21, 22, 24, 26, 27, 29, 30];
/// The signals of a broken process: left to their default action, so the
/// output guard switches the outputs off.
const FATAL: [i32; 7] = [4, 5, 6, 7, 8, 11, 31];
/// Signals that end nothing: ignored by default (CHLD, CONT, URG, WINCH), by
/// Rust's runtime (PIPE) or by us (XFSZ: a write then fails with EFBIG).
const HARMLESS: [i32; 6] = [13, 17, 18, 23, 25, 28];

#[test]
fn every_signal_at_random_moments_leaves_every_output_off() {
    let _quiet = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let seed = seed();
    let mut rng = Lcg(seed);
    let signals: Vec<i32> = (1..=31).filter(|s| ![9, 19].contains(s)).collect();
    assert_eq!(signals.len(), STOPS.len() + FATAL.len() + HARMLESS.len());
    let mut cases = 0;
    for kind in [Kind::Run, Kind::CalibrateAxis, Kind::TwoJoints] {
        let bench = Bench::new(kind);
        for (i, &sig) in signals.iter().enumerate() {
            // Three kinds of moment, in turn: early, any time, during a shutdown.
            let moment = (i + kind as usize) % 3;
            let delay_ms = match moment {
                0 => rng.below(200),
                1 => rng.below(1500),
                _ => 200 + rng.below(1000),
            };
            let then_ms = 2 + rng.below(30);
            let case = format!(
                "{kind:?} signal {sig} at {delay_ms} ms{} (seed {seed})",
                if moment == 2 {
                    format!(" {then_ms} ms after SIGTERM")
                } else {
                    String::new()
                }
            );
            if let Some(log) = bench.log() {
                let _ = std::fs::remove_file(log);
            }
            let from = bench.log_lines();
            let mut child = bench.command(&[]).spawn().expect("starts");
            std::thread::sleep(Duration::from_millis(delay_ms));
            let first = if moment == 2 {
                kill(&child, libc::SIGTERM);
                std::thread::sleep(Duration::from_millis(then_ms));
                libc::SIGTERM
            } else {
                sig
            };
            if child.try_wait().expect("wait").is_none() {
                kill(&child, sig);
            }
            // A process that stopped (Ctrl-Z and its kin) is continued; one
            // that ignores what it got is asked to stop with SIGTERM.
            let mut asked_term = first == libc::SIGTERM;
            let start = Instant::now();
            while child.try_wait().expect("wait").is_none() {
                let waited = start.elapsed();
                if stopped(&child) && waited > Duration::from_millis(100) {
                    kill(&child, libc::SIGCONT);
                } else if waited > Duration::from_millis(600) && !asked_term {
                    kill(&child, libc::SIGTERM);
                    asked_term = true;
                }
                assert!(waited < Duration::from_secs(30), "{case}: never ended");
                std::thread::sleep(Duration::from_millis(5));
            }
            let o = child.wait_with_output().expect("output");
            let stderr = String::from_utf8_lossy(&o.stderr).to_string();
            let heated = bench.heated_since(&from);
            // The invariant: every output off, as the supplies say, and the log whole.
            bench.assert_all_off(&case);
            let rows = assert_log_complete(&bench.log(), &case);
            assert!(!stderr.contains("DANGER"), "{case}: {stderr}");
            // Confirmed by the command or by its guard; a fatal signal in the
            // instant between the command's confirmation and its message
            // leaves only the supplies' word, checked above.
            if heated && !(moment == 2 && FATAL.contains(&sig)) {
                assert!(stderr.contains("confirmed"), "{case}: {stderr}");
            }
            let status = (o.status.code(), o.status.signal());
            let stop_exit = |s: i32| Some(128 + s);
            let ok = if FATAL.contains(&sig) {
                // Rust's runtime catches SEGV and BUS for its stack-overflow
                // message; one sent by kill(2) has no faulting instruction to
                // repeat, so the command runs on (until SIGTERM). A real fault
                // kills it, and the guard acts.
                let swallowed = [libc::SIGSEGV, libc::SIGBUS].contains(&sig) && asked_term;
                status.1 == Some(sig) || ((moment == 2 || swallowed) && status.0 == stop_exit(15))
            } else if HARMLESS.contains(&sig) {
                // The command ran on until SIGTERM, or to its own end.
                status.0 == stop_exit(15) || (kind == Kind::CalibrateAxis && status.0 == Some(1))
            } else {
                // Handled: 128 + N, the first stop request winning; or, for a
                // signal that came before the handlers were in place, death
                // (or a stop, then SIGTERM) with nothing switched on before.
                status.0 == stop_exit(first)
                    || (!heated && status.1 == Some(first))
                    || (delay_ms < 50 && asked_term && status.0 == stop_exit(15))
            };
            assert!(ok, "{case}: ended {status:?}: {stderr}");
            // The guard speaks when it had to act; a fatal signal right after
            // SIGTERM may land once the command has confirmed the outputs off
            // (and disarmed the guard) but before its message, as above.
            if FATAL.contains(&sig) && status.1 == Some(sig) && heated && moment != 2 {
                assert!(
                    stderr.contains("output guard: the control process ended"),
                    "{case}: the guard acted: {stderr}"
                );
            }
            println!(
                "{case}: {status:?}, heated {heated}, {rows} log rows, outputs off | {}",
                stderr.trim().lines().last().unwrap_or("")
            );
            cases += 1;
        }
    }
    println!("{cases} cases");
    assert_eq!(cases, 87);
}

/// stderr lines of a child with the time each arrived.
fn timed_lines(child: &mut Child) -> Arc<Mutex<Vec<(Instant, String)>>> {
    let lines = Arc::new(Mutex::new(Vec::new()));
    let sink = Arc::clone(&lines);
    let stderr = child.stderr.take().expect("stderr");
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            sink.lock().expect("lines").push((Instant::now(), line));
        }
    });
    lines
}

#[test]
fn sigkill_of_the_control_process_leaves_the_outputs_off_within_two_periods() {
    let _quiet = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let seed = seed();
    let mut rng = Lcg(seed ^ 0x9);
    let bench = Bench::new(Kind::Run);
    let mut acted = Vec::new();
    for trial in 0..50 {
        if let Some(log) = bench.log() {
            let _ = std::fs::remove_file(log);
        }
        let from = bench.log_lines();
        let mut child = bench.command(&[]).spawn().expect("starts");
        let mut stdout = child.stdout.take().expect("stdout");
        let lines = timed_lines(&mut child);
        let delay_ms = rng.below(2000);
        std::thread::sleep(Duration::from_millis(delay_ms));
        let killed_at = Instant::now();
        kill(&child, libc::SIGKILL);
        let status = child.wait().expect("wait");
        assert_eq!(status.signal(), Some(9));
        // The guard holds stdout and stderr until it has done its work.
        let _ = stdout.read_to_end(&mut Vec::new());
        let start = Instant::now();
        while Arc::strong_count(&lines) > 1 {
            assert!(
                start.elapsed() < Duration::from_secs(10),
                "stderr never closed"
            );
            std::thread::sleep(Duration::from_millis(2));
        }
        let case = format!("trial {trial}: SIGKILL at {delay_ms} ms (seed {seed})");
        let heated = bench.heated_since(&from);
        bench.assert_all_off(&case);
        assert_log_complete(&bench.log(), &case);
        let lines = lines.lock().expect("lines").clone();
        let guard = lines
            .iter()
            .find(|(_, l)| l.contains("both outputs switched off and confirmed"));
        match guard {
            Some((at, _)) => {
                let after = at.duration_since(killed_at);
                // Two sample periods of the thesis loop (τ = 50 ms).
                assert!(
                    after <= Duration::from_millis(100),
                    "{case}: confirmed {after:?} after the kill"
                );
                acted.push(after);
            }
            None => assert!(
                !heated,
                "{case}: heated, and no guard confirmed the outputs off: {lines:?}"
            ),
        }
    }
    acted.sort();
    println!(
        "the guard confirmed the outputs off in {} of 50 trials (the others were killed before anything was connected); \
         after the kill: median {:?}, worst {:?}",
        acted.len(),
        acted.get(acted.len() / 2),
        acted.last()
    );
    assert!(
        acted.len() >= 40,
        "most trials killed a running loop: {}",
        acted.len()
    );
}

#[test]
fn a_guard_killed_alone_ends_the_run_with_outputs_off() {
    let _quiet = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let bench = Bench::new(Kind::Run);
    let mut child = bench.command(&[]).spawn().expect("starts");
    bench.supplies[0].wait_for("a heater on", heater_on);
    // The guard is the run's child, started with the hidden subcommand.
    let children =
        std::fs::read_to_string(format!("/proc/{}/task/{}/children", child.id(), child.id()))
            .expect("children");
    let guard: i32 = children
        .split_whitespace()
        .next()
        .and_then(|p| p.parse().ok())
        .expect("a guard process");
    let cmdline = std::fs::read_to_string(format!("/proc/{guard}/cmdline")).expect("cmdline");
    assert!(cmdline.contains("__output-guard"), "{cmdline}");
    // SAFETY: kill(2) on the guard's pid, read from our child's children.
    assert_eq!(unsafe { libc::kill(guard, libc::SIGKILL) }, 0);
    let o = {
        let start = Instant::now();
        while child.try_wait().expect("wait").is_none() {
            assert!(start.elapsed() < Duration::from_secs(10), "the run went on");
            std::thread::sleep(Duration::from_millis(5));
        }
        child.wait_with_output().expect("output")
    };
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{stderr}");
    assert!(
        stderr.contains("the output guard") && stderr.contains("has ended"),
        "{stderr}"
    );
    assert!(stderr.contains("both outputs off, confirmed"), "{stderr}");
    bench.assert_all_off("guard killed");
}
