//! `smartjoint commission --virtual`: the experiment through the CPX200 and
//! Aurora drivers on the emulated bench, the file it writes read back by
//! `simulate --controller-model`, and the wrong setups it refuses.

use std::path::PathBuf;
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_smartjoint"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "smartjoint-commission-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

/// A wire cooled 50 % more than Table 1 says (a fan): commissioning finds
/// its h within its interval, and the controller on the written model tracks
/// sine-0.04 at least 3× better than on the nominal model, whose estimate runs
/// hot and stops the wire short (measured: 0.0094 against 0.1127 rad).
#[test]
fn commissioning_writes_a_model_that_simulate_runs_on() {
    let dir = scratch("ok");
    let plant = dir.join("plant.toml");
    let o = bin().args(["params", "plant"]).output().expect("runs");
    let text = String::from_utf8_lossy(&o.stdout)
        .replace("convection_w_m2_c = 250.0", "convection_w_m2_c = 375.0");
    assert!(text.contains("convection_w_m2_c = 375.0"), "{text}");
    std::fs::write(&plant, text).expect("written");
    let model = dir.join("wire.toml");
    let o = bin()
        .args(["commission", "--virtual", "--plant-params"])
        .arg(&plant)
        .arg("--out")
        .arg(&model)
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", stderr(&o));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(r["outputs_confirmed_off"], true);
    let h = &r["fit"]["convection_w_m2_c"];
    let (low, high) = (
        h["low"].as_f64().expect("low"),
        h["high"].as_f64().expect("high"),
    );
    assert!(low <= 375.0 && 375.0 <= high, "{h}");
    assert!(r["experiment_s"].as_f64().expect("time") <= 180.0);
    println!("h = {h}");
    let simulate = |model: Option<&PathBuf>| {
        let mut c = bin();
        c.args(["simulate", "sine-0.04", "--plant-params"])
            .arg(&plant);
        if let Some(m) = model {
            c.arg("--controller-model").arg(m);
        }
        let o = c.arg("--out").arg(dir.join("sim")).output().expect("runs");
        assert!(o.status.success(), "{}", stderr(&o));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).expect("JSON")
    };
    let commissioned = simulate(Some(&model));
    let used = commissioned["controller_model"]["convection_w_m2_c"]
        .as_f64()
        .expect("h");
    assert!((low..=high).contains(&used), "{commissioned}");
    let rms = |v: &serde_json::Value| v["rms_error_rad"].as_f64().expect("rms");
    let nominal = simulate(None);
    println!(
        "sine-0.04 on h × 1.5: {} commissioned, {} nominal",
        rms(&commissioned),
        rms(&nominal)
    );
    assert!(rms(&commissioned) * 3.0 < rms(&nominal));
}

/// Swapped wires, a flipped axis and an axis orthogonal to the bend are
/// refused (exit 3), with the outputs confirmed off and no model written.
#[test]
fn a_wrong_setup_is_refused_with_outputs_off() {
    let dir = scratch("wrong");
    let axis = |name: &str, v: &str| {
        let p = dir.join(name);
        std::fs::write(
            &p,
            format!("joint_axis = {v}\nzero_rad = 0.0\nplane_rms_deg = 0.0\nmax_bend_deg = 40.0\nbase_motion_deg = 0.0\nsamples = 100\n"),
        )
        .expect("axis");
        p.to_string_lossy().into_owned()
    };
    let flipped = axis("flipped.toml", "[-1.0, 0.0, 0.0]");
    let orthogonal = axis("orthogonal.toml", "[0.0, 1.0, 0.0]");
    for (extra, says) in [
        (vec!["--swap-wires"], "wires are swapped"),
        (vec!["--axis", flipped.as_str()], "axis is flipped"),
        (
            vec!["--axis", orthogonal.as_str()],
            "orthogonal to the bend",
        ),
    ] {
        let out = dir.join("model.toml");
        let o = bin()
            .args(["commission", "--virtual"])
            .args(&extra)
            .arg("--out")
            .arg(&out)
            .output()
            .expect("runs");
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(3), "{extra:?}: {e}");
        assert!(e.contains(says) && e.contains("refused"), "{extra:?}: {e}");
        assert!(!out.exists(), "{extra:?}: a model was written");
    }
}

/// `robustness --commission`: each draw commissioned on its own plant; the
/// study says so, and every draw either ran or names the refusal.
#[test]
fn robustness_commissions_each_draw() {
    let dir = scratch("robustness");
    let o = bin()
        .args([
            "robustness",
            "--runs",
            "3",
            "--commission",
            "--threads",
            "1",
            "--out",
        ])
        .arg(&dir)
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", stderr(&o));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(r["commissioned"], true);
    let study: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("robustness.json")).expect("file"))
            .expect("JSON");
    for d in study["draws"].as_array().expect("draws") {
        let ran = d["rms_error_rad"].is_number();
        let refused = d["faults"]
            .as_array()
            .expect("faults")
            .iter()
            .any(|f| f.as_str().is_some_and(|f| f.starts_with("commission: ")));
        assert!(ran || refused, "{d}");
    }
    // --oracle and --commission are two different references.
    let o = bin()
        .args([
            "robustness",
            "--runs",
            "1",
            "--commission",
            "--oracle",
            "all",
            "--out",
        ])
        .arg(&dir)
        .output()
        .expect("runs");
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}
