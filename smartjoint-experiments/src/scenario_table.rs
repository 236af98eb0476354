//! The thesis experiments as data: one row per scenario, in report order
//! (Fig. 10–27 and the obstacle). [`crate::scenario::all`] turns each row
//! into a [`crate::scenario::Scenario`]; nothing else about a scenario is code.

use crate::run::{RoomChange, SensorKind};
use crate::scenario::ThesisMetric;

/// The simulated plant a row runs on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Plant {
    /// The thesis joint (`PlantParams::thesis_joint`).
    Joint,
    /// The single SMA_B wire bench (`PlantParams::thesis_single_wire`).
    SingleWire,
    /// The joint with a hard stop at this angle, °.
    HardStop(f64),
    /// The joint in a room this much warmer than the controller's model, °C.
    WarmRoom(f64),
}

/// A row's reference, in degrees and seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Reference {
    /// One part: the levels in turn, each held `dwell_s`; the steady-state
    /// error over the last 5 s of each.
    Levels {
        levels_deg: &'static [f64],
        dwell_s: f64,
    },
    /// One part per level, each from rest: the level held `dwell_s`, then,
    /// with `back_to_zero`, 0° for as long (the steady window the last 5 s).
    EachLevel {
        levels_deg: &'static [f64],
        dwell_s: f64,
        back_to_zero: bool,
    },
    /// θ_r = 20°·(1 − cos 2πFt) for 4 periods.
    Sine { freq_hz: f64 },
    /// θ_r = mean − swing·cos 2πFt, degrees, for `periods` periods.
    Wave {
        mean_deg: f64,
        swing_deg: f64,
        freq_hz: f64,
        periods: f64,
    },
    /// Every joint the same levels, joint j `j × delay_s` behind, for `duration_s`.
    Chain {
        levels_deg: &'static [f64],
        dwell_s: f64,
        delay_s: f64,
        duration_s: f64,
    },
}

/// One scenario as data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Row {
    pub name: &'static str,
    pub description: &'static str,
    pub plant: Plant,
    pub joints: usize,
    pub sensor: SensorKind,
    pub interlock: bool,
    pub preview: bool,
    pub reference: Reference,
    pub thesis_figure: Option<&'static str>,
    pub thesis_value_rad: Option<f64>,
    pub thesis_metric: ThesisMetric,
    /// The room changing during the run (the controller not told).
    pub room_change: Option<RoomChange>,
    /// A held-out reference (issue 31): no shipped parameter was tuned on
    /// it; reported in its own table.
    pub held_out: bool,
}

/// The defaults most rows share: the thesis joint, one joint, the encoder,
/// the preview allowed, no thesis figure.
const BASE: Row = Row {
    name: "",
    description: "",
    plant: Plant::Joint,
    joints: 1,
    sensor: SensorKind::Encoder,
    interlock: true,
    preview: true,
    reference: Reference::Sine { freq_hz: 0.04 },
    thesis_figure: None,
    thesis_value_rad: None,
    thesis_metric: ThesisMetric::Qualitative,
    room_change: None,
    held_out: false,
};

const SINE_DESCRIPTION: &str = "sine 20°(1 − cos 2πFt), 4 periods, no interlock";

/// A row of the Fig. 19–20 sweep at `freq_hz`.
const fn sine(name: &'static str, freq_hz: f64) -> Row {
    Row {
        name,
        description: SINE_DESCRIPTION,
        interlock: false,
        reference: Reference::Sine { freq_hz },
        thesis_figure: Some("Fig. 19–20"),
        ..BASE
    }
}

/// The room changes of issue 30: cooling that changes under a running joint.
const ROOM_DESCRIPTION_FAN_ON: &str =
    "the 0.04 Hz sine, no interlock; a fan switched on at 30 s: h × 1.5 (the controller not told)";
const ROOM_DESCRIPTION_FAN_OFF: &str =
    "the 0.04 Hz sine, no interlock; a draught that stops at 30 s: h × 0.6 (the controller not told)";
const ROOM_DESCRIPTION_WARM: &str =
    "the 0.04 Hz sine, no interlock, in a room 5 °C warmer than the controller's model";

/// Every scenario, in report order.
pub(crate) const THESIS: [Row; 24] = [
    Row {
        name: "single-staircase",
        description: "single SMA_B wire, staircase 0→10→20→30→40°, with and without DOB",
        plant: Plant::SingleWire,
        preview: false,
        reference: Reference::Levels {
            levels_deg: &[0.0, 10.0, 20.0, 30.0, 40.0],
            dwell_s: 20.0,
        },
        thesis_figure: Some("Fig. 10"),
        ..BASE
    },
    Row {
        name: "bend-levels",
        description: "SMA_B in the joint from 0 to each of 10, 20, 30, 40°, cooling fully between",
        reference: Reference::EachLevel {
            levels_deg: &[10.0, 20.0, 30.0, 40.0],
            dwell_s: 20.0,
            back_to_zero: false,
        },
        thesis_figure: Some("Fig. 12"),
        thesis_value_rad: Some(0.0069),
        thesis_metric: ThesisMetric::SteadyState,
        ..BASE
    },
    Row {
        name: "reset-levels",
        description: "SMA_R resets the joint to 0 from each of 10, 20, 30, 40° (bent first by SMA_B)",
        reference: Reference::EachLevel {
            levels_deg: &[10.0, 20.0, 30.0, 40.0],
            dwell_s: 25.0,
            back_to_zero: true,
        },
        thesis_figure: Some("Fig. 13"),
        thesis_value_rad: Some(0.0095),
        thesis_metric: ThesisMetric::SteadyState,
        ..BASE
    },
    Row {
        name: "joint-steps",
        description: "joint, incremental/decremental steps 0,10,20,30,20,10,0°",
        interlock: false,
        reference: Reference::Levels {
            levels_deg: &[0.0, 10.0, 20.0, 30.0, 20.0, 10.0, 0.0],
            dwell_s: 20.0,
        },
        thesis_figure: Some("Fig. 16"),
        thesis_value_rad: Some(0.087),
        thesis_metric: ThesisMetric::Rms,
        ..BASE
    },
    Row {
        name: "large-steps",
        description: "joint, large steps 20,0,40,0,20,60,30,20,10° without the interlock",
        interlock: false,
        reference: Reference::Levels {
            levels_deg: &[20.0, 0.0, 40.0, 0.0, 20.0, 60.0, 30.0, 20.0, 10.0],
            dwell_s: 20.0,
        },
        thesis_figure: Some("Fig. 17"),
        ..BASE
    },
    sine("sine-0.028", 0.028),
    sine("sine-0.03", 0.03),
    Row {
        thesis_value_rad: Some(0.0112),
        thesis_metric: ThesisMetric::Rms,
        ..sine("sine-0.04", 0.04)
    },
    sine("sine-0.05", 0.05),
    sine("sine-0.06", 0.06),
    sine("sine-0.07", 0.07),
    sine("sine-0.08", 0.08),
    Row {
        name: "sine-0.04-fan-on",
        description: ROOM_DESCRIPTION_FAN_ON,
        room_change: Some(RoomChange {
            at_s: 30.0,
            convection_factor: 1.5,
            ambient_offset_c: 0.0,
        }),
        thesis_figure: None,
        ..sine("sine-0.04-fan-on", 0.04)
    },
    Row {
        name: "sine-0.04-fan-off",
        description: ROOM_DESCRIPTION_FAN_OFF,
        room_change: Some(RoomChange {
            at_s: 30.0,
            convection_factor: 0.6,
            ambient_offset_c: 0.0,
        }),
        thesis_figure: None,
        ..sine("sine-0.04-fan-off", 0.04)
    },
    Row {
        name: "sine-0.04-warm-room",
        description: ROOM_DESCRIPTION_WARM,
        plant: Plant::WarmRoom(5.0),
        thesis_figure: None,
        ..sine("sine-0.04-warm-room", 0.04)
    },
    Row {
        name: "continuous-interlock",
        description: "the 0.04 Hz sine with the 26 °C interlock",
        reference: Reference::Sine { freq_hz: 0.04 },
        thesis_figure: Some("Fig. 25"),
        ..BASE
    },
    Row {
        name: "two-joints",
        description: "two joints in series, 0→30→0° steps of 25 s, joint 2 a quarter period behind, three EMT sensors",
        joints: 2,
        sensor: SensorKind::Emt,
        reference: Reference::Chain {
            levels_deg: &[0.0, 30.0, 0.0, 30.0, 0.0],
            dwell_s: 25.0,
            delay_s: 12.5,
            duration_s: 137.5,
        },
        thesis_figure: Some("Fig. 27"),
        thesis_value_rad: Some(0.0851),
        thesis_metric: ThesisMetric::Rms,
        ..BASE
    },
    // Held out (issue 31): references and rooms no shipped parameter was
    // tuned on — other frequencies, amplitudes and offsets, irregular levels
    // and dwell times, a colder room, the interlock on a slow sine. The
    // levels and dwell times of `held-levels` were written once by hand to be
    // irregular, not chosen from any run.
    Row {
        name: "held-sine-small",
        description: "held out: a small sine 8°(1 − cos 2πFt) at 0.035 Hz, 4 periods, no interlock",
        interlock: false,
        reference: Reference::Wave {
            mean_deg: 8.0,
            swing_deg: 8.0,
            freq_hz: 0.035,
            periods: 4.0,
        },
        held_out: true,
        ..BASE
    },
    Row {
        name: "held-sine-offset",
        description: "held out: 35° ± 15° at 0.045 Hz (offset from the straight joint), 4 periods, no interlock",
        interlock: false,
        reference: Reference::Wave {
            mean_deg: 35.0,
            swing_deg: 15.0,
            freq_hz: 0.045,
            periods: 4.0,
        },
        held_out: true,
        ..BASE
    },
    Row {
        name: "held-sine-fast",
        description: "held out: 15°(1 − cos 2πFt) at 0.1 Hz, faster than the sweep, 6 periods, no interlock",
        interlock: false,
        reference: Reference::Wave {
            mean_deg: 15.0,
            swing_deg: 15.0,
            freq_hz: 0.1,
            periods: 6.0,
        },
        held_out: true,
        ..BASE
    },
    Row {
        name: "held-levels",
        description: "held out: irregular levels 12, 41, 7, 33, 52, 19, 0° held 9 s each, no interlock",
        interlock: false,
        reference: Reference::Levels {
            levels_deg: &[12.0, 41.0, 7.0, 33.0, 52.0, 19.0, 0.0],
            dwell_s: 9.0,
        },
        held_out: true,
        ..BASE
    },
    Row {
        name: "held-sine-cold-room",
        description: "held out: the 0.04 Hz sine, no interlock, in a room 8 °C colder than the controller's model",
        interlock: false,
        plant: Plant::WarmRoom(-8.0),
        reference: Reference::Sine { freq_hz: 0.04 },
        held_out: true,
        ..BASE
    },
    Row {
        name: "held-interlock-slow",
        description: "held out: 20°(1 − cos 2πFt) at 0.02 Hz with the 26 °C interlock, 2 periods",
        reference: Reference::Wave {
            mean_deg: 20.0,
            swing_deg: 20.0,
            freq_hz: 0.02,
            periods: 2.0,
        },
        held_out: true,
        ..BASE
    },
    Row {
        name: "obstacle",
        description: "hard stop at 20° while the reference asks for 40°: the stall fault must trip",
        plant: Plant::HardStop(20.0),
        reference: Reference::Levels {
            levels_deg: &[40.0],
            dwell_s: 30.0,
        },
        ..BASE
    },
];

#[cfg(test)]
mod tests {
    use super::{Reference, THESIS};
    use crate::scenario::SINE_FREQUENCIES_HZ;

    #[test]
    fn names_are_unique_and_the_sine_sweep_is_whole() {
        for (i, row) in THESIS.iter().enumerate() {
            assert!(
                THESIS[..i].iter().all(|r| r.name != row.name),
                "{} twice",
                row.name
            );
        }
        // Held-out rows are named so, and none is a training run of the tuner.
        for row in THESIS.iter().filter(|r| r.held_out) {
            assert!(row.name.starts_with("held-"), "{}", row.name);
            assert!(row.thesis_figure.is_none());
            assert!(!crate::tune::DEFAULT_TRAINING.contains(&row.name));
        }
        // The report's Fig. 19–20 table looks the sweep up as `sine-{f}`.
        for f in SINE_FREQUENCIES_HZ {
            let name = format!("sine-{f}");
            let row = THESIS.iter().find(|r| r.name == name).expect(&name);
            assert_eq!(row.reference, Reference::Sine { freq_hz: f });
        }
    }
}
