//! The bench as a user (and a hostile user) drives it: the real binary's
//! `run` against the real binary's emulators on real pseudo-terminals. Every
//! stop signal, a stopped process and a stalled tracker end with both supply
//! outputs off — as the supply emulator itself reports — and a complete log.

mod bench_support;

use bench_support::*;
use std::path::{Path, PathBuf};
use std::process::{Child, Output, Stdio};
use std::time::{Duration, Instant};

/// Both emulators and the output directory of one `run`.
struct Bench {
    psu: Emulator,
    _tracker: Emulator,
    out: PathBuf,
}

/// Starts both emulators and `smartjoint run` against them; `run_args` go to `run`.
fn start_bench(name: &str, tracker_args: &[&str], run_args: &[&str]) -> (Bench, Child) {
    let psu = Emulator::start(&["psu"]);
    // Options of `emulate` come before the device.
    let tracker = Emulator::start(&[tracker_args, &["aurora", "--sensors", "2"]].concat());
    let out = scratch(name);
    // The emulator bends its coils about the tracker's x axis: say so, as a
    // calibrated bench would (`calibrate-axis`), so no warning is printed.
    let axis = out.join("axis.toml");
    std::fs::write(
        &axis,
        "joint_axis = [1.0, 0.0, 0.0]\nzero_rad = 0.0\nplane_rms_deg = 0.0\nmax_bend_deg = 40.0\nbase_motion_deg = 0.0\nsamples = 100\n",
    )
    .expect("axis file");
    let run = bin()
        .args([
            "run",
            "--psu",
            &psu.path,
            "--tracker",
            &tracker.path,
            "--axis",
        ])
        .arg(&axis)
        .args(run_args)
        .args(["--scenario", "sine-0.04", "--out"])
        .arg(&out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run starts");
    (
        Bench {
            psu,
            _tracker: tracker,
            out,
        },
        run,
    )
}

/// Rows of the log after its header; every row complete (15 fields, a final newline).
fn log_rows(out: &Path) -> usize {
    let text = std::fs::read_to_string(out.join("run-sine-0.04.csv")).expect("log written");
    assert!(text.ends_with('\n'), "the last row is complete");
    for row in text.lines() {
        assert_eq!(row.split(',').count(), 15, "complete row: {row}");
    }
    text.lines().count() - 1
}

fn report(o: &Output) -> serde_json::Value {
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| {
        panic!(
            "JSON report on stdout ({e}): {}\nstderr: {}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        )
    })
}

/// What every safe ending shows: the supply says off, the log is complete.
fn check_safe_end(b: &Bench, o: &Output) -> (usize, String) {
    let stderr = String::from_utf8_lossy(&o.stderr).to_string();
    let r = report(o);
    assert_eq!(r["outputs_confirmed_off"], true, "{stderr}");
    let (op1, op2) = (b.psu.query("OP1?"), b.psu.query("OP2?"));
    assert_eq!((op1.as_str(), op2.as_str()), ("0", "0"), "the supply says");
    // The emulator's own state, from its log (which reaches us through a pipe).
    b.psu.wait_for("both outputs off", both_off);
    let rows = log_rows(&b.out);
    assert_eq!(
        rows as u64,
        r["samples"].as_u64().expect("samples"),
        "one row per sample"
    );
    assert!(!stderr.contains("DANGER"), "{stderr}");
    // The fault table of the closing note: what the user sees, the outputs, the log.
    println!(
        "exit {:?} | {} | supply OP1? {op1} OP2? {op2} | {rows} log rows = samples",
        o.status.code(),
        stderr.trim().replace('\n', " / "),
    );
    (rows, stderr)
}

#[test]
fn every_stop_signal_switches_both_outputs_off_confirmed() {
    let _quiet = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    for (sig, number) in [("INT", 2), ("TERM", 15), ("HUP", 1), ("QUIT", 3)] {
        let (b, run) = start_bench(&format!("sig{sig}"), &[], GENEROUS);
        b.psu.wait_for("a heater on", heater_on);
        std::thread::sleep(Duration::from_millis(300));
        signal(&run, sig);
        let o = wait_exit(run);
        assert_eq!(o.status.code(), Some(128 + number), "SIG{sig}");
        let (rows, stderr) = check_safe_end(&b, &o);
        assert!(rows >= 6, "SIG{sig}: ran a while first ({rows} rows)");
        assert!(
            stderr.contains(&format!(
                "stopped by SIG{sig}: both outputs off (confirmed), {rows} samples logged"
            )),
            "SIG{sig}: {stderr}"
        );
        assert_eq!(stderr.lines().count(), 1, "one line: {stderr}");
        let r = report(&o);
        assert_eq!(r["ending"], format!("interrupted by SIG{sig}"));
    }
}

/// Ctrl-Z: both outputs off and confirmed *before* the process stops; they
/// stay off while it is stopped; when continued the run ends as interrupted.
#[test]
fn a_terminal_stop_switches_off_first_and_ends_the_run_when_continued() {
    let _quiet = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let (b, run) = start_bench("tstp", &[], GENEROUS);
    b.psu.wait_for("a heater on", heater_on);
    std::thread::sleep(Duration::from_millis(300));
    signal(&run, "TSTP");
    let start = Instant::now();
    while proc_state(&run) != 'T' {
        assert!(start.elapsed() < Duration::from_secs(10), "never stopped");
        std::thread::sleep(Duration::from_millis(5));
    }
    // Stopped: the supply was switched off and read back before the stop. (The
    // emulator's log reaches us through a pipe: give its last lines a moment.)
    let readback_last = |log: &[String]| {
        let tail: Vec<&String> = log.iter().rev().take(3).collect();
        tail.iter().any(|l| l.starts_with("rx OP2?"))
            && tail.iter().any(|l| l.starts_with("rx OP1?"))
    };
    let start = Instant::now();
    while !readback_last(&b.psu.log.lock().expect("log")) {
        let log = b.psu.log.lock().expect("log").clone();
        assert!(
            start.elapsed() < Duration::from_secs(5),
            "the readback came last: {:?}",
            log.iter().rev().take(3).collect::<Vec<_>>()
        );
        drop(log);
        std::thread::sleep(Duration::from_millis(10));
    }
    let state = b.psu.state();
    assert!(both_off(&state), "off before the stop: {state}");
    let received = b.psu.log.lock().expect("log").clone();
    // Longer than many periods: nothing runs, nothing switches on.
    std::thread::sleep(Duration::from_millis(600));
    assert_eq!(
        b.psu.log.lock().expect("log").len(),
        received.len(),
        "silent while stopped"
    );
    signal(&run, "CONT");
    let o = wait_exit(run);
    assert_eq!(o.status.code(), Some(128 + 20), "SIGTSTP");
    let (rows, stderr) = check_safe_end(&b, &o);
    assert!(
        stderr.contains("SIGTSTP: both outputs off (confirmed)"),
        "{stderr}"
    );
    assert!(
        stderr.contains(&format!(
            "stopped by SIGTSTP: both outputs off (confirmed), {rows} samples"
        )),
        "{stderr}"
    );
}

/// SIGSTOP cannot be caught; after SIGCONT the loop finds itself late and
/// stops with a deadline fault instead of running the missed periods back to back.
#[test]
fn a_process_stopped_behind_its_back_faults_on_the_deadline_when_continued() {
    let _quiet = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let (b, run) = start_bench("stop", &[], &[]);
    b.psu.wait_for("a heater on", heater_on);
    std::thread::sleep(Duration::from_millis(300));
    signal(&run, "STOP");
    while proc_state(&run) != 'T' {
        std::thread::sleep(Duration::from_millis(5));
    }
    let before = log_rows(&b.out);
    std::thread::sleep(Duration::from_millis(500));
    signal(&run, "CONT");
    let o = wait_exit(run);
    assert_eq!(o.status.code(), Some(3), "a bench fault");
    let (rows, stderr) = check_safe_end(&b, &o);
    // Frozen between periods, the next period is late; frozen inside a device
    // exchange, that read's deadline has passed. Either ends the run at once.
    assert!(
        stderr.contains("deadline missed") || stderr.contains("timed out"),
        "{stderr}"
    );
    // And it says why: the process was stopped, not the devices slow.
    assert!(
        stderr.contains("the process was stopped (SIGSTOP or a debugger) and continued"),
        "{stderr}"
    );
    assert!(
        rows <= before + 1,
        "no catch-up burst: {before} rows, then {rows}"
    );
}

/// A tracker that answers 350 ms late (period 50 ms): the first late period
/// is a deadline fault, with both outputs off.
#[test]
fn a_stalled_tracker_is_a_deadline_fault() {
    let _quiet = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let (b, run) = start_bench("stall", &["--reply-delay-ms", "350"], &[]);
    let o = wait_exit(run);
    assert_eq!(
        o.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let (rows, stderr) = check_safe_end(&b, &o);
    assert!(
        stderr.contains("deadline missed: a period started"),
        "{stderr}"
    );
    assert!(rows <= 2, "stopped at once: {rows} rows");
}

/// The virtual rig under SIGTERM: the same safe stop, and its log keeps every row.
#[test]
fn the_virtual_rig_stops_safely_on_sigterm() {
    let _quiet = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let out = scratch("rig-term");
    let rig = bin()
        .args(["rig", "--virtual", "--scenario", "sine-0.04", "--out"])
        .arg(&out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("rig starts");
    let log = out.join("rig-sine-0.04.csv");
    let start = Instant::now();
    while std::fs::read_to_string(&log).map_or(0, |t| t.lines().count()) < 20 {
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "the rig never ran"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    signal(&rig, "TERM");
    let o = wait_exit(rig);
    assert_eq!(
        o.status.code(),
        Some(143),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let r = report(&o);
    assert_eq!(r["outputs_confirmed_off"], true);
    assert_eq!(r["emulated_outputs_on"], serde_json::json!([false, false]));
    let text = std::fs::read_to_string(&log).expect("log");
    assert!(text.ends_with('\n'));
    assert_eq!(
        (text.lines().count() - 1) as u64,
        r["samples"].as_u64().expect("samples")
    );
}

/// Two joints from a bench file (two supplies, one tracker with three coils)
/// through the real binary: a stop while both supplies heat switches all four
/// outputs off, confirmed, and each supply says so; the log has one row per
/// joint and sample.
#[test]
fn two_joints_on_two_supplies_stop_with_every_output_off() {
    let _quiet = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let (psu1, psu2) = (Emulator::start(&["psu"]), Emulator::start(&["psu"]));
    // Both joints read 10° while the reference holds 0°: each loop heats its SMA_R at once.
    let tracker = Emulator::start(&["aurora", "--sensors", "3", "--bend-deg", "10"]);
    let out = scratch("two-joints");
    let bench = out.join("bench.toml");
    let axis = "joint_axis = [1.0, 0.0, 0.0]\nzero_rad = 0.0\nplane_rms_deg = 0.0\nmax_bend_deg = 40.0\nbase_motion_deg = 0.0\nsamples = 100\n";
    std::fs::write(out.join("axis.toml"), axis).expect("axis file");
    std::fs::write(
        &bench,
        format!(
            "supplies = [{:?}, {:?}]\ntracker = {:?}\nchain = [10, 11, 12]\n\n\
             [[joint]]\nsma_b = {{ supply = 0, output = 1 }}\nsma_r = {{ supply = 0, output = 2 }}\naxis = \"axis.toml\"\n\n\
             [[joint]]\nsma_b = {{ supply = 1, output = 1 }}\nsma_r = {{ supply = 1, output = 2 }}\naxis = \"axis.toml\"\n",
            psu1.path, psu2.path, tracker.path
        ),
    )
    .expect("bench file");
    let run = bin()
        .args(["run", "--bench"])
        .arg(&bench)
        .args(["--scenario", "two-joints", "--out"])
        .arg(&out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run starts");
    let start = Instant::now();
    while !(heater_on(&psu1.state()) && heater_on(&psu2.state())) {
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "both joints never heated"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    std::thread::sleep(Duration::from_millis(300));
    signal(&run, "TERM");
    let o = wait_exit(run);
    assert_eq!(o.status.code(), Some(128 + 15));
    let r = report(&o);
    assert_eq!(
        r["outputs_confirmed_off"],
        true,
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    for psu in [&psu1, &psu2] {
        assert_eq!(
            (psu.query("OP1?").as_str(), psu.query("OP2?").as_str()),
            ("0", "0")
        );
        psu.wait_for("both outputs off", both_off);
    }
    // One row per joint and sample, joints 0 and 1.
    let text = std::fs::read_to_string(out.join("run-two-joints.csv")).expect("log");
    let rows: Vec<&str> = text.lines().skip(1).collect();
    assert_eq!(
        rows.len() as u64,
        2 * r["samples"].as_u64().expect("samples")
    );
    assert!(rows
        .iter()
        .step_by(2)
        .all(|l| l.split(',').nth(2) == Some("0")));
    assert!(rows
        .iter()
        .skip(1)
        .step_by(2)
        .all(|l| l.split(',').nth(2) == Some("1")));
}

/// A bench file that cannot describe the bench is refused before any port is opened.
#[test]
fn a_bad_bench_file_is_refused_naming_the_field() {
    let out = scratch("bad-bench");
    let bench = out.join("bench.toml");
    // The tracker under another name for the supply's port.
    let link = out.join("tracker-link");
    std::os::unix::fs::symlink("/dev/null", &link).expect("symlink");
    let two_names = format!("supplies = [\"/dev/null\"]\ntracker = {:?}\nchain = [10, 11]\n[[joint]]\nsma_b = {{ supply = 0, output = 1 }}\nsma_r = {{ supply = 0, output = 2 }}\n", link.display().to_string());
    for (text, says) in [
        ("supplies = [\"/dev/null\", \"/dev/null\"]\ntracker = \"/dev/zero\"\nchain = [10, 11, 12]\n[[joint]]\nsma_b = { supply = 0, output = 1 }\nsma_r = { supply = 0, output = 2 }\n[[joint]]\nsma_b = { supply = 1, output = 1 }\nsma_r = { supply = 1, output = 2 }\n", "`supplies`: /dev/null is the device /dev/null already names"),
        (two_names.as_str(), "`tracker`: "),
        ("supplies = [\"/dev/null\"]\ntracker = \"/dev/null\"\nchain = [10, 11]\n[[joint]]\nsma_b = { supply = 0, output = 1 }\nsma_r = { supply = 0, output = 1 }\n", "supply 0 output 1 already drives another wire"),
        ("supplies = [\"/dev/null\"]\ntracker = \"/dev/null\"\nchain = [10, 11]\n[[joint]]\nsma_b = { supply = 1, output = 1 }\nsma_r = { supply = 0, output = 2 }\n", "`sma_b.supply` 1 does not exist"),
        ("supplies = [\"/dev/null\"]\ntracker = \"/dev/null\"\nchain = [10]\n[[joint]]\nsma_b = { supply = 0, output = 1 }\nsma_r = { supply = 0, output = 2 }\n", "`chain`: 1 handles for 1 joints"),
        ("supplies = [\"/dev/null\"]\ntracker = \"/dev/null\"\nchain = [10, 11]\n[[joint]]\nsma_b = { supply = 0, output = 3 }\nsma_r = { supply = 0, output = 2 }\n", "`sma_b.output` is 1 or 2"),
    ] {
        std::fs::write(&bench, text).expect("written");
        let o = bin()
            .args(["run", "--bench"])
            .arg(&bench)
            .args(["--scenario", "sine-0.04", "--out"])
            .arg(&out)
            .output()
            .expect("runs");
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains(says) && stderr.contains("bench.toml"), "{stderr}");
    }
}

/// `calibrate-axis` on real ports (the emulators, whose coils do not move):
/// the sweep heats, finds no bend, says so, and leaves both outputs off.
#[test]
fn calibrate_axis_on_a_joint_that_does_not_move_says_so_with_outputs_off() {
    let _quiet = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let psu = Emulator::start(&["psu"]);
    let tracker = Emulator::start(&["aurora", "--sensors", "3"]);
    let out = scratch("axis-still");
    let sweep = |coils: &str| {
        bin()
            .args([
                "calibrate-axis",
                "--psu",
                &psu.path,
                "--tracker",
                &tracker.path,
            ])
            .args([
                "--coils",
                coils,
                "--bend-s",
                "0.5",
                "--reset-s",
                "0.5",
                "--out",
            ])
            .arg(out.join("axis.toml"))
            .output()
            .expect("runs")
    };
    let o = sweep("0B,0C");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("bent only 0.0°") && stderr.contains("outputs confirmed off"),
        "{stderr}"
    );
    assert!(
        psu.log
            .lock()
            .expect("log")
            .iter()
            .any(|l| l.contains("OP1 1")),
        "it heated"
    );
    assert_eq!(
        (psu.query("OP1?").as_str(), psu.query("OP2?").as_str()),
        ("0", "0")
    );
    assert!(
        !out.join("axis.toml").exists(),
        "no axis file from a failed sweep"
    );
    // A handle the tracker does not report is a usage error, before any current.
    let o = sweep("0A,0F");
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}
