//! The binary against absurd numbers, unusable output paths, full devices and
//! bad parameter files: each ends with a message naming the argument, file,
//! line or path, and a documented exit code — never a panic (exit 101).

use std::io::{BufRead, BufReader, Write};
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_smartjoint"))
}

fn scratch(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("smartjoint-hostile-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

#[test]
fn every_number_a_user_types_is_bounded() {
    for (args, names) in [
        (&["emulate", "aurora", "--sensors", "300"][..], "--sensors"),
        (
            &["emulate", "aurora", "--sensors", "1000000000"],
            "--sensors",
        ),
        (
            &["emulate", "--reply-delay-ms", "99999999", "psu"],
            "--reply-delay-ms",
        ),
        (&["emulate", "psu", "--load-ohm", "nan"], "--load-ohm"),
        // Quoted as typed, not as 300 digits.
        (
            &["emulate", "psu", "--load-ohm", "1e-300"],
            "'--load-ohm <LOAD_OHM>': 1e-300 is out of range",
        ),
        (
            &["robustness", "--spread", "1e300"],
            ": 1e300 is out of range",
        ),
        (&["robustness", "--threads", "100000"], "--threads"),
        (&["robustness", "--threads", "0"], "--threads"),
        (&["robustness", "--runs", "0"], "--runs"),
        (
            &[
                "robustness",
                "--runs",
                "18446744073709551615",
                "--shard",
                "2/2",
            ],
            "--runs",
        ),
        (&["robustness", "--runs", "10", "--shard", "3/2"], "--shard"),
        (&["robustness", "--runs", "10", "--shard", "0/2"], "--shard"),
        (&["robustness", "--runs", "2", "--shard", "1/3"], "--shard"),
        (&["robustness", "--spread", "1.5"], "--spread"),
        (&["robustness", "--spread", "inf"], "--spread"),
        (&["robustness", "--oracle", "mass"], "--oracle"),
        (&["robustness", "--oracle", "convection,"], "--oracle"),
        (&["rig", "--virtual", "--speed", "0"], "--speed"),
        (&["rig", "--virtual", "--speed", "1e9"], "--speed"),
        // A wall period too long for a Duration (it panicked).
        (
            &["rig", "--virtual", "--speed", "1e-300"],
            "speed = 1e-300: allowed",
        ),
        (&["rig", "--virtual", "--speed", "0.0009"], "--speed"),
        (&["rig", "--virtual", "--speed", "nan"], "--speed"),
        (
            &["run", "--psu", "x", "--tracker", "y", "--max-overruns", "0"],
            "--max-overruns",
        ),
        // One device for both: each would read the other's replies.
        (
            &["run", "--psu", "/dev/null", "--tracker", "/dev/null"],
            "are one device",
        ),
        (
            &[
                "calibrate-axis",
                "--psu",
                "/dev/null",
                "--tracker",
                "/dev/null",
            ],
            "are one device",
        ),
    ] {
        let o = run(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(names), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn a_closed_or_full_stdout_is_an_error_not_a_panic() {
    for args in [&["simulate", "list"][..], &["params", "plant"], &["--help"]] {
        let full = std::fs::File::create("/dev/full").expect("/dev/full");
        let o = bin().args(args).stdout(full).output().expect("runs");
        assert_eq!(o.status.code(), Some(5), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("stdout"), "{args:?}: {}", stderr(&o));
    }
    // A closed stdout (`>&-`): Rust's runtime would reopen it on /dev/null
    // and every command would exit 0 with its output lost.
    for args in [
        &["simulate", "list"][..],
        &["params", "plant"],
        &["--help"],
        &["simulate", "obstacle"],
        &["rig", "--virtual"],
    ] {
        let o = Command::new("sh")
            .arg("-c")
            .arg("exec \"$0\" \"$@\" >&-")
            .arg(env!("CARGO_BIN_EXE_smartjoint"))
            .args(args)
            .output()
            .expect("runs");
        assert_eq!(o.status.code(), Some(5), "{args:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("stdout is closed"),
            "{args:?}: {}",
            stderr(&o)
        );
    }
}

#[test]
fn unusable_output_paths_are_found_before_any_work() {
    // summary.json is a directory: refused at once, with the path.
    let out = scratch("summary-dir");
    std::fs::create_dir_all(out.join("summary.json")).expect("dir");
    let start = Instant::now();
    let o = bin()
        .args(["thesis", "--out"])
        .arg(&out)
        .output()
        .expect("runs");
    assert_eq!(o.status.code(), Some(5), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(&out.join("summary.json").display().to_string()),
        "{}",
        stderr(&o)
    );
    println!("refused in {:?}", start.elapsed());
    // An --out under a file: the path is in the message.
    let o = run(&["simulate", "obstacle", "--out", "/proc/version/x"]);
    assert_eq!(o.status.code(), Some(5), "{}", stderr(&o));
    assert!(stderr(&o).contains("/proc/version/x"), "{}", stderr(&o));
    // An --out that is a file, or a device: said so, not "File exists".
    let file = scratch("out-is-a-file").join("plant.toml");
    std::fs::write(&file, "x").expect("write");
    for path in [file.to_str().expect("utf-8 path"), "/dev/null"] {
        for command in [
            &["simulate", "sine-0.04"][..],
            &["thesis"],
            &["robustness"],
            &["rig", "--virtual"],
            // Before the ports are opened (these would fail: not serial ports).
            &["run", "--psu", "/dev/null", "--tracker", "/dev/zero"],
        ] {
            let mut args = command.to_vec();
            args.extend(["--out", path]);
            let o = run(&args);
            assert_eq!(o.status.code(), Some(5), "{args:?}: {}", stderr(&o));
            assert!(
                stderr(&o).contains(&format!("{path}: exists and is not a directory")),
                "{args:?}: {}",
                stderr(&o)
            );
        }
    }
    assert_eq!(std::fs::read_to_string(&file).expect("read"), "x");
}

/// The binary with a file-size limit of 0 (`ulimit -f 0`, SIGXFSZ ignored): a
/// file can be created but not a byte written to it, which is how a full disk
/// fails (the create succeeds, the write does not).
fn run_unable_to_write(args: &[&str], out: &std::path::Path) -> Output {
    Command::new("sh")
        .arg("-c")
        .arg("trap '' XFSZ; ulimit -f 0; exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_smartjoint"))
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .expect("runs")
}

#[test]
fn a_directory_that_takes_no_bytes_fails_at_once_and_is_left_empty() {
    for (name, args) in [
        ("simulate", &["simulate", "sine-0.04"][..]),
        ("thesis", &["thesis"]),
        ("robustness", &["robustness", "--runs", "2"]),
    ] {
        let out = scratch(&format!("no-bytes-{name}"));
        let o = run_unable_to_write(args, &out);
        assert_eq!(o.status.code(), Some(5), "{name}: {}", stderr(&o));
        assert!(
            stderr(&o).contains(&out.display().to_string()),
            "{name}: {}",
            stderr(&o)
        );
        // Not even the probe that found the directory unusable is left behind.
        let left: Vec<_> = std::fs::read_dir(&out)
            .expect("out dir")
            .map(|e| e.expect("entry").file_name())
            .collect();
        assert!(left.is_empty(), "{name} left {left:?}");
    }
}

#[test]
fn a_full_disk_under_the_bench_log_ends_the_run_with_outputs_off() {
    let out = scratch("full-log");
    // The log file is the full device: the first row cannot be written.
    std::os::unix::fs::symlink("/dev/full", out.join("rig-sine-0.04.csv")).expect("symlink");
    let o = bin()
        .args([
            "rig",
            "--virtual",
            "--scenario",
            "sine-0.04",
            "--speed",
            "20",
            "--out",
        ])
        .arg(&out)
        .output()
        .expect("runs");
    assert_eq!(o.status.code(), Some(5), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("rig-sine-0.04.csv") && stderr(&o).contains("No space left"),
        "{}",
        stderr(&o)
    );
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON report");
    assert_eq!(r["outputs_confirmed_off"], true);
    assert_eq!(r["emulated_outputs_on"], serde_json::json!([false, false]));
    assert!(!stderr(&o).contains("completed"));
}

#[test]
fn an_emulator_whose_log_fails_exits_with_the_reason() {
    let full = std::fs::File::create("/dev/full").expect("/dev/full");
    let mut child = bin()
        .args(["emulate", "--log", "psu"])
        .stdout(Stdio::piped())
        .stderr(full)
        .spawn()
        .expect("starts");
    let mut path = String::new();
    BufReader::new(child.stdout.take().expect("stdout"))
        .read_line(&mut path)
        .expect("path");
    let mut port = serialport::new(path.trim(), 9600)
        .timeout(Duration::from_millis(50))
        .open_native()
        .expect("opens");
    port.write_all(b"*IDN?\n").expect("write");
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait") {
            break s;
        }
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "the emulator lives on with a dead log"
        );
        std::thread::sleep(Duration::from_millis(10));
    };
    assert_eq!(status.code(), Some(1));
}

/// Files that pass the field checks but used to fail later with internal
/// names: now refused at load, naming the file and, where there is one, the line.
#[test]
fn parameter_files_are_checked_whole_at_load() {
    let out = scratch("files");
    let plant = String::from_utf8(run(&["params", "plant"]).stdout).expect("utf-8");
    let controller = String::from_utf8(run(&["params", "controller"]).stdout).expect("utf-8");
    let line_of = |text: &str, field: &str| {
        text.lines()
            .position(|l| l.starts_with(&format!("{field} =")))
            .map(|i| i + 1)
            .expect("field in the file")
    };
    let edit = |text: &str, field: &str, value: &str| {
        text.lines()
            .map(|l| {
                if l.starts_with(&format!("{field} =")) {
                    format!("{field} = {value}")
                } else {
                    l.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n")
    };
    for (kind, base, field, value) in [
        ("plant", &plant, "internal_step_s", "1e-300"),
        ("plant", &plant, "internal_step_s", "1e-6"),
        ("plant", &plant, "surface_area_m2", "5e-324"),
        ("plant", &plant, "resistance_ohm", "1e300"),
        ("controller", &controller, "sample_period_s", "1e-300"),
    ] {
        let file = out.join(format!("{kind}-{field}.toml"));
        std::fs::write(&file, edit(base, field, value)).expect("write");
        let o = bin()
            .args(["simulate", "sine-0.04", &format!("--{kind}-params")])
            .arg(&file)
            .arg("--out")
            .arg(out.join("results"))
            .output()
            .expect("runs");
        assert_eq!(
            o.status.code(),
            Some(2),
            "{field} = {value}: {}",
            stderr(&o)
        );
        let want = format!("{kind}-{field}.toml:{}:", line_of(base, field));
        assert!(
            stderr(&o).contains(&want) && stderr(&o).contains(field),
            "{field} = {value}: {}",
            stderr(&o)
        );
    }
    assert!(!out.join("results").exists(), "no output from a bad file");
}

#[test]
fn an_input_file_that_never_ends_or_is_huge_is_refused_unread() {
    // `/dev/zero` used to be read until the machine's memory ran out (the
    // OOM killer ended `run --bench /dev/zero`); a sparse file checks the
    // length test that refuses a regular file before reading it.
    let out = scratch("endless");
    let huge = out.join("huge.toml");
    std::fs::File::create(&huge)
        .and_then(|f| f.set_len((1 << 20) + 1))
        .expect("sparse file");
    let study = out.join("study.json");
    std::fs::File::create(&study)
        .and_then(|f| f.set_len((1 << 30) + 1))
        .expect("sparse file");
    let results = out.join("results");
    let huge = huge.to_str().expect("utf-8 path");
    let study = study.to_str().expect("utf-8 path");
    let results = results.to_str().expect("utf-8 path");
    for (args, path, limit) in [
        (
            &["simulate", "sine-0.04", "--plant-params", "/dev/zero"][..],
            "/dev/zero",
            "1 MiB",
        ),
        (
            &["simulate", "sine-0.04", "--controller-params", "/dev/zero"],
            "/dev/zero",
            "1 MiB",
        ),
        (
            &["simulate", "sine-0.04", "--controller-model", huge],
            huge,
            "1 MiB",
        ),
        (
            &["calibration", "--plant-params", "/dev/zero"],
            "/dev/zero",
            "1 MiB",
        ),
        (
            &["robustness", "--runs", "2", "--controller-params", huge],
            huge,
            "1 MiB",
        ),
        (&["run", "--bench", "/dev/zero"], "/dev/zero", "1 MiB"),
        (
            &[
                "run",
                "--psu",
                "/dev/null",
                "--tracker",
                "/dev/zero",
                "--axis",
                huge,
            ],
            huge,
            "1 MiB",
        ),
        (&["robustness", "merge", study], study, "1024 MiB"),
    ] {
        // `calibration` writes nothing, so it takes no --out.
        let out_args = if args[0] == "calibration" {
            &[][..]
        } else {
            &["--out", results][..]
        };
        let o = bin().args(args).args(out_args).output().expect("runs");
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        // A device is refused before it is opened; a regular file by its length.
        let says = if path.starts_with("/dev/") {
            format!("{path}: a device, not a regular file")
        } else {
            format!("{path}: larger than {limit}")
        };
        assert!(e.contains(&says), "{args:?}: {e}");
    }
    assert!(
        !out.join("results").exists(),
        "no output from a refused file"
    );
}

#[test]
fn a_signal_stops_thesis_between_runs_and_leaves_no_summary() {
    let out = scratch("thesis-signal");
    let child = bin()
        .args(["thesis", "--out"])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starts");
    // Once the first run's CSV is there, the suite has ≈ 100 runs to go.
    let csvs = || {
        std::fs::read_dir(&out).map_or(0, |d| {
            d.flatten()
                .filter(|e| e.file_name().to_string_lossy().ends_with(".csv"))
                .count()
        })
    };
    let started = Instant::now();
    while csvs() == 0 && started.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(5));
    }
    let killed = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(killed.success());
    let o = child.wait_with_output().expect("ends");
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(128 + 15), "{e}");
    assert!(
        e.contains("stopped by SIGTERM") && e.contains("no summary.json"),
        "{e}"
    );
    let names: Vec<String> = std::fs::read_dir(&out)
        .expect("out")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    assert!(!names.iter().any(|n| n == "summary.json"), "{names:?}");
    assert!(!names.iter().any(|n| n.ends_with(".tmp")), "{names:?}");
    // Each CSV written is whole: 20 s of 50 ms samples or more, a full last line.
    let written: Vec<_> = names.iter().filter(|n| n.ends_with(".csv")).collect();
    assert!(!written.is_empty() && written.len() < 75, "{written:?}");
    for name in written {
        let text = std::fs::read_to_string(out.join(name)).expect("csv");
        assert!(text.ends_with('\n') && text.lines().count() > 400, "{name}");
    }
}

/// A FIFO (or a device) named as an input file is refused before it is
/// opened: opening a FIFO would block until a writer came, and the command
/// would then outlive any stop signal (one ran 652 s until SIGKILL).
#[test]
fn an_input_that_is_a_fifo_is_refused_at_once() {
    let dir = scratch("fifo");
    let fifo = dir.join("input.toml");
    let made = Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .expect("mkfifo runs");
    assert!(made.success());
    let f = fifo.to_str().expect("utf-8 path");
    let out = dir.join("out");
    let out = out.to_str().expect("utf-8 path");
    for args in [
        &["run", "--bench", f, "--out", out][..],
        &[
            "run",
            "--psu",
            "/dev/null",
            "--tracker",
            "/dev/zero",
            "--axis",
            f,
            "--out",
            out,
        ],
        &["rig", "--virtual", "--axis", f, "--out", out],
        &["simulate", "sine-0.04", "--plant-params", f, "--out", out],
        &[
            "simulate",
            "sine-0.04",
            "--controller-params",
            f,
            "--out",
            out,
        ],
        &[
            "robustness",
            "--runs",
            "2",
            "--controller-params",
            f,
            "--out",
            out,
        ],
        &["robustness", "merge", f, "--out", out],
    ] {
        let mut child = bin()
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("starts");
        let start = Instant::now();
        while child.try_wait().expect("wait").is_none() {
            if start.elapsed() > Duration::from_secs(20) {
                let _ = child.kill();
                panic!("{args:?} blocked on the FIFO");
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        let o = child.wait_with_output().expect("output");
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(
            e.contains(&format!("{f}: a FIFO, not a regular file")),
            "{args:?}: {e}"
        );
    }
}

/// Axis files that cannot describe a joint are refused on load, naming the field.
#[test]
fn an_axis_file_is_checked_field_by_field() {
    let dir = scratch("axis-fields");
    let good = [
        ("joint_axis", "[1.0, 0.0, 0.0]"),
        ("zero_rad", "0.0"),
        ("plane_rms_deg", "0.0"),
        ("max_bend_deg", "40.0"),
        ("base_motion_deg", "0.0"),
        ("samples", "100"),
    ];
    for (field, value, says) in [
        ("plane_rms_deg", "nan", "`plane_rms_deg` = NaN"),
        ("base_motion_deg", "inf", "`base_motion_deg` = inf"),
        ("max_bend_deg", "-3.0", "`max_bend_deg` = -3.0"),
        ("samples", "0", "`samples` = 0"),
        ("zero_rad", "3.0", "`zero_rad` = 3.0"),
        ("zero_rad", "nan", "`zero_rad` = NaN"),
        (
            "joint_axis",
            "[0.0, 0.0, 0.0]",
            "`joint_axis` must be a unit vector",
        ),
        (
            "joint_axis",
            "[1.0, 1.0, 0.0]",
            "`joint_axis` must be a unit vector",
        ),
    ] {
        let text: String = good
            .iter()
            .map(|(k, v)| format!("{k} = {}\n", if *k == field { value } else { v }))
            .collect();
        let path = dir.join("axis.toml");
        std::fs::write(&path, text).expect("written");
        let o = bin()
            .args(["rig", "--virtual", "--axis"])
            .arg(&path)
            .args(["--out"])
            .arg(dir.join("out"))
            .output()
            .expect("runs");
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{field} = {value}: {e}");
        assert!(
            e.contains(says) && e.contains("axis.toml"),
            "{field} = {value}: {e}"
        );
    }
}

/// A wrong setup is a fault, not a completed run: a flipped axis (the joint
/// moves away from the reference while the wire that should close the error
/// heats) and an axis orthogonal to the bend (the joint never seems to move)
/// end the emulated bench with outputs off, exit 3 and the likely causes.
#[test]
fn a_flipped_or_orthogonal_axis_is_a_fault_within_seconds() {
    let dir = scratch("wrong-axis");
    for (axis, says, within_s) in [
        (
            "[-1.0, 0.0, 0.0]",
            "moves away from the reference while SMA_B heats",
            2.5,
        ),
        ("[0.0, 1.0, 0.0]", "does not move while SMA_B heats", 5.0),
    ] {
        let path = dir.join("axis.toml");
        std::fs::write(
            &path,
            format!("joint_axis = {axis}\nzero_rad = 0.0\nplane_rms_deg = 0.0\nmax_bend_deg = 40.0\nbase_motion_deg = 0.0\nsamples = 100\n"),
        )
        .expect("written");
        let o = bin()
            .args(["rig", "--virtual", "--speed", "20", "--axis"])
            .arg(&path)
            .arg("--out")
            .arg(dir.join("out"))
            .output()
            .expect("runs");
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(3), "{axis}: {e}");
        assert!(e.contains(says) && e.contains("axis file"), "{axis}: {e}");
        let r: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON report");
        assert_eq!(r["outputs_confirmed_off"], true);
        assert_eq!(r["emulated_outputs_on"], serde_json::json!([false, false]));
        let samples = r["samples"].as_f64().expect("samples");
        // τ = 50 ms: the fault came within `within_s` of the run's start.
        assert!(samples * 0.05 <= within_s, "{axis}: {samples} samples");
        println!("{axis}: fault after {:.2} s", samples * 0.05);
    }
}

/// `ulimit -f` (systemd's LimitFSIZE) used to kill `thesis` with SIGXFSZ,
/// leaving a `.tmp` file; the signal is ignored, so the write fails with
/// EFBIG and the command ends as on a full disk (exit 5), leaving no `.tmp`.
#[test]
fn a_file_size_limit_is_a_write_error_not_a_death() {
    let out = scratch("fsize");
    let o = Command::new("sh")
        .arg("-c")
        .arg("ulimit -f 64; exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_smartjoint"))
        .args(["thesis", "--out"])
        .arg(&out)
        .output()
        .expect("runs");
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(5), "{e}");
    assert!(e.contains("File too large"), "{e}");
    let left: Vec<String> = std::fs::read_dir(&out)
        .expect("out")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    assert!(!left.iter().any(|n| n.ends_with(".tmp")), "{left:?}");
    assert!(!left.iter().any(|n| n == "summary.json"), "{left:?}");
}

/// `robustness` stops between draws on SIGTERM: the draws under way finish,
/// none starts, and no partial study is written as if it were whole.
#[test]
fn a_signal_stops_robustness_between_draws_and_writes_no_study() {
    let out = scratch("robustness-signal");
    let child = bin()
        .args(["robustness", "--runs", "400", "--threads", "1", "--out"])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starts");
    std::thread::sleep(Duration::from_millis(1500));
    let killed = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(killed.success());
    let started = Instant::now();
    let o = child.wait_with_output().expect("ends");
    let e = stderr(&o);
    assert!(started.elapsed() < Duration::from_secs(30), "it ran on");
    assert_eq!(o.status.code(), Some(128 + 15), "{e}");
    assert!(
        e.contains("robustness stopped by SIGTERM") && e.contains("no study written"),
        "{e}"
    );
    assert!(!out.join("robustness.json").exists());
}

/// An empty or busy port is named with the device's role and its path.
#[test]
fn an_empty_or_busy_port_names_the_device() {
    let out = scratch("ports");
    let o = bin()
        .args(["run", "--psu", "", "--tracker", "/dev/null", "--out"])
        .arg(&out)
        .output()
        .expect("runs");
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("the supply's port is empty"),
        "{}",
        stderr(&o)
    );
    // A supply emulator whose port another program holds.
    let mut psu = bin()
        .args(["emulate", "psu"])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("emulator starts");
    let mut path = String::new();
    BufReader::new(psu.stdout.take().expect("stdout"))
        .read_line(&mut path)
        .expect("path");
    let path = path.trim().to_string();
    let held = serialport::new(&path, 9600)
        .open_native()
        .expect("the test holds the port");
    let o = bin()
        .args(["run", "--psu", &path, "--tracker", "/dev/null", "--out"])
        .arg(&out)
        .output()
        .expect("runs");
    drop(held);
    let _ = psu.kill();
    let _ = psu.wait();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(
        e.contains(&format!("the supply's port {path} is busy")),
        "{e}"
    );
}
