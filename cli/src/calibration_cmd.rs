//! `smartjoint calibration [--json] [--plant-params FILE]`: the open-loop
//! figures the rig's preset is fitted to (thesis Fig. 7, 11, 14, 17), rerun.

use crate::error::CliError;
use crate::output::say;
use smartjoint::experiments::config;
use smartjoint::model::{calibration, PlantParams};
use std::path::PathBuf;

/// Rerun the open-loop experiments the rig is calibrated against.
#[derive(clap::Args)]
pub struct Args {
    /// One JSON object instead of a table.
    #[arg(long)]
    json: bool,
    /// A plant parameter file (`smartjoint params plant`) instead of the preset.
    #[arg(long)]
    plant_params: Option<PathBuf>,
}

pub fn run(args: Args) -> Result<(), CliError> {
    let plant = match &args.plant_params {
        Some(path) => config::read(&path.to_string_lossy(), config::parse_plant)?,
        None => PlantParams::thesis_joint(),
    };
    let r = calibration::report(plant)?;
    if args.json {
        let text = serde_json::to_string_pretty(&r)
            .map_err(|e| CliError::Failed(format!("calibration: {e}")))?;
        return say(text);
    }
    let rows = [
        (
            "Fig. 7",
            "motion starts near A_s (35 °C)",
            format!("onset {:.1} °C", r.fig7_onset_c),
        ),
        (
            "Fig. 7",
            "most of the stroke near A_f (65 °C)",
            format!(
                "90 % at {:.1} °C, stroke {:.1}°",
                r.fig7_90pct_c, r.fig7_stroke_deg
            ),
        ),
        (
            "Fig. 11",
            "SMA_B 5 s bends to about 60°",
            format!("{:.1}°", r.fig11_bend_deg_5s),
        ),
        (
            "Fig. 11",
            "the bend holds through a 20 s wait",
            format!("{:.1}°", r.fig11_after_wait_deg),
        ),
        (
            "Fig. 11/13",
            "SMA_R 5 s resets to straight",
            format!("{:.2}°", r.fig11_reset_deg),
        ),
        (
            "Fig. 17",
            "reset from 40° with SMA_B hot stops near 10°",
            format!(
                "{:.2}° (SMA_B at {:.1} °C)",
                r.fig17_hot_reset_deg, r.fig17_hot_start_c
            ),
        ),
        (
            "Fig. 17",
            "the same reset after SMA_B cooled is straight",
            format!("{:.2}°", r.fig17_cooled_reset_deg),
        ),
        (
            "Fig. 14",
            "the idle wire warms while the active one heats",
            format!(
                "active {:.1} °C, idle {:.1} °C",
                r.fig14_active_peak_c, r.fig14_idle_peak_c
            ),
        ),
        (
            "Eq. 3",
            "cooling time constant m c_p/(h A_c)",
            format!("{:.2} s", r.cooling_tau_s),
        ),
    ];
    say(format!(
        "open-loop experiments at {:.3} A (latent heat {:.1} J/g, exchange {:.2} mW/°C; still air between the wires: {:.2}–{:.2} mW/°C at 10–2 mm)",
        r.experiment_current_a,
        r.latent_heat_j_kg / 1e3,
        r.heat_exchange_w_c * 1e3,
        r.air_conductance_2mm_10mm_w_c[1] * 1e3,
        r.air_conductance_2mm_10mm_w_c[0] * 1e3,
    ))?;
    for (fig, thesis, rig) in rows {
        say(format!("{fig:10} {thesis:48} {rig}"))?;
    }
    Ok(())
}
