//! Shared by the tests that compare the virtual bench with the simulation.

use std::path::{Path, PathBuf};
use std::process::Command;

/// Writes `dir/plant-ideal-emt.toml`: the preset plant with the sensor the
/// virtual bench emulates (the emulated Aurora has no orientation noise and
/// loses no frame), so `simulate --sensor emt --plant-params` runs the same
/// loop as `rig --virtual`.
pub fn ideal_emt_plant(bin: &str, dir: &Path) -> PathBuf {
    let out = Command::new(bin)
        .args(["params", "plant"])
        .output()
        .expect("runs");
    assert!(out.status.success());
    let text: String = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| {
            if l.starts_with("emt_orientation_noise_rad =") {
                "emt_orientation_noise_rad = 0.0".to_string()
            } else if l.starts_with("emt_missing_probability =") {
                "emt_missing_probability = 0.0".to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert!(
        text.contains("emt_orientation_noise_rad = 0.0")
            && text.contains("emt_missing_probability = 0.0")
    );
    let path = dir.join("plant-ideal-emt.toml");
    std::fs::write(&path, text).expect("written");
    path
}
