//! What the joint allows on `continuous-interlock` (the 0.04 Hz sine with the
//! 26 °C interlock), for comparison with the controller.
//!
//! A periodic schedule that reads the rig's *true* angle and the reference
//! ahead: in each half-cycle one wire runs bang-bang at I_max toward the
//! reference some time ahead plus a bias (never past a level), and stops
//! for good at a set phase. It keeps the controller's rules: one wire at a
//! time, I ≤ I_max, estimated and true temperatures below 90 °C, and the
//! interlock on the controller's own Joule estimate (the nominal Table 1
//! model fed with the supply's measured power), a wire heated only while
//! the other's estimate is at or below 26 °C. A coordinate search tunes its
//! ten parameters for the RMS error over the whole run.
//!
//! It is not a controller (it knows the true angle and is tuned on this very
//! run), so its number is a bound to compare with, not a result. It also
//! prints the DISMC's run and where, over the 25 s cycle, each loses its
//! squared error.
//!
//! `cargo run --release -p smartjoint-model --example interlock_schedule`
//! (≈ 10 s).

use smartjoint_core::{ControllerParams, ThermalModel};
use smartjoint_experiments::{metrics::metrics, scenario};
use smartjoint_model::{ModelError, Rig};

/// The reference's period, s (0.04 Hz), its trough at t = 0, its peak half a period later.
const PERIOD_S: f64 = 25.0;
/// Controller sample, s.
const TAU_S: f64 = 0.05;
/// The interlock threshold on the other wire's estimate, °C.
const INTERLOCK_C: f64 = 26.0;
/// Neither wire is heated from at or above this, estimated or true, °C: one
/// sample at I_max adds < 0.6 °C near 90 °C, so 90 °C is never passed.
const HEAT_BELOW_C: f64 = 89.4;

/// One wire's half-cycle: the times are s from the reference's trough (SMA_B)
/// or peak (SMA_R).
#[derive(Debug, Clone, Copy)]
struct HalfCycle {
    /// The wire may start (interlock permitting), s.
    start_s: f64,
    /// It heats while the angle is short of the reference this far ahead, s…
    lead_s: f64,
    /// …plus this bias in its direction, rad…
    bias_rad: f64,
    /// …and never past this angle, rad.
    limit_rad: f64,
    /// It stops for good, s.
    end_s: f64,
}

/// Squared error summed in ten bins of the cycle, and the RMS over the run.
struct Outcome {
    rms_rad: f64,
    bins_rad2: [f64; 10],
    peak_true_c: f64,
    peak_estimate_c: f64,
}

/// Squared error of (t, reference, angle) samples by cycle phase, skipping the
/// first cycle (it starts from a cold joint).
fn phase_bins(samples: impl Iterator<Item = (f64, f64)>) -> [f64; 10] {
    let mut bins = [0.0; 10];
    for (t, e) in samples.filter(|(t, _)| *t >= PERIOD_S) {
        let bin = ((t.rem_euclid(PERIOD_S) / (PERIOD_S / 10.0)) as usize).min(9);
        bins[bin] += e * e;
    }
    bins
}

fn run(bend: &HalfCycle, reset: &HalfCycle) -> Result<Outcome, ModelError> {
    let scen = scenario::by_name("continuous-interlock")?.ok_or(ModelError::Parameter {
        field: "scenario",
        reason: "continuous-interlock is missing",
    })?;
    let segment = &scen.segments[0];
    let reference = &segment.references[0];
    let mut rig = Rig::new(scen.plant)?;
    let max_current_a = ControllerParams::for_wire(&scen.controller_model).max_current_a;
    let thermal = ThermalModel::try_new(&scen.controller_model, TAU_S)?;
    let ambient_c = scen.controller_model.ambient_c;
    let (mut est_b_c, mut est_r_c) = (ambient_c, ambient_c);
    let samples = (segment.duration_s / TAU_S).round() as usize;
    let mut errors = Vec::with_capacity(samples);
    let (mut peak_true_c, mut peak_estimate_c) = (f64::MIN, f64::MIN);
    // Whether `x` (s into the cycle) lies in [start, end) of a window that may wrap.
    let within = |h: &HalfCycle, offset_s: f64, x: f64| {
        (x - h.start_s - offset_s).rem_euclid(PERIOD_S) < h.end_s - h.start_s
    };
    for k in 0..samples {
        let t = k as f64 * TAU_S;
        let theta = rig.angle_rad();
        errors.push((t, reference.at(t) - theta));
        let (true_b_c, true_r_c) = rig.temperatures_c();
        peak_true_c = peak_true_c.max(true_b_c).max(true_r_c);
        peak_estimate_c = peak_estimate_c.max(est_b_c).max(est_r_c);
        let phase = t.rem_euclid(PERIOD_S);
        let (mut i_b, mut i_r) = (0.0, 0.0);
        if within(bend, 0.0, phase) && est_r_c <= INTERLOCK_C {
            let aim = (reference.at(t + bend.lead_s) + bend.bias_rad).min(bend.limit_rad);
            if theta < aim && est_b_c < HEAT_BELOW_C && true_b_c < HEAT_BELOW_C {
                i_b = max_current_a;
            }
        } else if within(reset, PERIOD_S / 2.0, phase) && est_b_c <= INTERLOCK_C {
            let aim = (reference.at(t + reset.lead_s) - reset.bias_rad).max(reset.limit_rad);
            if theta > aim && est_r_c < HEAT_BELOW_C && true_r_c < HEAT_BELOW_C {
                i_r = max_current_a;
            }
        }
        // The supply's power readback, as the controller's estimator gets it.
        let (power_b_w, power_r_w) = rig.output_power_w(i_b, i_r);
        rig.step(i_b, i_r, TAU_S)?;
        est_b_c = thermal.next_with_power_c(est_b_c, power_b_w);
        est_r_c = thermal.next_with_power_c(est_r_c, power_r_w);
    }
    let sum: f64 = errors.iter().map(|(_, e)| e * e).sum();
    Ok(Outcome {
        rms_rad: (sum / samples as f64).sqrt(),
        bins_rad2: phase_bins(errors.into_iter()),
        peak_true_c,
        peak_estimate_c,
    })
}

/// The parameter `i` (0–9) of the two half-cycles, and its search scale.
fn parameter<'a>(b: &'a mut HalfCycle, r: &'a mut HalfCycle, i: usize) -> (&'a mut f64, f64) {
    let (h, j) = if i < 5 { (b, i) } else { (r, i - 5) };
    match j {
        0 => (&mut h.start_s, 1.0),
        1 => (&mut h.lead_s, 1.0),
        2 => (&mut h.bias_rad, 0.05),
        3 => (&mut h.limit_rad, 0.05),
        _ => (&mut h.end_s, 1.0),
    }
}

fn main() -> Result<(), ModelError> {
    let mut bend = HalfCycle {
        start_s: -3.0,
        lead_s: 1.0,
        bias_rad: 0.0,
        limit_rad: 0.75,
        end_s: 9.0,
    };
    let mut reset = HalfCycle {
        limit_rad: -0.1,
        ..bend
    };
    let mut best = run(&bend, &reset)?.rms_rad;
    for step in [1.0, 0.5, 0.25, 0.1] {
        let mut improved = true;
        while improved {
            improved = false;
            for i in 0..10 {
                for dir in [-1.0, 1.0] {
                    let (mut b, mut r) = (bend, reset);
                    let (value, scale) = parameter(&mut b, &mut r, i);
                    *value += dir * step * scale;
                    let rms = run(&b, &r)?.rms_rad;
                    if rms < best {
                        (best, bend, reset, improved) = (rms, b, r, true);
                    }
                }
            }
        }
    }
    let schedule = run(&bend, &reset)?;
    let scen = scenario::by_name("continuous-interlock")?.ok_or(ModelError::Parameter {
        field: "scenario",
        reason: "continuous-interlock is missing",
    })?;
    let dismc = scenario::run(&scen, ControllerParams::for_wire(&scen.controller_model), 1)?;
    let dismc_bins = phase_bins(
        dismc
            .samples
            .iter()
            .map(|s| (s.time_s, s.reference_rad - s.true_rad)),
    );
    println!("continuous-interlock, RMS of reference − true angle:");
    println!(
        "  full-knowledge schedule {:.4} rad (peaks: true {:.1} °C, estimate {:.1} °C)",
        schedule.rms_rad, schedule.peak_true_c, schedule.peak_estimate_c
    );
    println!(
        "  dismc                   {:.4} rad",
        metrics(&dismc).rms_error_rad
    );
    println!("  schedule SMA_B {bend:?}");
    println!("  schedule SMA_R {reset:?}");
    println!("squared error by phase of the cycle (trough at 0 s, cycles 2–4), rad²:");
    println!("  phase (s)    schedule   dismc");
    for (i, (s, d)) in schedule.bins_rad2.iter().zip(&dismc_bins).enumerate() {
        let from = i as f64 * PERIOD_S / 10.0;
        println!(
            "  {from:4.1}–{:4.1}    {s:7.3}  {d:7.3}",
            from + PERIOD_S / 10.0
        );
    }
    Ok(())
}
