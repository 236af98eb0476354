//! Parameter files: the shipped ones load as the presets; bad ones give
//! errors that name the field and the line.

use smartjoint_core::ControllerParams;
use smartjoint_experiments::config::{controller_toml, parse_controller, parse_plant, plant_toml};
use smartjoint_model::PlantParams;

const PLANT: &str = include_str!("../../params/plant-thesis.toml");
const CONTROLLER: &str = include_str!("../../params/controller-dismc.toml");

#[test]
fn shipped_files_are_the_presets() {
    let plant = parse_plant("plant-thesis.toml", PLANT).expect("valid");
    assert_eq!(plant, PlantParams::thesis_joint());
    let wire = plant.wire;
    assert_eq!(
        parse_controller("controller-dismc.toml", CONTROLLER, &wire).expect("valid"),
        ControllerParams::for_wire(&wire)
    );
    // And what `smartjoint params` prints round-trips.
    assert_eq!(parse_plant("x", &plant_toml(&plant)).expect("valid"), plant);
    let pid = ControllerParams::for_wire(&wire).pid(smartjoint_core::PidGains::baseline());
    assert_eq!(
        parse_controller("x", &controller_toml(&pid), &wire).expect("valid"),
        pid
    );
}

/// A plant file written before the readback and the encoder's count noise
/// were modelled still loads: it gets the CPX200's readback and the exact
/// encoder (what `SensorParams::thesis` has).
#[test]
fn a_plant_file_without_the_readback_fields_gets_the_cpx200s() {
    let mut old = PLANT.to_string();
    for key in [
        "encoder_noise_probability",
        "readback_voltage_resolution_v",
        "readback_current_resolution_a",
        "readback_noise_counts",
    ] {
        assert!(
            old.contains(&format!("{key} =")),
            "{key} is in the shipped file"
        );
        old = without_lines(&old, key);
    }
    let plant = parse_plant("old.toml", &old).expect("valid");
    assert_eq!(plant.sensors, PlantParams::thesis_joint().sensors);
    assert_eq!(plant.sensors.readback_voltage_resolution_v, 0.01);
    assert_eq!(plant.sensors.readback_current_resolution_a, 0.001);
    assert_eq!(plant.sensors.encoder_noise_probability, 0.0);
    // A bad value is named with its line.
    let bad = edit(PLANT, "readback_noise_counts", "-1.0");
    let e = parse_plant("bad.toml", &bad).expect_err("negative noise");
    assert_eq!(e.line, Some(line_of(PLANT, "readback_noise_counts")), "{e}");
    assert!(e.message.contains("readback_noise_counts"), "{e}");
}

fn edit(text: &str, key: &str, value: &str) -> String {
    text.lines()
        .map(|l| {
            if l.trim_start().starts_with(&format!("{key} =")) {
                format!("{key} = {value}")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// `text` without its lines that start with `prefix`.
fn without_lines(text: &str, prefix: &str) -> String {
    text.lines()
        .filter(|l| !l.starts_with(prefix))
        .collect::<Vec<_>>()
        .join("\n")
}

fn line_of(text: &str, key: &str) -> usize {
    text.lines()
        .position(|l| l.trim_start().starts_with(&format!("{key} =")))
        .expect("key present")
        + 1
}

#[test]
fn bad_plant_files_name_the_field_and_line() {
    // Negative mass.
    let e = parse_plant("p.toml", &edit(PLANT, "mass_kg", "-1.0")).unwrap_err();
    assert_eq!(e.line, Some(line_of(PLANT, "mass_kg")));
    assert!(e.message.contains("mass_kg"), "{e}");
    assert!(
        e.to_string()
            .starts_with(&format!("p.toml:{}:", line_of(PLANT, "mass_kg"))),
        "{e}"
    );
    // A_f below A_s.
    let e = parse_plant("p.toml", &edit(PLANT, "austenite_finish_c", "30.0")).unwrap_err();
    assert!(e.message.contains("austenite_finish_c"), "{e}");
    assert_eq!(e.line, Some(line_of(PLANT, "austenite_finish_c")));
    // NaN.
    let e = parse_plant("p.toml", &edit(PLANT, "convection_w_m2_c", "nan")).unwrap_err();
    assert!(e.message.contains("convection_w_m2_c"), "{e}");
    // A missing field.
    let without = without_lines(PLANT, "resistance_ohm");
    let e = parse_plant("p.toml", &without).unwrap_err();
    assert!(e.message.contains("missing field `resistance_ohm`"), "{e}");
    assert!(e.line.is_some());
    // A typo.
    let e = parse_plant("p.toml", &PLANT.replace("ambient_c", "ambiant_c")).unwrap_err();
    assert!(e.message.contains("ambiant_c"), "{e}");
    // Not TOML at all.
    assert!(parse_plant("p.toml", "this is [not toml").is_err());
}

#[test]
fn bad_controller_files_name_the_field_and_line() {
    let wire = PlantParams::thesis_joint().wire;
    let e =
        parse_controller("c.toml", &edit(CONTROLLER, "integral_gain", "2.5"), &wire).unwrap_err();
    assert!(e.message.contains("integral_gain"), "{e}");
    assert_eq!(e.line, Some(line_of(CONTROLLER, "integral_gain")));
    let e = parse_controller("c.toml", &edit(CONTROLLER, "law", "\"fuzzy\""), &wire).unwrap_err();
    assert!(e.message.contains("law"), "{e}");
    assert_eq!(e.line, Some(line_of(CONTROLLER, "law")));
    // The PID law's gains are a table of the law.
    let pid = smartjoint_experiments::config::controller_toml(
        &smartjoint_core::ControllerParams::for_wire(&wire)
            .pid(smartjoint_core::PidGains::baseline()),
    );
    assert!(pid.contains("[law.pid]"), "{pid}");
    parse_controller("c.toml", &pid, &wire).expect("the PID file reads back");
    let e = parse_controller("c.toml", &edit(&pid, "kp_a2_per_rad", "-3.0"), &wire).unwrap_err();
    assert!(e.message.contains("kp_a2_per_rad"), "{e}");
    assert_eq!(e.line, Some(line_of(&pid, "kp_a2_per_rad")));
    // A limit is a number or "off", and never missing.
    let off = edit(CONTROLLER, "max_temperature_c", "\"off\"");
    let p = parse_controller("c.toml", &off, &wire).expect("off is allowed");
    assert_eq!(p.max_temperature_c, None);
    let e = parse_controller(
        "c.toml",
        &edit(CONTROLLER, "max_temperature_c", "\"of\""),
        &wire,
    )
    .unwrap_err();
    assert!(
        e.message.contains("max_temperature_c") && e.message.contains("\"off\""),
        "{e}"
    );
    let without = without_lines(CONTROLLER, "max_temperature_c");
    let e = parse_controller("c.toml", &without, &wire).unwrap_err();
    assert!(
        e.message.contains("missing field `max_temperature_c`"),
        "{e}"
    );
}

#[test]
fn an_error_at_a_key_names_that_keys_line_and_no_other_key() {
    let wire = PlantParams::thesis_joint().wire;
    // A typo appended after the file's last (commented) lines: its own line,
    // not the comment above it (the span starts the line).
    let typo = format!("{CONTROLLER}\nintegral_gian = 0.3\n");
    let e = parse_controller("c.toml", &typo, &wire).unwrap_err();
    assert_eq!(e.line, Some(typo.lines().count()), "{e}");
    assert!(
        e.message.starts_with("unknown field `integral_gian`"),
        "{e}"
    );
    // A key written twice: the second one's line, and the key.
    let twice = CONTROLLER.replacen(
        "integral_gain = 0.1",
        "integral_gain = 0.1\nintegral_gain = 0.2",
        1,
    );
    let e = parse_controller("c.toml", &twice, &wire).unwrap_err();
    assert_eq!(
        e.line,
        Some(line_of(CONTROLLER, "integral_gain") + 1),
        "{e}"
    );
    assert!(
        e.message.starts_with("`integral_gain`: duplicate key"),
        "{e}"
    );
    // A missing field is not blamed on the key of the line it points at.
    let without = without_lines(CONTROLLER, "integral_gain");
    let e = parse_controller("c.toml", &without, &wire).unwrap_err();
    assert_eq!(e.message, "missing field `integral_gain`", "{e}");
}

/// `thesis` owns its output directory: the files its last run listed go,
/// summary.json first; files of other commands stay; the manifest and the
/// completion file come last.
#[test]
fn an_owned_directory_removes_its_stale_files_and_marks_completion_last() {
    use smartjoint_experiments::files::{write_atomic, OwnedDir, COMPLETION_FILE, MANIFEST};
    let dir = std::env::temp_dir().join(format!("smartjoint-owned-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    // A complete older run, plus another command's file.
    for f in [
        "old-scenario-dismc.csv",
        "report.md",
        COMPLETION_FILE,
        "rig-sine-0.04.csv",
    ] {
        std::fs::write(dir.join(f), "old").expect("write");
    }
    std::fs::write(
        dir.join(MANIFEST),
        "old-scenario-dismc.csv\nreport.md\nsummary.json\n../outside\n",
    )
    .expect("manifest");
    std::fs::write(dir.parent().expect("parent").join("outside"), "keep").ok();
    let mut owned = OwnedDir::take(&dir, &["new-dismc.csv", "report.md"]).expect("taken");
    assert!(
        !dir.join("old-scenario-dismc.csv").exists(),
        "stale file removed"
    );
    assert!(
        !dir.join(COMPLETION_FILE).exists(),
        "no summary while running"
    );
    assert!(
        dir.join("rig-sine-0.04.csv").exists(),
        "another command's file stays"
    );
    owned.write("new-dismc.csv", b"new").expect("write");
    // Interrupted here, the directory has no summary.json: it does not look complete.
    assert!(!dir.join(COMPLETION_FILE).exists());
    owned.finish(b"{}").expect("finish");
    assert_eq!(
        std::fs::read_to_string(dir.join(COMPLETION_FILE)).expect("summary"),
        "{}"
    );
    let manifest = std::fs::read_to_string(dir.join(MANIFEST)).expect("manifest");
    assert_eq!(manifest, "new-dismc.csv\nsummary.json\n");
    // A name in the manifest cannot reach outside the directory.
    assert!(dir.parent().expect("parent").join("outside").exists());
    // Atomic writes leave no temporary file and refuse a directory in the way.
    assert!(std::fs::read_dir(&dir).expect("list").all(|e| !e
        .expect("entry")
        .file_name()
        .to_string_lossy()
        .ends_with(".tmp")));
    std::fs::create_dir_all(dir.join("blocked")).expect("dir");
    let err = write_atomic(&dir.join("blocked"), b"x").unwrap_err();
    assert!(err.to_string().contains("blocked"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Shards of one study write into one directory at the same time: checking the
/// directory must not trip over another writer's check.
#[test]
fn concurrent_writers_can_prepare_one_directory() {
    let dir = std::env::temp_dir().join(format!("smartjoint-shared-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let workers: Vec<_> = (0..8)
        .map(|_| {
            let dir = dir.clone();
            std::thread::spawn(move || {
                for _ in 0..200 {
                    smartjoint_experiments::files::prepare_dir(&dir, &["a.json"])
                        .expect("prepared");
                }
            })
        })
        .collect();
    for w in workers {
        w.join().expect("no writer failed");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The shipped file's commented `[thermal_uncertainty]` table, uncommented,
/// switches the bound on with the values it shows; a bound round-trips.
#[test]
fn the_thermal_uncertainty_hint_switches_the_bound_on() {
    let wire = PlantParams::thesis_joint().wire;
    let start = CONTROLLER
        .find("# [thermal_uncertainty]")
        .expect("the hint is in the shipped file");
    let uncommented = format!(
        "{}{}",
        &CONTROLLER[..start],
        CONTROLLER[start..].replace("# ", "")
    );
    let on = parse_controller("x", &uncommented, &wire).expect("valid");
    assert_eq!(
        on.thermal_uncertainty,
        Some(smartjoint_core::ThermalUncertainty {
            relative: 0.1,
            ambient_margin_c: 2.0
        })
    );
    assert_eq!(
        parse_controller("x", &controller_toml(&on), &wire).expect("valid"),
        on
    );
}

/// A controller file written before `dob_weight` and `feed_forward_s` existed
/// runs the law it was written for (the thesis' full observer compensation,
/// no feed-forward); both parse from a file, and a bad value names its line.
#[test]
fn a_controller_file_without_the_newer_fields_gets_the_law_it_was_written_for() {
    let wire = parse_plant("plant-thesis.toml", PLANT).expect("valid").wire;
    let old: String = CONTROLLER
        .lines()
        .filter(|l| {
            !l.starts_with("dob_weight")
                && !l.starts_with("feed_forward_s")
                && !l.starts_with("resetting_wire")
        })
        .collect::<Vec<_>>()
        .join("\n");
    let p = parse_controller("old.toml", &old, &wire).expect("valid");
    assert_eq!((p.dob_weight, p.feed_forward_s), (1.0, None));
    assert!(
        p.resetting_wire,
        "a file from before the field drove an SMA_R"
    );
    let single = edit(CONTROLLER, "resetting_wire", "false");
    let p = parse_controller("c.toml", &single, &wire).expect("valid");
    assert!(!p.resetting_wire);
    let on = edit(CONTROLLER, "feed_forward_s", "1.5");
    let p = parse_controller("c.toml", &on, &wire).expect("valid");
    assert_eq!((p.dob_weight, p.feed_forward_s), (0.85, Some(1.5)));
    let e = parse_controller("c.toml", &edit(CONTROLLER, "dob_weight", "1.2"), &wire).unwrap_err();
    assert!(e.message.contains("dob_weight"), "{e}");
    assert_eq!(e.line, Some(line_of(CONTROLLER, "dob_weight")));
}
