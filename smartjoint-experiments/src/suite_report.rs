//! The text of `report.md`: our figures beside the thesis', the sine sweep,
//! the ablation, the open-loop calibration and the bounds physics sets.

use crate::ablation::{Ablation, ABLATION_SCENARIOS};
use crate::metrics::Metrics;
use crate::report::{ScenarioSummary, Summary};
use crate::scenario::{
    ControllerKind, Scenario, ThesisMetric, SINE_FREQUENCIES_HZ, THESIS_TWO_JOINTS_SECOND_RAD,
};
use smartjoint_model::calibration;
use smartjoint_model::error::ModelError;
use smartjoint_model::rig::PlantParams;
use std::fmt::Write as _;

fn find<'a>(summary: &'a Summary, name: &str, controller: &str) -> Option<&'a ScenarioSummary> {
    summary
        .scenarios
        .iter()
        .find(|s| s.name == name && s.controller == controller)
}

/// A run's faults for a table cell: "none" or the list.
fn fmt_faults(faults: &[String]) -> String {
    if faults.is_empty() {
        "none".into()
    } else {
        faults.join(", ")
    }
}

fn fmt_rad(v: Option<f64>) -> String {
    v.map_or("—".into(), |v| format!("{v:.4}"))
}

/// The thesis-comparable figure of an entry.
fn headline(s: &Scenario, e: &ScenarioSummary) -> Option<f64> {
    match s.thesis_metric {
        ThesisMetric::SteadyState => e.steady_state_error_rad,
        _ => Some(e.rms_error_rad),
    }
}

/// The true wire temperature's excess over each controller's T_max, per
/// scenario: a failure beside the faults.
fn over_t_max_table(md: &mut String, scenarios: &[Scenario], summary: &Summary) {
    md.push_str("\n## True wire temperature over T_max\n\n");
    md.push_str("How far the simulated wire's true temperature went over the controller's T_max cap, °C (0: it stayed at or below; — without a cap, as `dismc-thesis`). A burnt wire is a failure beside the faults; the cap acts on the controller's estimate, which does not see the plant.\n\n");
    md.push_str("| scenario | dismc | dismc-no-dob | dismc-thesis | pid | pid-preview |\n|---|---|---|---|---|---|\n");
    for s in scenarios {
        let cells: Vec<String> = ControllerKind::ALL
            .iter()
            .map(|k| {
                find(summary, &s.name, k.name())
                    .and_then(|e| e.over_t_max_c)
                    .map_or("—".into(), |o| format!("{o:.1}"))
            })
            .collect();
        md.push_str(&format!("| {} | {} |\n", s.name, cells.join(" | ")));
    }
}

/// The held-out references: RMS per controller, the DISMC's ratio to the
/// best of the PID baselines (as shipped: tuned by `smartjoint tune`), its hottest wire and faults.
/// Two figures that surprise, explained from this run's own numbers: where
/// the DISMC without its observer is ahead, and how far the thesis' literal
/// law sits from the thesis' hardware figures (and which of our additions
/// the ablation shows matter).
fn reading(
    md: &mut String,
    scenarios: &[Scenario],
    summary: &Summary,
    ablation: &[(String, Ablation, Metrics)],
) {
    let nominal: Vec<&Scenario> = scenarios.iter().filter(|s| !s.held_out).collect();
    let value = |s: &Scenario, k: &str| find(summary, &s.name, k).and_then(|e| headline(s, e));
    let ahead: Vec<String> = nominal
        .iter()
        .filter_map(|s| {
            let (d, n) = (value(s, "dismc")?, value(s, "dismc-no-dob")?);
            (n < d).then(|| format!("{} ({:.4} against {:.4})", s.name, n, d))
        })
        .collect();
    let behind = nominal
        .iter()
        .filter(|s| {
            matches!((value(s, "dismc"), value(s, "dismc-no-dob")), (Some(d), Some(n)) if d < n)
        })
        .count();
    md.push_str("\n## Reading these figures\n\n");
    let large = scenarios.iter().find(|s| s.name == "large-steps");
    let pair = |s: Option<&Scenario>| {
        s.and_then(|s| Some((value(s, "dismc")?, value(s, "dismc-no-dob")?)))
            .map_or("—".to_string(), |(d, n)| {
                format!("{d:.4} with it against {n:.4} without")
            })
    };
    md.push_str(&format!(
        "**The DISMC without its observer is ahead on {} of {} entries** ({}), and behind on {behind}. \
The observer feeds back its estimate of the model's error; these are slow references on the nominal wire, where \
the linear model is closest to the rig and the estimate has least to remove, so there it costs (which part of it \
— the 0.6° encoder's steps, the hysteresis — is not isolated yet). Where the model is further off it earns its \
place: large-steps {}, and the spread studies in BENCHMARKS.md.\n\n",
        ahead.len(),
        nominal.len(),
        if ahead.is_empty() { "none".into() } else { ahead.join(", ") },
        pair(large),
    ));
    let mut ratios: Vec<(f64, &str)> = nominal
        .iter()
        .filter_map(|s| {
            Some((
                value(s, "dismc-thesis")? / s.thesis_value_rad?,
                s.name.as_str(),
            ))
        })
        .filter(|(r, _)| r.is_finite())
        .collect();
    ratios.sort_by(|a, b| a.0.total_cmp(&b.0));
    let rms = |scenario: &str, a: Ablation| {
        ablation
            .iter()
            .find(|(n, x, _)| n == scenario && *x == a)
            .map(|(_, _, m)| m.rms_error_rad)
    };
    if let (Some(&(lo, lo_name)), Some(&(hi, hi_name))) = (ratios.first(), ratios.last()) {
        md.push_str(&format!(
            "**The thesis' literal law is {lo:.2}× ({lo_name}) to {hi:.1}× ({hi_name}) the thesis' own figures** where the thesis gives one. It \
has no anti-windup, no T_max cap and no preview, and the ablation below shows what that costs on this rig: \
without anti-windup alone our DISMC goes from {} to {} rad on sine-0.04 (the integral winds up while a wire takes \
seconds to cool and the arbiter cannot pull back), without the preview to {} rad. The thesis' bench figures came \
from its own hand-set runs; our rig is calibrated to its open-loop figures only, never to a closed-loop result.\n",
            fmt_rad(rms("sine-0.04", Ablation::Full)),
            fmt_rad(rms("sine-0.04", Ablation::NoAntiWindup)),
            fmt_rad(rms("sine-0.04", Ablation::NoPreview)),
        ));
    }
}

fn held_out_table(md: &mut String, scenarios: &[Scenario], summary: &Summary) {
    let held: Vec<&Scenario> = scenarios.iter().filter(|s| s.held_out).collect();
    if held.is_empty() {
        return;
    }
    md.push_str("\n## Held-out references\n\n");
    md.push_str("References and rooms no shipped parameter was tuned on (other frequencies, amplitudes and offsets, irregular levels, a colder room, the interlock on a slow sine): RMS error, rad. The ratio is the best PID baseline's RMS over the DISMC's; the shipped `pid` and `pid-preview` gains are the ones `smartjoint tune` found on sine-0.04, sine-0.08 and continuous-interlock (200 evaluations each, seed 1; BENCHMARKS.md), never on these.\n\n");
    md.push_str("| scenario | dismc | dismc-no-dob | dismc-thesis | pid | pid-preview | best tuned PID / dismc | max T dismc (°C) | faults dismc |\n|---|---|---|---|---|---|---|---|---|\n");
    for s in held {
        let rms = |k: ControllerKind| find(summary, &s.name, k.name()).map(|e| e.rms_error_rad);
        let d = find(summary, &s.name, "dismc");
        let best_pid = [rms(ControllerKind::Pid), rms(ControllerKind::PidPreview)]
            .into_iter()
            .flatten()
            .fold(None, |a: Option<f64>, v| Some(a.map_or(v, |a| a.min(v))));
        let ratio = match (best_pid, rms(ControllerKind::Dismc)) {
            (Some(p), Some(d)) if d > 0.0 => format!("{:.2}", p / d),
            _ => "—".into(),
        };
        md.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {ratio} | {} | {} |\n",
            s.name,
            fmt_rad(rms(ControllerKind::Dismc)),
            fmt_rad(rms(ControllerKind::DismcNoDob)),
            fmt_rad(rms(ControllerKind::DismcThesis)),
            fmt_rad(rms(ControllerKind::Pid)),
            fmt_rad(rms(ControllerKind::PidPreview)),
            d.map_or("—".into(), |e| format!("{:.1}", e.max_temperature_c)),
            d.map_or("—".into(), |e| fmt_faults(&e.faults)),
        ));
    }
}

pub(crate) fn markdown(
    scenarios: &[Scenario],
    summary: &Summary,
    ablation: &[(String, Ablation, Metrics)],
) -> Result<String, ModelError> {
    let mut md = String::new();
    let w = |md: &mut String, s: String| {
        md.push_str(&s);
        md.push('\n');
    };
    w(
        &mut md,
        "# smartjoint thesis — results on the simulated rig\n".into(),
    );
    w(&mut md, "Written by `smartjoint thesis`. The thesis' numbers are hardware results; ours come from the simulated rig \
(Liang-Rogers/Brinson wires, calibrated once to the thesis' open-loop figures, never to a closed-loop result). \
Angles in rad; RMS of reference − true angle unless the thesis quotes a steady-state error (mean |e| over the last 5 s of each level).\n".into());
    w(&mut md, "## Every scenario\n".into());
    w(&mut md, "| scenario | thesis | thesis value | metric | dismc | dismc-no-dob | dismc-thesis | pid | pid-preview | max T dismc (°C) | faults dismc |".into());
    w(
        &mut md,
        "|---|---|---|---|---|---|---|---|---|---|---|".into(),
    );
    for s in scenarios.iter().filter(|s| !s.held_out) {
        let cell =
            |k: ControllerKind| find(summary, &s.name, k.name()).and_then(|e| headline(s, e));
        let d = find(summary, &s.name, "dismc");
        let metric = match s.thesis_metric {
            ThesisMetric::SteadyState => "steady-state",
            _ => "RMS",
        };
        w(
            &mut md,
            format!(
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                s.name,
                s.thesis_figure.unwrap_or("—"),
                fmt_rad(s.thesis_value_rad),
                metric,
                fmt_rad(cell(ControllerKind::Dismc)),
                fmt_rad(cell(ControllerKind::DismcNoDob)),
                fmt_rad(cell(ControllerKind::DismcThesis)),
                fmt_rad(cell(ControllerKind::Pid)),
                fmt_rad(cell(ControllerKind::PidPreview)),
                d.map_or("—".into(), |e| format!("{:.1}", e.max_temperature_c)),
                d.map_or("—".into(), |e| fmt_faults(&e.faults)),
            ),
        );
    }
    reading(&mut md, scenarios, summary, ablation);
    held_out_table(&mut md, scenarios, summary);
    over_t_max_table(&mut md, scenarios, summary);
    if let Some(e) = find(summary, "two-joints", "dismc") {
        if let Some(j) = &e.joints {
            let per: Vec<String> = j
                .iter()
                .map(|j| format!("{:.4}", j.rms_error_rad))
                .collect();
            w(&mut md, format!("\ntwo-joints per joint (dismc): {} rad; thesis Fig. 27: 0.0851 and {THESIS_TWO_JOINTS_SECOND_RAD} rad.", per.join(" and ")));
        }
    }
    w(
        &mut md,
        "\n## Sine sweep (thesis Fig. 19–20, no interlock)\n".into(),
    );
    w(
        &mut md,
        format!(
            "The shipped PID gains were tuned on {} (`smartjoint tune`'s default training set), so the sweep's {} rows are their training runs, and the DISMC's defaults were set by hand on the suite: the held-out table above is where neither was tuned.\n",
            crate::tune::DEFAULT_TRAINING.join(", "),
            crate::tune::DEFAULT_TRAINING
                .iter()
                .filter(|n| n.starts_with("sine-"))
                .copied()
                .collect::<Vec<_>>()
                .join(" and ")
        ),
    );
    w(
        &mut md,
        "| F (Hz) | dismc | dismc-thesis | pid | pid-preview | best of dismc-thesis and the tuned PIDs / dismc |"
            .into(),
    );
    w(&mut md, "|---|---|---|---|---|---|".into());
    let mut tracked = None;
    for f in SINE_FREQUENCIES_HZ {
        let name = format!("sine-{f}");
        let get = |c: &str| find(summary, &name, c).map(|e| e.rms_error_rad);
        let (d, t, p, pp) = (
            get("dismc"),
            get("dismc-thesis"),
            get("pid"),
            get("pid-preview"),
        );
        let ratio = match (d, t, p, pp) {
            (Some(d), Some(t), Some(p), Some(pp)) if d > 0.0 => {
                format!("{:.2}", t.min(p).min(pp) / d)
            }
            _ => "—".into(),
        };
        if d.is_some_and(|d| d <= 0.0112) {
            tracked = Some(f);
        }
        w(
            &mut md,
            format!(
                "| {f} | {} | {} | {} | {} | {ratio} |",
                fmt_rad(d),
                fmt_rad(t),
                fmt_rad(p),
                fmt_rad(pp)
            ),
        );
    }
    w(
        &mut md,
        format!(
            "\nHighest frequency tracked with RMS ≤ 0.0112 rad (the thesis' best): {}.",
            tracked.map_or("none".into(), |f| format!("{f} Hz"))
        ),
    );
    w(
        &mut md,
        "\n## Ablation: DISMC without each safeguard in turn (and with the opt-in feed-forward)\n"
            .into(),
    );
    let mut header = "| variant |".to_string();
    let mut rule = "|---|".to_string();
    for s in ABLATION_SCENARIOS {
        let _ = write!(header, " {s} RMS | max T (°C) | faults |");
        rule.push_str("---|---|---|");
    }
    w(&mut md, header);
    w(&mut md, rule);
    for a in Ablation::ALL {
        let mut row = format!("| {} |", a.label());
        for s in ABLATION_SCENARIOS {
            match ablation.iter().find(|(n, x, _)| n == s && *x == a) {
                Some((_, _, m)) => {
                    let faults = fmt_faults(&m.faults);
                    let _ = write!(
                        row,
                        " {:.4} | {:.1} | {} |",
                        m.rms_error_rad, m.max_temperature_c, faults
                    );
                }
                None => row.push_str(" — | — | — |"),
            }
        }
        w(&mut md, row);
    }
    w(
        &mut md,
        "\n## Where the rig's physics sets the bound\n".into(),
    );
    let p = PlantParams::thesis_joint();
    let tau_th = p.wire.thermal_time_constant_s();
    // The shipped default threshold for this wire (26 °C in its 20 °C room).
    let interlock_c = p.wire.ambient_c + smartjoint_core::INTERLOCK_ABOVE_AMBIENT_C;
    let cool = tau_th
        * ((p.wire.austenite_finish_c - p.wire.ambient_c) / (interlock_c - p.wire.ambient_c)).ln();
    let q = p.sensors.encoder_resolution_rad;
    let cycle = calibration::joint_cycle(p, calibration::experiment_current_a(&p.wire))?;
    w(&mut md, format!(
        "- Thermal time constant m c_p/(h A_c) = {tau_th:.2} s; cooling from A_f to the {interlock_c:.0} °C interlock threshold takes {cool:.1} s, \
so with the interlock the joint cannot reverse faster than that.\n\
- Encoder quantization floor: resolution {q:.4} rad, RMS of a uniform quantization error {:.4} rad.\n\
- Reset: SMA_R heated for 5 s against a cold SMA_B (open loop) brings the joint to {:.4} rad ({:.2}°); the cold \
SMA_B must be re-oriented (≥ σ_s^cr), which SMA_R's 2° pre-strain against the straight stop makes possible.",
        q / 12f64.sqrt(),
        cycle.reset_rad,
        cycle.reset_rad.to_degrees(),
    ));
    Ok(md)
}

#[cfg(test)]
mod tests {
    use super::markdown;
    use crate::metrics::metrics;
    use crate::report::{ScenarioSummary, Summary};
    use crate::scenario::{self, ControllerKind};
    use smartjoint_core::ControllerParams;

    /// The held-out references have their own table (with the DISMC's ratio
    /// to the best PID) and stay out of the thesis table.
    #[test]
    fn held_out_references_get_their_own_table() {
        let all = scenario::all().expect("scenarios");
        let held: Vec<_> = all.iter().filter(|s| s.held_out).collect();
        assert!(held.len() >= 6, "{} held out", held.len());
        let chosen: Vec<_> = all
            .iter()
            .filter(|s| s.name == "sine-0.08" || s.name == "held-sine-fast")
            .cloned()
            .collect();
        let mut summary = Summary {
            scenarios: Vec::new(),
        };
        for sc in &chosen {
            for kind in [
                ControllerKind::Dismc,
                ControllerKind::Pid,
                ControllerKind::PidPreview,
            ] {
                let p = kind.params(ControllerParams::for_wire(&sc.controller_model));
                let m = metrics(&scenario::run(sc, p, 1).expect("runs"));
                summary
                    .scenarios
                    .push(ScenarioSummary::new(sc, kind.name(), &m));
            }
        }
        let md = markdown(&chosen, &summary, &[]).expect("report");
        let (thesis, rest) = md
            .split_once("## Held-out references")
            .expect("the section");
        assert!(thesis.contains("| sine-0.08 |"));
        assert!(!thesis.contains("held-sine-fast"), "{thesis}");
        let section = rest.split("\n## ").next().unwrap_or_default();
        let row = section
            .lines()
            .find(|l| l.starts_with("| held-sine-fast |"))
            .expect("its row");
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        let rms = |name: &str| {
            summary
                .scenarios
                .iter()
                .find(|e| e.name == "held-sine-fast" && e.controller == name)
                .map(|e| e.rms_error_rad)
                .expect("ran")
        };
        assert_eq!(cells[2], format!("{:.4}", rms("dismc")));
        let best = rms("pid").min(rms("pid-preview"));
        assert_eq!(cells[7], format!("{:.2}", best / rms("dismc")));
    }
}
