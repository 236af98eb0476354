//! What a run leaves behind: a CSV of every sample, an SVG figure, and the
//! entries of `summary.json` (schema fixed by the simulation issue; other
//! tools read it).

use crate::decimal::push_fixed;
use crate::metrics::Metrics;
use crate::scenario::{Scenario, ScenarioRun};
use plotters::prelude::*;
use serde::Serialize;
use std::io::Write;
use std::path::Path;

/// Writes every sample as CSV (see [`csv`]) to `path`, atomically.
pub fn write_csv(path: &Path, run: &ScenarioRun) -> Result<(), smartjoint_model::ModelError> {
    crate::files::write_atomic(path, &csv(run))
}

/// Every sample as CSV (angles in rad, currents in A, temperatures in °C;
/// the last two columns are the latent heat booked for each wire's T_max cap,
/// °C, after the mode so the earlier columns keep their places).
pub fn csv(run: &ScenarioRun) -> Vec<u8> {
    const HEADER: &[u8] = b"time_s,joint,reference_rad,measured_rad,true_rad,current_b_a,current_r_a,temp_b_c,temp_r_c,est_temp_b_c,est_temp_r_c,mode,latent_b_c,latent_r_c\n";
    // A number as `{:.N}` writes it (`decimal::push_fixed`), then the separator.
    fn field(w: &mut Vec<u8>, x: f64, decimals: usize, end: u8) {
        push_fixed(w, x, decimals);
        w.push(end);
    }
    // ≈ 110 bytes a row.
    let mut w = Vec::with_capacity(HEADER.len() + 112 * run.samples.len());
    w.extend_from_slice(HEADER);
    for s in &run.samples {
        field(&mut w, s.time_s, 3, b',');
        // Writing to a Vec cannot fail.
        let _ = write!(w, "{},", s.joint);
        field(&mut w, s.reference_rad, 6, b',');
        if let Some(m) = s.measured_rad {
            push_fixed(&mut w, m, 6);
        }
        w.push(b',');
        field(&mut w, s.true_rad, 6, b',');
        field(&mut w, s.current_b_a, 4, b',');
        field(&mut w, s.current_r_a, 4, b',');
        field(&mut w, s.temp_b_c, 3, b',');
        field(&mut w, s.temp_r_c, 3, b',');
        field(&mut w, s.est_b_c, 3, b',');
        field(&mut w, s.est_r_c, 3, b',');
        w.extend_from_slice(s.mode.as_str().as_bytes());
        w.push(b',');
        field(&mut w, s.latent_b_c, 3, b',');
        field(&mut w, s.latent_r_c, 3, b'\n');
    }
    w
}

type Panel<'a> = ChartContext<
    'a,
    SVGBackend<'a>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// One panel over time with a y axis of `y_range`, labelled `y_desc`.
fn panel<'a>(
    area: &DrawingArea<SVGBackend<'a>, plotters::coord::Shift>,
    t_end: f64,
    y_range: std::ops::Range<f64>,
    y_desc: &str,
) -> Result<Panel<'a>, String> {
    let mut chart = ChartBuilder::on(area)
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..t_end, y_range)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .y_desc(y_desc)
        .x_desc("time (s)")
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(chart)
}

/// Draws the series labels of a panel.
fn legend(chart: &mut Panel<'_>) -> Result<(), String> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| e.to_string())
}

/// Why a figure was not made.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum FigureError {
    /// The plotting library failed to draw it.
    #[error("{0}")]
    Draw(String),
    /// The file could not be written.
    #[error("{0}")]
    Write(String),
}

/// Writes the run's figure (see [`svg`]) to `path`, atomically.
pub fn write_svg(path: &Path, title: &str, run: &ScenarioRun) -> Result<(), FigureError> {
    let text = svg(title, run)?;
    crate::files::write_atomic(path, text.as_bytes()).map_err(|e| FigureError::Write(e.to_string()))
}

/// The run as an SVG figure: angles on top, currents in the middle, temperatures below.
pub fn svg(title: &str, run: &ScenarioRun) -> Result<String, FigureError> {
    let mut text = String::new();
    draw_svg(&mut text, title, run).map_err(FigureError::Draw)?;
    Ok(text)
}

fn draw_svg(text: &mut String, title: &str, run: &ScenarioRun) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let root = SVGBackend::with_string(text, (1000, 760)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let root = root
        .titled(title, ("sans-serif", 18))
        .map_err(|e| err(&e))?;
    let panels = root.split_evenly((3, 1));
    let t_end = run.samples.last().map_or(1.0, |s| s.time_s).max(1.0);
    let deg = |r: f64| r.to_degrees();
    let colours = [BLUE, RED, GREEN, MAGENTA];
    // Angles.
    let (lo, hi) = run.samples.iter().fold((0.0f64, 10.0f64), |(lo, hi), s| {
        (
            lo.min(deg(s.true_rad)).min(deg(s.reference_rad)),
            hi.max(deg(s.true_rad)).max(deg(s.reference_rad)),
        )
    });
    let mut chart = panel(&panels[0], t_end, (lo - 5.0)..(hi + 5.0), "angle (°)")?;
    for j in 0..run.joints {
        let c = colours[j % colours.len()];
        let joint = |f: &dyn Fn(&crate::run::Sample) -> f64| {
            run.samples
                .iter()
                .filter(|s| s.joint == j)
                .map(|s| (s.time_s, f(s)))
                .collect::<Vec<_>>()
        };
        chart
            .draw_series(LineSeries::new(
                joint(&|s| deg(s.reference_rad)),
                c.mix(0.5).stroke_width(1),
            ))
            .map_err(|e| err(&e))?
            .label(format!("reference {}", j + 1))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 16, y)], c.mix(0.5)));
        chart
            .draw_series(LineSeries::new(
                joint(&|s| deg(s.true_rad)),
                c.stroke_width(2),
            ))
            .map_err(|e| err(&e))?
            .label(format!("true angle {}", j + 1))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 16, y)], c));
    }
    legend(&mut chart)?;
    // Currents.
    let i_max = run
        .samples
        .iter()
        .map(|s| s.current_b_a.max(s.current_r_a))
        .fold(0.5f64, f64::max);
    let mut chart = panel(&panels[1], t_end, 0.0..(i_max * 1.1), "current (A)")?;
    let first = |f: &dyn Fn(&crate::run::Sample) -> f64| {
        run.samples
            .iter()
            .filter(|s| s.joint == 0)
            .map(|s| (s.time_s, f(s)))
            .collect::<Vec<_>>()
    };
    chart
        .draw_series(LineSeries::new(first(&|s| s.current_b_a), RED))
        .map_err(|e| err(&e))?
        .label("I SMA_B")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 16, y)], RED));
    chart
        .draw_series(LineSeries::new(first(&|s| s.current_r_a), BLUE))
        .map_err(|e| err(&e))?
        .label("I SMA_R")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 16, y)], BLUE));
    legend(&mut chart)?;
    // Temperatures.
    let t_hi = run
        .samples
        .iter()
        .map(|s| s.temp_b_c.max(s.temp_r_c).max(s.est_b_c).max(s.est_r_c))
        .fold(40.0f64, f64::max);
    let mut chart = panel(&panels[2], t_end, 15.0..(t_hi + 5.0), "temperature (°C)")?;
    for (label, f, c) in [
        (
            "T SMA_B",
            (|s: &crate::run::Sample| s.temp_b_c) as fn(&crate::run::Sample) -> f64,
            RED.to_rgba(),
        ),
        ("T SMA_R", |s| s.temp_r_c, BLUE.to_rgba()),
        ("estimate SMA_B", |s| s.est_b_c, RED.mix(0.4)),
        ("estimate SMA_R", |s| s.est_r_c, BLUE.mix(0.4)),
    ] {
        chart
            .draw_series(LineSeries::new(first(&f), c))
            .map_err(|e| err(&e))?
            .label(label)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 16, y)], c));
    }
    legend(&mut chart)?;
    root.present().map_err(|e| err(&e))
}

/// One joint's figure in `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointSummary {
    /// RMS error of this joint (true angle), rad.
    pub rms_error_rad: f64,
}

/// One entry of `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScenarioSummary {
    /// Scenario name.
    pub name: String,
    /// "dismc", "dismc-no-dob", "dismc-thesis" or "pid".
    pub controller: String,
    /// Interlock on.
    pub interlock: bool,
    /// RMS error of the true angle, rad.
    pub rms_error_rad: f64,
    /// RMS error of the sensor angle, rad.
    pub rms_error_measured_rad: f64,
    /// Mean |e| over the last 5 s of each level, rad (null for sines).
    pub steady_state_error_rad: Option<f64>,
    /// Highest true wire temperature, °C.
    pub max_temperature_c: f64,
    /// How far the true wire temperature went over the controller's T_max,
    /// °C (0 at or below it; null without a cap): a failure beside the faults.
    pub over_t_max_c: Option<f64>,
    /// Electrical energy, J.
    pub energy_j: f64,
    /// Faults that latched.
    pub faults: Vec<String>,
    /// Per joint (two-joints only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joints: Option<Vec<JointSummary>>,
    /// The thesis' number, rad.
    pub thesis_value_rad: Option<f64>,
    /// The thesis' figure.
    pub thesis_figure: Option<String>,
    /// The wire parameters the controller was built from (its nominal model;
    /// the field names of a plant file's `[wire]` table).
    pub controller_model: smartjoint_core::WireParams<f64>,
}

impl ScenarioSummary {
    /// The entry for `scenario` run with `controller`.
    pub fn new(scenario: &Scenario, controller: &str, m: &Metrics) -> Self {
        Self {
            name: scenario.name.clone(),
            controller: controller.to_string(),
            interlock: scenario.interlock,
            rms_error_rad: m.rms_error_rad,
            rms_error_measured_rad: m.rms_error_measured_rad,
            steady_state_error_rad: m.steady_state_error_rad,
            max_temperature_c: m.max_temperature_c,
            over_t_max_c: m.over_t_max_c,
            energy_j: m.energy_j,
            faults: m.faults.clone(),
            joints: (scenario.joints > 1).then(|| {
                m.joint_rms_rad
                    .iter()
                    .map(|&rms_error_rad| JointSummary { rms_error_rad })
                    .collect()
            }),
            thesis_value_rad: scenario.thesis_value_rad,
            thesis_figure: scenario.thesis_figure.map(str::to_string),
            controller_model: scenario.controller_model,
        }
    }
}

/// `summary.json`'s top level.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Every run.
    pub scenarios: Vec<ScenarioSummary>,
}

#[cfg(test)]
mod tests {
    use super::csv;
    use crate::run::Sample;
    use crate::scenario::ScenarioRun;
    use smartjoint_core::{Mode, Wire};

    /// The row as the documented format writes it, with std's formatting.
    fn expected_row(s: &Sample) -> String {
        let measured = s.measured_rad.map_or(String::new(), |m| format!("{m:.6}"));
        format!(
            "{:.3},{},{:.6},{},{:.6},{:.4},{:.4},{:.3},{:.3},{:.3},{:.3},{},{:.3},{:.3}",
            s.time_s,
            s.joint,
            s.reference_rad,
            measured,
            s.true_rad,
            s.current_b_a,
            s.current_r_a,
            s.temp_b_c,
            s.temp_r_c,
            s.est_b_c,
            s.est_r_c,
            s.mode.as_str(),
            s.latent_b_c,
            s.latent_r_c
        )
    }

    /// Every column in its place with its decimals: a missing frame leaves
    /// the measured field empty; negatives, −0, ties and NaN as std writes them.
    #[test]
    fn rows_hold_each_column_as_documented() {
        let base = Sample {
            time_s: 12.345_5,
            joint: 1,
            reference_rad: -0.0,
            measured_rad: Some(-1.234_567_5e-4),
            true_rad: 0.698_131_7,
            current_b_a: 1.105_319_173_992_757,
            current_r_a: 0.0,
            temp_b_c: 89.999_5,
            temp_r_c: 20.0,
            est_b_c: f64::NAN,
            est_r_c: 25.062_5,
            mode: Mode::Waiting(Wire::Resetting),
            latent_b_c: 3.541,
            latent_r_c: -0.000_4,
            power_b_w: 1.2,
            power_r_w: 0.0,
        };
        let missing = Sample {
            joint: 0,
            measured_rad: None,
            mode: Mode::Idle,
            ..base
        };
        let run = ScenarioRun {
            samples: vec![base, missing],
            joints: 2,
            energy_j: 0.0,
            steady_windows_s: Vec::new(),
            t_max_c: Some(90.0),
        };
        let text = String::from_utf8(csv(&run)).expect("ASCII");
        let rows: Vec<&str> = text.lines().skip(1).collect();
        assert_eq!(rows, [expected_row(&base), expected_row(&missing)]);
        assert!(rows[1].contains(",0.698132,") && rows[1].split(',').nth(3) == Some(""));
    }
}
