//! The open-loop experiments the rig is calibrated against (thesis Fig. 7, 11,
//! 14, 17), run on a preset. Their figures are quoted in the crate docs,
//! printed by `smartjoint calibration --json` ([`report`]) and checked by
//! tests; the preset is frozen once they match.

use crate::error::ModelError;
use crate::rig::{PlantParams, Rig};
use serde::Serialize;
use smartjoint_core::{ControllerParams, WireParams};

/// The current of the open-loop experiments (Fig. 11, 14, 17), A: the
/// nominal controller's saturation I_max (thesis §4.4.1: "saturation value is
/// selected based on the maximum current amount which can be given to the
/// actuators"), 1.105 A for Table 1. The thesis does not state the current.
pub fn experiment_current_a(wire: &WireParams<f64>) -> f64 {
    ControllerParams::for_wire(wire).max_current_a
}

/// Thesis Fig. 7: one SMA_B wire on the bench, heated slowly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SingleWireHeating {
    /// Wire temperature when the angle first exceeds 2 % of its final stroke, °C.
    pub onset_c: f64,
    /// Wire temperature at 90 % of the final stroke, °C.
    pub ninety_percent_c: f64,
    /// Final stroke, rad.
    pub stroke_rad: f64,
}

/// Heats the single-wire bench at `current_a` for `duration_s` and reads the curve.
pub fn single_wire_heating(
    params: PlantParams,
    current_a: f64,
    duration_s: f64,
) -> Result<SingleWireHeating, ModelError> {
    let mut rig = Rig::new(params)?;
    let mut curve = Vec::new();
    let steps = (duration_s / 0.05) as usize;
    for _ in 0..steps {
        rig.step(current_a, 0.0, 0.05)?;
        curve.push((rig.temperatures_c().0, rig.angle_rad()));
    }
    let stroke = curve.last().map_or(0.0, |c| c.1);
    let first_above = |fraction: f64| {
        curve
            .iter()
            .find(|c| c.1 > fraction * stroke)
            .map_or(f64::NAN, |c| c.0)
    };
    Ok(SingleWireHeating {
        onset_c: first_above(0.02),
        ninety_percent_c: first_above(0.9),
        stroke_rad: stroke,
    })
}

/// Thesis Fig. 11 (and Fig. 14): SMA_B for 5 s, 20 s wait, SMA_R for 5 s, 15 s wait.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointCycle {
    /// Angle after SMA_B's 5 s, rad.
    pub bent_rad: f64,
    /// Angle after the 20 s wait, rad.
    pub after_wait_rad: f64,
    /// Angle after SMA_R's 5 s, rad.
    pub reset_rad: f64,
    /// Angle after the last 15 s, rad.
    pub rest_rad: f64,
    /// Highest temperature of SMA_B while it heats, °C.
    pub active_peak_c: f64,
    /// Highest temperature of the idle SMA_R meanwhile, °C (heat exchange, Fig. 14).
    pub idle_peak_c: f64,
    /// Highest stress in either wire, Pa.
    pub peak_stress_pa: f64,
}

/// Runs the open-loop cycle at `current_a` on either wire.
pub fn joint_cycle(params: PlantParams, current_a: f64) -> Result<JointCycle, ModelError> {
    let mut rig = Rig::new(params)?;
    let mut peak_stress: f64 = 0.0;
    let mut active_peak: f64 = 0.0;
    let mut idle_peak: f64 = 0.0;
    let mut phase =
        |rig: &mut Rig, b: f64, r: f64, seconds: f64, track: bool| -> Result<f64, ModelError> {
            for _ in 0..(seconds / 0.05).round() as usize {
                rig.step(b, r, 0.05)?;
                let s = rig.state();
                peak_stress = peak_stress
                    .max(s.wire_b.stress_pa.abs())
                    .max(s.wire_r.stress_pa.abs());
                if track {
                    active_peak = active_peak.max(s.wire_b.temp_c);
                    idle_peak = idle_peak.max(s.wire_r.temp_c);
                }
            }
            Ok(rig.angle_rad())
        };
    let bent_rad = phase(&mut rig, current_a, 0.0, 5.0, true)?;
    let after_wait_rad = phase(&mut rig, 0.0, 0.0, 20.0, false)?;
    let reset_rad = phase(&mut rig, 0.0, current_a, 5.0, false)?;
    let rest_rad = phase(&mut rig, 0.0, 0.0, 15.0, false)?;
    Ok(JointCycle {
        bent_rad,
        after_wait_rad,
        reset_rad,
        rest_rad,
        active_peak_c: active_peak,
        idle_peak_c: idle_peak,
        peak_stress_pa: peak_stress,
    })
}

/// Thermal conductance through still air between two parallel wires of
/// `diameter_m` at centre spacing `spacing_m` over `length_m`, W/°C: the
/// conduction shape factor of two parallel cylinders in an infinite medium,
/// S = 2πL / arccosh((4w² − D₁² − D₂²)/(2D₁D₂)) (Incropera & DeWitt,
/// *Fundamentals of Heat and Mass Transfer*, Table 4.1), times k_air =
/// 0.026 W/(m·K) at 20–30 °C. A bound on the exchange term, not all of it:
/// conduction through the backbone adds to it, convection plumes either way.
/// NaN unless spacing > diameter > 0 and length > 0.
pub fn air_conductance_w_c(length_m: f64, diameter_m: f64, spacing_m: f64) -> f64 {
    const K_AIR_W_M_C: f64 = 0.026;
    if !(length_m > 0.0 && diameter_m > 0.0 && spacing_m > diameter_m) {
        return f64::NAN;
    }
    let d2 = diameter_m * diameter_m;
    let arg = (4.0 * spacing_m * spacing_m - 2.0 * d2) / (2.0 * d2);
    K_AIR_W_M_C * 2.0 * std::f64::consts::PI * length_m / arg.acosh()
}

/// Thesis Fig. 17, open loop: a reset against a hot and against a cooled SMA_B.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HotReset {
    /// Angle after SMA_R's 5 s started as the bend reached 40°, rad.
    pub hot_reset_rad: f64,
    /// SMA_B's temperature when that reset started, °C.
    pub hot_start_c: f64,
    /// Angle after the same reset started after a 20 s wait, rad.
    pub cooled_reset_rad: f64,
}

/// Bends the joint to 40° (SMA_B at `current_a`, then off), then heats SMA_R
/// at `current_a` for 5 s with SMA_B unpowered: at once, and after 20 s.
pub fn hot_antagonist_reset(params: PlantParams, current_a: f64) -> Result<HotReset, ModelError> {
    let bend = |rig: &mut Rig| -> Result<(), ModelError> {
        // At most 20 s: a plant that cannot bend 40° reports its reset from where it got.
        for _ in 0..400 {
            if rig.angle_rad() >= 40f64.to_radians() {
                break;
            }
            rig.step(current_a, 0.0, 0.05)?;
        }
        Ok(())
    };
    let mut hot = Rig::new(params)?;
    bend(&mut hot)?;
    let hot_start_c = hot.temperatures_c().0;
    hot.step(0.0, current_a, 5.0)?;
    let mut cooled = Rig::new(params)?;
    bend(&mut cooled)?;
    cooled.step(0.0, 0.0, 20.0)?;
    cooled.step(0.0, current_a, 5.0)?;
    Ok(HotReset {
        hot_reset_rad: hot.angle_rad(),
        hot_start_c,
        cooled_reset_rad: cooled.angle_rad(),
    })
}

/// Time for a wire heated to steady state at 0.9 A on the single-wire bench
/// to cool to 1/e of its rise above ambient, s (≈ m c_p/(h A_c) while it
/// stays austenitic; the A→M latent heat is released below M_s).
pub fn cooling_time_constant_s(params: PlantParams) -> Result<f64, ModelError> {
    let mut rig = Rig::new(params.single_wire_bench())?;
    rig.step(0.9, 0.0, 6.0)?;
    let ambient = params.wire.ambient_c;
    let rise = rig.temperatures_c().0 - ambient;
    let mut elapsed = 0.0;
    // Bounded: 1000 τ of Table 1 would be a broken plant.
    while rig.temperatures_c().0 - ambient > rise / std::f64::consts::E && elapsed < 3600.0 {
        rig.step(0.0, 0.0, 0.01)?;
        elapsed += 0.01;
    }
    Ok(elapsed)
}

/// Every open-loop figure the preset is fitted to, with the thesis'
/// statement for each in the field docs (`smartjoint calibration --json`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CalibrationReport {
    /// Current of the Fig. 11/14/17 experiments, A ([`experiment_current_a`]).
    pub experiment_current_a: f64,
    /// Fig. 7 (single wire, 0.8 A): motion starts near A_s = 35 °C.
    pub fig7_onset_c: f64,
    /// Fig. 7: most of the stroke is done near the stress-shifted A_f = 65 °C.
    pub fig7_90pct_c: f64,
    /// Fig. 7: the stroke, °.
    pub fig7_stroke_deg: f64,
    /// Fig. 11: SMA_B for 5 s bends the joint to about 60°.
    pub fig11_bend_deg_5s: f64,
    /// Fig. 11: the bend holds through the 20 s wait.
    pub fig11_after_wait_deg: f64,
    /// Fig. 11/13: SMA_R for 5 s resets the joint to straight.
    pub fig11_reset_deg: f64,
    /// Fig. 17: a reset from 40° against a still-hot SMA_B stops short (thesis ≈ 10°).
    pub fig17_hot_reset_deg: f64,
    /// SMA_B's temperature when that reset starts, °C.
    pub fig17_hot_start_c: f64,
    /// Fig. 17: the same reset after SMA_B has cooled reaches straight.
    pub fig17_cooled_reset_deg: f64,
    /// Fig. 14: the active wire's peak during its 5 s, °C.
    pub fig14_active_peak_c: f64,
    /// Fig. 14: the idle wire warms meanwhile, °C.
    pub fig14_idle_peak_c: f64,
    /// Cooling time constant of one wire, s (≈ m c_p/(h A_c)).
    pub cooling_tau_s: f64,
    /// Latent heat of the transformation, J/kg.
    pub latent_heat_j_kg: f64,
    /// Conductance between the wires, W/°C.
    pub heat_exchange_w_c: f64,
    /// Still-air conduction between the wires at 2 mm and 10 mm spacing, W/°C ([`air_conductance_w_c`]).
    pub air_conductance_2mm_10mm_w_c: [f64; 2],
}

/// Runs every calibration experiment on `joint` (the single-wire figures on
/// its [`PlantParams::single_wire_bench`]).
pub fn report(joint: PlantParams) -> Result<CalibrationReport, ModelError> {
    let current = experiment_current_a(&joint.wire);
    let fig7 = single_wire_heating(joint.single_wire_bench(), 0.8, 20.0)?;
    let cycle = joint_cycle(joint, current)?;
    let hot = hot_antagonist_reset(joint, current)?;
    let (l, d) = (joint.wire.length_m, joint.wire.diameter_m);
    Ok(CalibrationReport {
        experiment_current_a: current,
        fig7_onset_c: fig7.onset_c,
        fig7_90pct_c: fig7.ninety_percent_c,
        fig7_stroke_deg: fig7.stroke_rad.to_degrees(),
        fig11_bend_deg_5s: cycle.bent_rad.to_degrees(),
        fig11_after_wait_deg: cycle.after_wait_rad.to_degrees(),
        fig11_reset_deg: cycle.reset_rad.to_degrees(),
        fig17_hot_reset_deg: hot.hot_reset_rad.to_degrees(),
        fig17_hot_start_c: hot.hot_start_c,
        fig17_cooled_reset_deg: hot.cooled_reset_rad.to_degrees(),
        fig14_active_peak_c: cycle.active_peak_c,
        fig14_idle_peak_c: cycle.idle_peak_c,
        cooling_tau_s: cooling_time_constant_s(joint)?,
        latent_heat_j_kg: joint.material.latent_heat_j_kg,
        heat_exchange_w_c: joint.joint.heat_exchange_w_c,
        air_conductance_2mm_10mm_w_c: [
            air_conductance_w_c(l, d, 2e-3),
            air_conductance_w_c(l, d, 10e-3),
        ],
    })
}
