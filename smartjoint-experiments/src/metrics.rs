//! The figures a run is judged by (the fields of `summary.json`).

use crate::scenario::ScenarioRun;
use smartjoint_core::{FaultReason, Mode};

/// Figures of one scenario run.
#[derive(Debug, Clone, PartialEq)]
pub struct Metrics {
    /// RMS of reference − true angle over the run (all joints), rad.
    pub rms_error_rad: f64,
    /// RMS of reference − measured angle (samples with a measurement), rad.
    pub rms_error_measured_rad: f64,
    /// Mean |reference − true angle| over the steady windows, rad.
    pub steady_state_error_rad: Option<f64>,
    /// Highest true wire temperature, °C.
    pub max_temperature_c: f64,
    /// How far the true wire temperature went over the controller's T_max,
    /// °C (0 at or below it; `None` when the controller ran without a cap).
    pub over_t_max_c: Option<f64>,
    /// Electrical energy, J.
    pub energy_j: f64,
    /// Distinct faults that latched, in order of first appearance.
    pub faults: Vec<String>,
    /// Per-joint RMS error (true angle), rad.
    pub joint_rms_rad: Vec<f64>,
}

/// A fault's name in reports.
pub fn fault_name(reason: FaultReason) -> &'static str {
    reason.as_str()
}

fn rms(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v * v, n + 1));
    if n == 0 {
        0.0
    } else {
        (sum / n as f64).sqrt()
    }
}

/// Computes the figures of a run.
pub fn metrics(run: &ScenarioRun) -> Metrics {
    let s = &run.samples;
    let steady: Vec<f64> = s
        .iter()
        .filter(|x| {
            run.steady_windows_s
                .iter()
                .any(|(a, b)| x.time_s >= *a && x.time_s < *b)
        })
        .map(|x| (x.reference_rad - x.true_rad).abs())
        .collect();
    let mut faults = Vec::new();
    for x in s {
        if let Mode::Fault(r) = x.mode {
            let name = fault_name(r).to_string();
            if !faults.contains(&name) {
                faults.push(name);
            }
        }
    }
    let max_temperature_c = s
        .iter()
        .map(|x| x.temp_b_c.max(x.temp_r_c))
        .fold(f64::MIN, f64::max);
    Metrics {
        rms_error_rad: rms(s.iter().map(|x| x.reference_rad - x.true_rad)),
        rms_error_measured_rad: rms(s
            .iter()
            .filter_map(|x| x.measured_rad.map(|m| x.reference_rad - m))),
        steady_state_error_rad: (!steady.is_empty())
            .then(|| steady.iter().sum::<f64>() / steady.len() as f64),
        max_temperature_c,
        over_t_max_c: run
            .t_max_c
            .map(|t_max| (max_temperature_c - t_max).max(0.0)),
        energy_j: run.energy_j,
        faults,
        joint_rms_rad: (0..run.joints)
            .map(|j| {
                rms(s
                    .iter()
                    .filter(|x| x.joint == j)
                    .map(|x| x.reference_rad - x.true_rad))
            })
            .collect(),
    }
}
