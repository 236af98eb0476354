//! The open-loop experiments the rig is calibrated against (thesis Fig. 7, 11, 14), run
//! on a preset. Their figures are quoted in the crate docs and checked by
//! tests; the preset is frozen once they match.

use crate::error::ModelError;
use crate::rig::{PlantParams, Rig};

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
