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
/// after the mode, so the earlier columns keep their places: the latent heat
/// booked for each wire's T_max cap, °C, and the factor on h the estimates
/// run with, `cooling_factor`).
pub fn csv(run: &ScenarioRun) -> Vec<u8> {
    const HEADER: &[u8] = b"time_s,joint,reference_rad,measured_rad,true_rad,current_b_a,current_r_a,temp_b_c,temp_r_c,est_temp_b_c,est_temp_r_c,mode,latent_b_c,latent_r_c,cooling_factor\n";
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
        field(&mut w, s.latent_r_c, 3, b',');
        field(&mut w, s.cooling_factor, 4, b'\n');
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

/// Draws a chart's series labels in the box every figure uses (white,
/// framed): the tuner's objective and the robustness histogram.
pub(crate) fn legend_box<'a, DB, CT>(chart: &mut ChartContext<'a, DB, CT>) -> Result<(), String>
where
    DB: DrawingBackend + 'a,
    CT: plotters::coord::CoordTranslate,
{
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

/// The run as an SVG figure, four panels over time: the angles (reference,
/// true, measured), the tracking error, the currents and the temperatures
/// (true and estimated, with T_max and the interlock threshold); the
/// interlock's waits (of 0.5 s or more) are shaded in every panel.
pub fn svg(title: &str, run: &ScenarioRun) -> Result<String, FigureError> {
    let mut text = String::new();
    draw_svg(&mut text, title, run).map_err(FigureError::Draw)?;
    Ok(text)
}

/// The shortest wait a figure shades, s.
const MIN_SHADED_WAIT_S: f64 = 0.5;

/// How a legend entry draws its sample.
#[derive(Clone, Copy)]
enum Swatch {
    /// A solid line of this width.
    Line(RGBColor, u32),
    /// A dashed line.
    Dashed(RGBColor),
    /// A point.
    Dot(RGBColor),
    /// A shaded span.
    Fill(RGBColor),
}

/// A panel's legend, in its own area beside the chart.
fn side_legend(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    entries: &[(String, Swatch)],
) -> Result<(), String> {
    let font = ("sans-serif", 13).into_font().color(&BLACK);
    for (i, (label, swatch)) in entries.iter().enumerate() {
        let y = 24 + 20 * i as i32;
        let (x0, x1) = (6, 30);
        match *swatch {
            Swatch::Line(c, w) => {
                area.draw(&PathElement::new([(x0, y), (x1, y)], c.stroke_width(w)))
            }
            Swatch::Dashed(c) => area
                .draw(&PathElement::new([(x0, y), (x0 + 9, y)], c))
                .and_then(|_| area.draw(&PathElement::new([(x0 + 15, y), (x1, y)], c))),
            Swatch::Dot(c) => area.draw(&Circle::new((18, y), 3, c.mix(0.6).filled())),
            Swatch::Fill(c) => area.draw(&Rectangle::new(
                [(x0, y - 6), (x1, y + 6)],
                c.mix(0.15).filled(),
            )),
        }
        .map_err(|e| e.to_string())?;
        area.draw(&Text::new(label.as_str(), (x1 + 6, y - 7), font.clone()))
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// One colour per meaning, in every figure: the reference black, each
/// joint's angle its own colour, SMA_B orange and SMA_R purple wherever a
/// wire is meant, limits red and grey.
mod colour {
    use plotters::style::RGBColor;
    /// The reference.
    pub const REFERENCE: RGBColor = RGBColor(0, 0, 0);
    /// Joint 1, 2, … angles and errors.
    pub const JOINTS: [RGBColor; 4] = [
        RGBColor(31, 119, 180),
        RGBColor(44, 160, 44),
        RGBColor(140, 86, 75),
        RGBColor(23, 190, 207),
    ];
    /// Everything about SMA_B.
    pub const SMA_B: RGBColor = RGBColor(217, 95, 2);
    /// Everything about SMA_R.
    pub const SMA_R: RGBColor = RGBColor(117, 112, 179);
    /// T_max.
    pub const LIMIT: RGBColor = RGBColor(214, 39, 40);
    /// The interlock threshold and its waits.
    pub const INTERLOCK: RGBColor = RGBColor(127, 127, 127);
}

fn draw_svg(text: &mut String, title: &str, run: &ScenarioRun) -> Result<(), String> {
    use crate::run::Sample;
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let root = SVGBackend::with_string(text, (1000, 1000)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let root = root
        .titled(title, ("sans-serif", 18))
        .map_err(|e| err(&e))?;
    let rows = root.split_evenly((4, 1));
    // Each row: the chart, and its legend beside it (never over the data).
    let split: Vec<_> = rows.iter().map(|r| r.split_horizontally(790)).collect();
    let panels: Vec<_> = split.iter().map(|(chart, _)| chart.clone()).collect();
    let keys: Vec<_> = split.iter().map(|(_, key)| key.clone()).collect();
    let t_end = run.samples.last().map_or(1.0, |s| s.time_s).max(1.0);
    let deg = |r: f64| r.to_degrees();
    let series = |j: usize, f: &dyn Fn(&Sample) -> f64| {
        run.samples
            .iter()
            .filter(|s| s.joint == j)
            .map(|s| (s.time_s, f(s)))
            .collect::<Vec<_>>()
    };
    // The interlock's waits (joint 1's), as time spans to shade.
    let waits: Vec<(f64, f64)> = {
        let mut spans = Vec::new();
        let mut start = None;
        let mut last = 0.0;
        for s in run.samples.iter().filter(|s| s.joint == 0) {
            let waiting = matches!(s.mode, smartjoint_core::Mode::Waiting(_));
            match (waiting, start) {
                (true, None) => start = Some(s.time_s),
                // A wait of a few samples (a reversal's hand-over) would only
                // stripe the chart; the interlock's waits last seconds.
                (false, Some(a)) => {
                    if s.time_s - a >= MIN_SHADED_WAIT_S {
                        spans.push((a, s.time_s));
                    }
                    start = None;
                }
                _ => {}
            }
            last = s.time_s;
        }
        if let Some(a) = start {
            spans.push((a, last));
        }
        spans
    };
    let shade = |chart: &mut Panel<'_>, lo: f64, hi: f64| -> Result<(), String> {
        chart
            .draw_series(waits.iter().map(|&(a, b)| {
                Rectangle::new([(a, lo), (b, hi)], colour::INTERLOCK.mix(0.15).filled())
            }))
            .map_err(|e| e.to_string())
            .map(|_| ())
    };
    // Angles.
    let (lo, hi) = run.samples.iter().fold((0.0f64, 10.0f64), |(lo, hi), s| {
        (
            lo.min(deg(s.true_rad)).min(deg(s.reference_rad)),
            hi.max(deg(s.true_rad)).max(deg(s.reference_rad)),
        )
    });
    let (lo, hi) = (lo - 5.0, hi + 5.0);
    let mut chart = panel(&panels[0], t_end, lo..hi, "angle (°)")?;
    let mut key0 = Vec::new();
    shade(&mut chart, lo, hi)?;
    for j in 0..run.joints {
        let c = colour::JOINTS[j % colour::JOINTS.len()];
        let n = if run.joints > 1 {
            format!(" (joint {})", j + 1)
        } else {
            String::new()
        };
        chart
            .draw_series(DashedLineSeries::new(
                series(j, &|s| deg(s.reference_rad)),
                6,
                4,
                colour::REFERENCE.stroke_width(1),
            ))
            .map_err(|e| err(&e))?;
        key0.push((format!("reference{n}"), Swatch::Dashed(colour::REFERENCE)));
        // The sensor's readings: points, so a lost frame is a gap.
        chart
            .draw_series(
                run.samples
                    .iter()
                    .filter(|s| s.joint == j)
                    .filter_map(|s| s.measured_rad.map(|m| (s.time_s, deg(m))))
                    .map(|p| Circle::new(p, 1, c.mix(0.5).filled())),
            )
            .map_err(|e| err(&e))?;
        key0.push((format!("measured{n}"), Swatch::Dot(c)));
        chart
            .draw_series(LineSeries::new(
                series(j, &|s| deg(s.true_rad)),
                c.stroke_width(2),
            ))
            .map_err(|e| err(&e))?;
        key0.push((format!("true angle{n}"), Swatch::Line(c, 2)));
    }
    side_legend(&keys[0], &key0)?;
    // Error.
    let e_max = run
        .samples
        .iter()
        .map(|s| deg(s.reference_rad - s.true_rad).abs())
        .fold(1.0f64, f64::max)
        * 1.1;
    let mut chart = panel(&panels[1], t_end, -e_max..e_max, "error r − θ (°)")?;
    shade(&mut chart, -e_max, e_max)?;
    let mut key1 = Vec::new();
    for j in 0..run.joints {
        let c = colour::JOINTS[j % colour::JOINTS.len()];
        chart
            .draw_series(LineSeries::new(
                series(j, &|s| deg(s.reference_rad - s.true_rad)),
                c,
            ))
            .map_err(|e| err(&e))?;
        key1.push((
            if run.joints > 1 {
                format!("joint {}", j + 1)
            } else {
                "reference − true angle".into()
            },
            Swatch::Line(c, 1),
        ));
    }
    side_legend(&keys[1], &key1)?;
    // Currents (joint 1's wires).
    let i_max = run
        .samples
        .iter()
        .map(|s| s.current_b_a.max(s.current_r_a))
        .fold(0.5f64, f64::max)
        * 1.1;
    let of = if run.joints > 1 { " (joint 1)" } else { "" };
    let mut chart = panel(&panels[2], t_end, 0.0..i_max, "current (A)")?;
    shade(&mut chart, 0.0, i_max)?;
    let mut key2 = Vec::new();
    for (label, f, c) in [
        (
            "I SMA_B",
            (|s: &Sample| s.current_b_a) as fn(&Sample) -> f64,
            colour::SMA_B,
        ),
        ("I SMA_R", |s| s.current_r_a, colour::SMA_R),
    ] {
        chart
            .draw_series(LineSeries::new(series(0, &f), c))
            .map_err(|e| err(&e))?;
        key2.push((format!("{label}{of}"), Swatch::Line(c, 1)));
    }
    side_legend(&keys[2], &key2)?;
    // Temperatures (joint 1's wires), with the limits.
    let t_hi = run
        .samples
        .iter()
        .map(|s| s.temp_b_c.max(s.temp_r_c).max(s.est_b_c).max(s.est_r_c))
        .chain(run.t_max_c)
        .fold(40.0f64, f64::max)
        + 5.0;
    let mut chart = panel(&panels[3], t_end, 15.0..t_hi, "temperature (°C)")?;
    shade(&mut chart, 15.0, t_hi)?;
    let mut key3 = Vec::new();
    for (label, f, c) in [
        (
            "T SMA_B (true)",
            (|s: &Sample| s.temp_b_c) as fn(&Sample) -> f64,
            colour::SMA_B,
        ),
        ("T SMA_R (true)", |s| s.temp_r_c, colour::SMA_R),
    ] {
        chart
            .draw_series(LineSeries::new(series(0, &f), c.stroke_width(2)))
            .map_err(|e| err(&e))?;
        key3.push((format!("{label}{of}"), Swatch::Line(c, 2)));
    }
    for (label, f, c) in [
        (
            "SMA_B estimate",
            (|s: &Sample| s.est_b_c) as fn(&Sample) -> f64,
            colour::SMA_B,
        ),
        ("SMA_R estimate", |s| s.est_r_c, colour::SMA_R),
    ] {
        chart
            .draw_series(DashedLineSeries::new(
                series(0, &f),
                5,
                3,
                c.stroke_width(1),
            ))
            .map_err(|e| err(&e))?;
        key3.push((label.to_string(), Swatch::Dashed(c)));
    }
    for (limit, label, c) in [
        (run.t_max_c, "T_max", colour::LIMIT),
        (run.interlock_c, "interlock", colour::INTERLOCK),
    ] {
        if let Some(t) = limit {
            chart
                .draw_series(DashedLineSeries::new(
                    [(0.0, t), (t_end, t)],
                    8,
                    4,
                    c.stroke_width(1),
                ))
                .map_err(|e| err(&e))?;
            key3.push((format!("{label} {t:.0} °C"), Swatch::Dashed(c)));
        }
    }
    if !waits.is_empty() {
        key3.push(("interlock waits".into(), Swatch::Fill(colour::INTERLOCK)));
    }
    side_legend(&keys[3], &key3)?;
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
            "{:.3},{},{:.6},{},{:.6},{:.4},{:.4},{:.3},{:.3},{:.3},{:.3},{},{:.3},{:.3},{:.4}",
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
            s.latent_r_c,
            s.cooling_factor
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
            cooling_factor: 1.234_56,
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
            interlock_c: None,
        };
        let text = String::from_utf8(csv(&run)).expect("ASCII");
        let rows: Vec<&str> = text.lines().skip(1).collect();
        assert_eq!(rows, [expected_row(&base), expected_row(&missing)]);
        assert!(rows[1].contains(",0.698132,") && rows[1].split(',').nth(3) == Some(""));
    }

    /// The figure an engineer reads: an error panel, the measured angle
    /// beside the true one, T_max and the interlock threshold drawn and
    /// named, the interlock's waits shaded, the wires in their own colours.
    #[test]
    fn the_figure_shows_limits_errors_and_waits() {
        let sc = crate::scenario::by_name("continuous-interlock")
            .expect("builds")
            .expect("exists");
        let p = smartjoint_core::ControllerParams::for_wire(&sc.controller_model);
        let run = crate::scenario::run(&sc, p, 1).expect("runs");
        let svg = super::svg("continuous-interlock", &run).expect("draws");
        for text in [
            "error r − θ (°)",
            "measured",
            "true angle",
            "T_max 90 °C",
            "interlock 26 °C",
            "interlock waits",
            "SMA_B estimate",
        ] {
            assert!(svg.contains(text), "no `{text}` in the figure");
        }
        // SMA_B's orange and SMA_R's purple, the waits' grey fill.
        for colour in ["#D95F02", "#7570B3"] {
            assert!(svg.to_uppercase().contains(colour), "no {colour}");
        }
        assert!(
            svg.matches("opacity=\"0.15\" fill=\"#7F7F7F\"").count() >= 4,
            "waits not shaded"
        );
        // Without the interlock, neither its line nor shading is named.
        let sine = crate::scenario::by_name("sine-0.04")
            .expect("builds")
            .expect("exists");
        let run = crate::scenario::run(&sine, p, 1).expect("runs");
        let svg = super::svg("sine-0.04", &run).expect("draws");
        assert!(svg.contains("T_max 90 °C") && !svg.contains("interlock"));
    }
}
