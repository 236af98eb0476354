//! The `smartjoint` binary as a user runs it.

use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod support;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_smartjoint"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("smartjoint-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

#[test]
fn simulate_prints_the_figures_and_writes_csv_and_svg() {
    let out = scratch("obstacle");
    let o = bin()
        .args(["simulate", "obstacle", "--out"])
        .arg(&out)
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON on stdout");
    assert_eq!(json["name"], "obstacle");
    assert_eq!(json["controller"], "dismc");
    assert_eq!(json["faults"], serde_json::json!(["stall"]));
    assert!(json["max_temperature_c"].as_f64().expect("number") <= 90.0);
    let csv = std::fs::read_to_string(out.join("obstacle-dismc.csv")).expect("csv written");
    assert!(
        csv.starts_with("time_s,joint,reference_rad,measured_rad,true_rad,current_b_a,current_r_a")
    );
    assert_eq!(
        csv.lines().count(),
        1 + 600,
        "one row per 50 ms sample of 30 s"
    );
    assert!(csv.contains("fault-stall"));
    let svg = std::fs::read_to_string(out.join("obstacle-dismc.svg")).expect("svg written");
    assert!(svg.starts_with("<svg") && svg.contains("angle"));
}

#[test]
fn a_bad_parameter_file_is_an_error_with_file_and_line_and_writes_nothing() {
    let out = scratch("bad");
    let plant = bin().args(["params", "plant"]).output().expect("runs");
    assert!(plant.status.success());
    let text = String::from_utf8(plant.stdout).expect("utf-8");
    let line = text
        .lines()
        .position(|l| l.starts_with("mass_kg"))
        .expect("has mass_kg")
        + 1;
    let bad = text.replace(
        &text.lines().nth(line - 1).expect("line").to_string(),
        "mass_kg = -4.0e-5",
    );
    let file = out.join("plant.toml");
    std::fs::write(&file, bad).expect("write");
    let o = bin()
        .args(["simulate", "sine-0.04", "--plant-params"])
        .arg(&file)
        .arg("--out")
        .arg(out.join("results"))
        .output()
        .expect("runs");
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(&format!("plant.toml:{line}:")) && err.contains("mass_kg"),
        "{err}"
    );
    assert!(!out.join("results").exists(), "no output on a bad file");
}

#[test]
fn unknown_scenarios_and_unsupported_runs_say_so() {
    let o = bin()
        .args(["simulate", "no-such-thing"])
        .output()
        .expect("runs");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("smartjoint simulate list"));
    let o = bin().args(["simulate", "list"]).output().expect("runs");
    assert!(String::from_utf8_lossy(&o.stdout).contains("continuous-interlock"));
    // `rig` is always the emulated bench: with or without --virtual it gets
    // as far as the scenario (one part only), not refused for a missing flag.
    for args in [
        &["rig", "--virtual", "--scenario", "bend-levels"][..],
        &["rig", "--scenario", "bend-levels"][..],
    ] {
        let o = bin().args(args).output().expect("runs");
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(
            String::from_utf8_lossy(&o.stderr).contains("one part"),
            "{args:?}"
        );
    }
    // A preview asked of a controller that has none is refused, not ignored.
    let out = scratch("no-preview");
    for (controller, says) in [
        ("pid", "`pid-preview` is the PID with one"),
        ("dismc-thesis", "the thesis' law has none"),
    ] {
        let o = bin()
            .args([
                "simulate",
                "sine-0.04",
                "--preview",
                "on",
                "--controller",
                controller,
            ])
            .arg("--out")
            .arg(&out)
            .output()
            .expect("runs");
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{controller}: {e}");
        assert!(
            e.contains("--preview on") && e.contains(says),
            "{controller}: {e}"
        );
    }
    assert_eq!(
        std::fs::read_dir(&out).expect("dir").count(),
        0,
        "nothing written"
    );
}

/// `rig --virtual --scenario sine-0.04 --speed SPEED` with `extra` arguments, its log into `out`.
fn rig_sine(
    out: &std::path::Path,
    speed: &str,
    extra: &[&std::ffi::OsStr],
) -> std::process::Output {
    bin()
        .args([
            "rig",
            "--virtual",
            "--scenario",
            "sine-0.04",
            "--speed",
            speed,
        ])
        .args(extra)
        .arg("--out")
        .arg(out)
        .output()
        .expect("runs")
}

/// The whole stack (drivers, real-time loop, controller) over the emulated
/// devices tracks like the simulation of the same scenario.
#[test]
fn the_virtual_rig_matches_the_simulation() {
    let out = scratch("rig");
    let rig = rig_sine(&out, "20", &["--ideal-sensors".as_ref()]);
    assert!(
        rig.status.success(),
        "{}",
        String::from_utf8_lossy(&rig.stderr)
    );
    let stderr = String::from_utf8_lossy(&rig.stderr).into_owned();
    let rig: serde_json::Value = serde_json::from_slice(&rig.stdout).expect("JSON");
    assert_eq!(rig["ending"], "completed");
    // At 20× the deadline policy is off: said in the JSON, and overruns said on stderr.
    assert_eq!(rig["deadline_policy"], "off");
    let overruns = rig["overruns"].as_u64().expect("count");
    assert_eq!(
        stderr.contains("the deadline policy is off"),
        overruns > 0,
        "{overruns} overruns: {stderr}"
    );
    assert_eq!(rig["ideal_sensors"], true);
    assert_eq!(rig["outputs_confirmed_off"], true);
    assert_eq!(
        rig["emulated_outputs_on"],
        serde_json::json!([false, false])
    );
    assert_eq!(rig["samples"], 2000);
    // The same loop in simulation, with the exact EMT the bench was given.
    let plant = support::ideal_emt_plant(env!("CARGO_BIN_EXE_smartjoint"), &out);
    let sim = bin()
        .args([
            "simulate",
            "sine-0.04",
            "--seed",
            "1",
            "--sensor",
            "emt",
            "--plant-params",
        ])
        .arg(&plant)
        .arg("--out")
        .arg(&out)
        .output()
        .expect("runs");
    let sim: serde_json::Value = serde_json::from_slice(&sim.stdout).expect("JSON");
    let (r, s) = (
        rig["rms_error_rad"].as_f64().expect("number"),
        sim["rms_error_rad"].as_f64().expect("number"),
    );
    println!("virtual rig RMS {r:.4} rad, simulation {s:.4} rad");
    assert!((r - s).abs() <= 0.05 * s, "rig {r} vs simulation {s}");
    let log = std::fs::read_to_string(out.join("rig-sine-0.04.csv")).expect("log written");
    assert_eq!(log.lines().count(), 2001);
    let mut lines = log.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
    };
    let (mode, i_b, i_r) = (col("mode"), col("current_b_a"), col("current_r_a"));
    let (book_b, book_r) = (col("latent_b_c"), col("latent_r_c"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    // The bench loop gives the controller its preview window: it pre-heats
    // ahead of the reversals there as in simulation.
    let preheating = log
        .lines()
        .filter(|l| l.split(',').nth(mode) == Some("preheating-resetting"))
        .count();
    assert!(preheating > 0, "no pre-heating on the virtual bench");
    // The latent heat booked for the cap: logged, booked while SMA_B bends
    // the joint, and nothing for a wire switched off in that sample.
    assert!(
        rows.iter().any(|r| r[i_b] > 0.0 && r[book_b] > 0.5),
        "nothing booked while SMA_B bent the joint"
    );
    for r in &rows {
        for (i, book) in [(i_b, book_b), (i_r, book_r)] {
            assert!(r[book] >= 0.0, "a negative book: {r:?}");
            if r[i] == 0.0 {
                assert_eq!(r[book], 0.0, "a book open on a wire switched off: {r:?}");
            }
        }
    }
}

#[test]
fn robustness_shards_merge_from_the_command_line() {
    let out = scratch("robust");
    for shard in ["1/2", "2/2"] {
        let o = bin()
            .args([
                "robustness",
                "--runs",
                "2",
                "--spread",
                "0.1",
                "--scenario",
                "obstacle",
                "--threads",
                "1",
                "--shard",
                shard,
                "--out",
            ])
            .arg(&out)
            .output()
            .expect("runs");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let o = bin()
        .args(["robustness", "merge"])
        .arg(out.join("robustness-shard-1-of-2.json"))
        .arg(out.join("robustness-shard-2-of-2.json"))
        .arg("--out")
        .arg(&out)
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(v["draws"], 2);
    assert_eq!(v["stats"]["dismc"]["runs"], 2);
    assert!(out.join("robustness.svg").exists());
}

/// `robustness --oracle`: the study says it is an oracle reference, on
/// stderr, in its JSON on stdout and in its file.
#[test]
fn an_oracle_study_is_labelled_as_one() {
    let out = scratch("oracle");
    let o = one_draw(
        &out,
        &["--oracle".as_ref(), "convection,temperatures".as_ref()],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("oracle reference, not a robustness result"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(
        v["oracle"],
        serde_json::json!(["convection", "temperatures"])
    );
    let file: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("robustness.json")).expect("written"),
    )
    .expect("JSON");
    assert_eq!(file["oracle"], v["oracle"]);
}

/// `simulate --plant-params` changes the plant only: the printed entry names
/// the wire the controller was built from, the nominal one.
#[test]
fn the_controller_keeps_its_nominal_model_when_the_plant_file_changes() {
    let out = scratch("model");
    let plant = String::from_utf8(
        bin()
            .args(["params", "plant"])
            .output()
            .expect("runs")
            .stdout,
    )
    .expect("utf-8");
    let file = out.join("plant.toml");
    let edited: Vec<String> = plant
        .lines()
        .map(|l| {
            if l.starts_with("convection_w_m2_c =") {
                "convection_w_m2_c = 300.0".to_string()
            } else {
                l.to_string()
            }
        })
        .collect();
    std::fs::write(&file, edited.join("\n")).expect("write");
    let o = bin()
        .args(["simulate", "obstacle", "--plant-params"])
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let entry: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(entry["controller_model"]["convection_w_m2_c"], 250.0);
    assert_eq!(entry["controller_model"]["resistance_ohm"], 0.9);
    // Naming a model file for the controller is the one way to change it.
    let o = bin()
        .args(["simulate", "obstacle", "--controller-model"])
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .output()
        .expect("runs");
    let entry: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(entry["controller_model"]["convection_w_m2_c"], 300.0);
}

/// A Slurm job array or a Kubernetes Indexed Job names the shard when
/// `--shard` is absent; either way the merged study equals the one-machine study.
#[test]
fn job_arrays_name_the_shard_and_merge_to_the_one_machine_study() {
    let out = scratch("arrays");
    let study = |dir: &str, env: &[(&str, &str)], extra: &[&str]| {
        let mut cmd = bin();
        cmd.args([
            "robustness",
            "--runs",
            "3",
            "--spread",
            "0.1",
            "--scenario",
            "obstacle",
        ])
        .args(["--threads", "1"])
        .args(extra)
        .arg("--out")
        .arg(out.join(dir));
        for v in [
            "SLURM_ARRAY_TASK_ID",
            "SLURM_ARRAY_TASK_MIN",
            "SLURM_ARRAY_TASK_MAX",
            "SLURM_ARRAY_TASK_COUNT",
            "JOB_COMPLETION_INDEX",
        ] {
            cmd.env_remove(v);
        }
        cmd.envs(env.iter().copied());
        let o = cmd.output().expect("runs");
        assert!(
            o.status.success(),
            "{env:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    };
    study("one", &[], &[]);
    // Slurm: `--array=1-3` (ids 1..3), counted from _MIN to _MAX.
    for id in ["1", "2", "3"] {
        study(
            "slurm",
            &[
                ("SLURM_ARRAY_TASK_ID", id),
                ("SLURM_ARRAY_TASK_MIN", "1"),
                ("SLURM_ARRAY_TASK_MAX", "3"),
            ],
            &[],
        );
    }
    // Kubernetes: indices 0..2 of `completions: 3`.
    for index in ["0", "1", "2"] {
        study(
            "k8s",
            &[("JOB_COMPLETION_INDEX", index)],
            &["--shard-count", "3"],
        );
    }
    let read = |p: PathBuf| -> serde_json::Value {
        serde_json::from_str(
            &std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display())),
        )
        .expect("JSON")
    };
    let one = read(out.join("one/robustness.json"));
    for dir in ["slurm", "k8s"] {
        let mut merge = bin();
        merge.args(["robustness", "merge"]);
        for i in 1..=3 {
            merge.arg(
                out.join(dir)
                    .join(format!("robustness-shard-{i}-of-3.json")),
            );
        }
        let o = merge
            .arg("--out")
            .arg(out.join(dir))
            .output()
            .expect("runs");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let merged = read(out.join(dir).join("robustness.json"));
        assert_eq!(
            merged, one,
            "{dir}: the merged study is the one-machine study"
        );
        // To the byte: floats survive the merge's parse and print exactly.
        assert_eq!(
            std::fs::read(out.join(dir).join("robustness.json")).expect("merged"),
            std::fs::read(out.join("one/robustness.json")).expect("one machine"),
            "{dir}: byte-identical"
        );
    }
    // A Kubernetes index without the count, or a non-number, is refused by name.
    let o = bin()
        .args(["robustness", "--runs", "3", "--scenario", "obstacle"])
        .env("JOB_COMPLETION_INDEX", "0")
        .env_remove("SLURM_ARRAY_TASK_ID")
        .output()
        .expect("runs");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--shard-count"));
    let o = bin()
        .args(["robustness", "--runs", "3", "--scenario", "obstacle"])
        .env("SLURM_ARRAY_TASK_ID", "x")
        .output()
        .expect("runs");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("SLURM_ARRAY_TASK_ID=x"));
}

#[test]
fn calibration_json_prints_every_open_loop_figure() {
    let o = bin()
        .args(["calibration", "--json"])
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
    for key in [
        "fig7_onset_c",
        "fig7_90pct_c",
        "fig11_bend_deg_5s",
        "fig11_after_wait_deg",
        "fig11_reset_deg",
        "fig17_hot_reset_deg",
        "fig17_cooled_reset_deg",
        "fig14_active_peak_c",
        "fig14_idle_peak_c",
        "cooling_tau_s",
        "latent_heat_j_kg",
    ] {
        assert!(
            json[key].as_f64().is_some_and(f64::is_finite),
            "{key}: {}",
            json[key]
        );
    }
    // The figures are the rig's, from the same experiments the tests check.
    assert!(json["fig11_reset_deg"].as_f64().expect("number") < 0.5);
    // A plant file changes them: without latent heat the 5 s bend is the same
    // 56.8° but the active wire peaks hotter.
    let dir = scratch("calibration");
    let file = dir.join("plant.toml");
    let text = String::from_utf8(
        bin()
            .args(["params", "plant"])
            .output()
            .expect("runs")
            .stdout,
    )
    .expect("utf-8")
    .replace("latent_heat_j_kg = 24200.0", "latent_heat_j_kg = 0.0");
    std::fs::write(&file, text).expect("written");
    let o = bin()
        .args(["calibration", "--json", "--plant-params"])
        .arg(&file)
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let plain: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(plain["latent_heat_j_kg"], 0.0);
    assert!(
        plain["fig14_active_peak_c"].as_f64().expect("number")
            > json["fig14_active_peak_c"].as_f64().expect("number") + 5.0
    );
    // A missing file is a usage error (exit 2), not a panic.
    let o = bin()
        .args(["calibration", "--plant-params", "/nonexistent/plant.toml"])
        .output()
        .expect("runs");
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn calibrate_axis_on_a_tilted_virtual_bench_and_run_with_the_file() {
    let dir = scratch("axis");
    let axis = dir.join("axis.toml");
    let o = bin()
        .args([
            "calibrate-axis",
            "--virtual",
            "--mount-deg",
            "30,-20,50",
            "--out",
        ])
        .arg(&axis)
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let fit: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert!(
        fit["fit_error_deg"].as_f64().expect("number") < 0.01,
        "{fit}"
    );
    assert_eq!(fit["outputs_confirmed_off"], true);
    // By default the emulated coils are as noisy as the simulated EMT: frames
    // are lost (skipped by the sweep), and the straight joint is still found
    // to a fraction of the encoder's 0.6°.
    assert_eq!(fit["ideal_sensors"], false);
    assert!(fit["samples"].as_u64().expect("count") < 201, "{fit}");
    assert!(
        fit["zero_rad"].as_f64().expect("number").abs() < 0.3f64.to_radians(),
        "{fit}"
    );
    let rig = |axis_file: &std::path::Path| {
        let o = rig_sine(
            &dir,
            "50",
            &[
                "--mount-deg".as_ref(),
                "30,-20,50".as_ref(),
                "--axis".as_ref(),
                axis_file.as_os_str(),
            ],
        );
        // A refused run prints nothing on stdout.
        let v = serde_json::from_slice(&o.stdout).unwrap_or(serde_json::Value::Null);
        (o.status.code(), v)
    };
    let (code, fitted) = rig(&axis);
    assert_eq!(code, Some(0), "{fitted}");
    let rms = fitted["rms_error_rad"].as_f64().expect("number");
    assert!(rms < 0.05, "with the fitted axis: {rms} rad");
    // The tracker's x axis (what `run` assumed before calibration) on the
    // tilted bench measures something else, and the loop does not track.
    let wrong = dir.join("x.toml");
    std::fs::write(
        &wrong,
        "joint_axis = [1.0, 0.0, 0.0]\nzero_rad = 0.0\nplane_rms_deg = 0.0\nmax_bend_deg = 40.0\nbase_motion_deg = 0.0\nsamples = 100\n",
    )
    .expect("written");
    let (_, x) = rig(&wrong);
    let x_rms = x["rms_error_rad"].as_f64().unwrap_or(f64::INFINITY);
    assert!(x_rms > 2.0 * rms, "x axis: {x_rms} rad vs fitted {rms} rad");
    // Bad files and arguments are usage errors (exit 2), before any current.
    std::fs::write(&wrong, "joint_axis = [2.0, 0.0, 0.0]\nzero_rad = 0.0\nplane_rms_deg = 0.0\nmax_bend_deg = 40.0\nbase_motion_deg = 0.0\nsamples = 100\n").expect("written");
    assert_eq!(rig(&wrong).0, Some(2));
    for bad in [
        ["--mount-deg", "30,20"],
        ["--mount-deg", "400,0,0"],
        ["--current-a", "3"],
    ] {
        let o = bin()
            .args(["calibrate-axis", "--virtual"])
            .args(bad)
            .arg("--out")
            .arg(dir.join("never.toml"))
            .output()
            .expect("runs");
        assert_eq!(
            o.status.code(),
            Some(2),
            "{bad:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(!dir.join("never.toml").exists());
    }
}

/// A one-draw robustness study of the obstacle scenario on one thread into
/// `out`, with `extra` arguments.
fn one_draw(out: &std::path::Path, extra: &[&std::ffi::OsStr]) -> std::process::Output {
    bin()
        .args([
            "robustness",
            "--runs",
            "1",
            "--scenario",
            "obstacle",
            "--threads",
            "1",
        ])
        .args(extra)
        .arg("--out")
        .arg(out)
        .output()
        .expect("runs")
}

/// `robustness --controller-params` runs every draw from the file (recorded
/// in robustness.json); a file with a bad field is refused before any draw,
/// naming the field.
#[test]
fn robustness_takes_a_controller_parameter_file() {
    let out = scratch("robust-params");
    let params = bin().args(["params", "controller"]).output().expect("runs");
    assert!(params.status.success());
    let text = String::from_utf8(params.stdout).expect("UTF-8");
    let good = out.join("bounded.toml");
    std::fs::write(
        &good,
        format!("{text}\n[thermal_uncertainty]\nrelative = 0.2\nambient_margin_c = 2.0\n"),
    )
    .expect("write");
    let robustness = |file: &std::path::Path| {
        one_draw(&out, &["--controller-params".as_ref(), file.as_os_str()])
    };
    let o = robustness(&good);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let study: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("robustness.json")).expect("written"))
            .expect("JSON");
    assert_eq!(
        study["controller_params"]["thermal_uncertainty"]["relative"],
        0.2
    );
    assert!(
        study["stats"][0][1]["worst_temperature_c"].is_number(),
        "{study}"
    );
    let bad = out.join("bad.toml");
    std::fs::write(
        &bad,
        format!("{text}\n[thermal_uncertainty]\nrelative = 1.5\nambient_margin_c = 2.0\n"),
    )
    .expect("write");
    let o = robustness(&bad);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("thermal_uncertainty.relative"), "{err}");
}

/// `robustness --internal-step-s` runs every draw at that step (recorded in
/// robustness.json and on stdout); a step outside 1e-4 to 0.01 s or not a
/// number is refused before any draw, naming the field.
#[test]
fn robustness_takes_a_screening_step_and_refuses_an_absurd_one() {
    let out = scratch("robust-step");
    let robustness = |step: &str| one_draw(&out, &[format!("--internal-step-s={step}").as_ref()]);
    let o = robustness("0.005");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let printed: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON on stdout");
    assert_eq!(printed["internal_step_s"], 0.005);
    let study: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("robustness.json")).expect("written"))
            .expect("JSON");
    assert_eq!(study["internal_step_s"], 0.005);
    for bad in ["0.02", "0", "-0.001", "nan", "inf"] {
        std::fs::remove_file(out.join("robustness.json")).ok();
        let o = robustness(bad);
        assert_eq!(o.status.code(), Some(2), "{bad}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("internal_step_s"), "{bad}: {err}");
        assert!(
            !out.join("robustness.json").exists(),
            "{bad}: nothing written"
        );
    }
}

/// By default the virtual rig's tracker is as noisy as the simulated EMT
/// (0.3° per coil, 1 % of each coil's frames lost): the bench loop sees the
/// lost frames as missing samples (≈ 2 % with two coils, none with
/// `--ideal-sensors`) and tracks as the simulation with the same sensor does
/// over its seeds.
#[test]
fn the_virtual_rigs_tracker_is_as_noisy_as_the_simulated_emt() {
    let out = scratch("rig-noisy");
    let rig = |extra: &[&str]| {
        let extra: Vec<&std::ffi::OsStr> = extra.iter().map(|a| a.as_ref()).collect();
        let o = rig_sine(&out, "50", &extra);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let json: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
        let log = std::fs::read_to_string(out.join("rig-sine-0.04.csv")).expect("log written");
        let missing = log
            .lines()
            .filter(|l| l.split(',').nth(11) == Some("missing-sample"))
            .count();
        (json, missing)
    };
    let (noisy, missing) = rig(&["--seed", "1"]);
    assert_eq!(noisy["ending"], "completed");
    assert_eq!(noisy["ideal_sensors"], false);
    assert_eq!(noisy["samples"], 2000);
    assert!(
        (10..=100).contains(&missing),
        "{missing} of 2000 samples missing"
    );
    let (ideal, none) = rig(&["--ideal-sensors"]);
    assert_eq!(none, 0);
    let sims: Vec<f64> = (1..=3)
        .map(|seed| {
            let o = bin()
                .args(["simulate", "sine-0.04", "--sensor", "emt", "--seed"])
                .arg(seed.to_string())
                .arg("--out")
                .arg(&out)
                .output()
                .expect("runs");
            let sim: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
            sim["rms_error_rad"].as_f64().expect("number")
        })
        .collect();
    let r = noisy["rms_error_rad"].as_f64().expect("number");
    let exact = ideal["rms_error_rad"].as_f64().expect("number");
    let (lo, hi) = sims
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &s| (a.min(s), b.max(s)));
    println!("virtual rig RMS {r:.4} rad (exact tracker {exact:.4}), simulation {sims:?}");
    assert!(
        r >= 0.8 * lo && r <= 1.2 * hi,
        "rig {r} vs simulations {sims:?}"
    );
    assert!(r > exact, "the noise costs tracking: {r} vs {exact}");
}

/// A file `tune` wrote, as JSON.
fn tune_json(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("written")).expect("JSON")
}

/// `smartjoint tune`: a small search writes the tuned controller file, the
/// result, the objective plot and the report; the file reproduces the
/// training figure through `simulate`; a PID file is not run under the
/// DISMC's label.
#[test]
fn tune_writes_a_file_that_reproduces_its_training_figure() {
    let out = scratch("small");
    let o = bin()
        .args([
            "tune",
            "--controller",
            "pid-preview",
            "--evaluations",
            "8",
            "--training",
            "sine-0.08",
            "--held-out",
            "sine-0.06",
            "--out",
        ])
        .arg(&out)
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let printed: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON on stdout");
    assert_eq!(printed["controller"], "pid-preview");
    let result = tune_json(&out.join("tune-pid-preview.json"));
    let training = result["training"][0]["rms_error_rad"]
        .as_f64()
        .expect("rms");
    assert!(result["objective"].as_f64() <= result["shipped_objective"].as_f64());
    assert_eq!(result["held_out"][0]["scenario"], "sine-0.06");
    let svg = std::fs::read_to_string(out.join("tune-pid-preview.svg")).expect("plot");
    assert!(svg.contains("<svg") && svg.contains("best so far"));
    let md = std::fs::read_to_string(out.join("tune-pid-preview.md")).expect("report");
    assert!(md.contains("| `kp_a2_per_rad` |") && md.contains("Held out"));
    // The tuned file, run by `simulate`, gives the training figure the search measured.
    let file = out.join("controller-pid-preview-tuned.toml");
    let o = bin()
        .args([
            "simulate",
            "sine-0.08",
            "--controller",
            "pid-preview",
            "--controller-params",
        ])
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let sim: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(sim["controller"], "pid-preview");
    let rms = sim["rms_error_rad"].as_f64().expect("rms");
    assert!((rms - training).abs() < 1e-12, "{rms} vs {training}");
    // Run as the DISMC, the PID file is refused (it would carry the DISMC's label).
    for command in [
        &["simulate", "sine-0.08", "--controller-params"][..],
        &["robustness", "--runs", "2", "--controller-params"][..],
    ] {
        let o = bin()
            .args(command)
            .arg(&file)
            .arg("--out")
            .arg(&out)
            .output()
            .expect("runs");
        assert_eq!(o.status.code(), Some(2), "{command:?}");
        assert!(String::from_utf8_lossy(&o.stderr).contains("law is the PID"));
    }
}

/// `tune`: Ctrl-C ends a long search with the best so far written (exit 130).
#[test]
fn tune_ends_on_ctrl_c_with_the_best_so_far_written() {
    let out = scratch("stopped");
    let mut child = bin()
        .args([
            "tune",
            "--evaluations",
            "100000",
            "--training",
            "sine-0.08",
            "--out",
        ])
        .arg(&out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starts");
    // Let it run a few generations.
    std::thread::sleep(Duration::from_secs(3));
    // SAFETY: signalling our own child.
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let started = Instant::now();
    let o = loop {
        if let Some(_status) = child.try_wait().expect("waits") {
            break child.wait_with_output().expect("output");
        }
        assert!(started.elapsed() < Duration::from_secs(60), "still running");
        std::thread::sleep(Duration::from_millis(50));
    };
    assert_eq!(
        o.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("best so far is written"));
    let result = tune_json(&out.join("tune-pid-preview.json"));
    assert_eq!(result["stopped"], true);
    let n = result["evaluations"].as_u64().expect("count");
    assert!(n > 0 && n < 100_000, "{n}");
    assert!(out.join("controller-pid-preview-tuned.toml").exists());
}

/// `emulate`'s own options go before or after the device's name
/// (`emulate aurora --log` used to be refused): either way the emulator
/// starts and prints its pty.
#[test]
fn emulate_takes_its_options_after_the_device_too() {
    use std::io::{BufRead, BufReader};
    for args in [
        &["emulate", "--log", "psu"][..],
        &["emulate", "psu", "--log", "--reply-delay-ms", "1"][..],
        &["emulate", "aurora", "--sensors", "3", "--log"][..],
    ] {
        let mut child = bin()
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("starts");
        let mut line = String::new();
        let stdout = child.stdout.take().expect("piped");
        BufReader::new(stdout).read_line(&mut line).expect("a line");
        let _ = child.kill();
        let _ = child.wait();
        assert!(line.starts_with("/dev/"), "{args:?}: {line:?}");
    }
}

/// `thesis` says how many runs it wrote (the entries of summary.json) and how
/// many more it ran for the ablation, and report.md carries the held-out table.
#[test]
fn thesis_counts_what_it_ran() {
    let out = scratch("thesis");
    let o = bin()
        .args(["thesis", "--out"])
        .arg(&out)
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let last = stdout.lines().last().unwrap_or_default();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary"))
            .expect("JSON");
    let runs = summary["scenarios"].as_array().map_or(0, Vec::len);
    assert!(runs >= 120, "{runs}");
    assert!(
        last.starts_with(&format!("wrote {runs} runs to "))
            && last.contains("more for the ablation"),
        "{last}"
    );
    let report = std::fs::read_to_string(out.join("report.md")).expect("report");
    assert!(report.contains("## Held-out references") && report.contains("| held-levels |"));
}
