//! The thesis experiments as named scenarios and the controllers
//! they are run with.

use crate::run::{
    run_loop, run_loop_reusing, JointReference, LoopSpec, Recording, RoomChange, Sample,
    SensorKind, Trace,
};
use crate::scenario_table::{Plant, Reference, Row, THESIS};
use smartjoint_core::{ControlLaw, ControllerParams, PidGains, Profile, WireParams};
use smartjoint_model::error::ModelError;
use smartjoint_model::rig::PlantParams;

/// The controllers compared on every scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[non_exhaustive]
pub enum ControllerKind {
    /// Our DISMC with every safeguard.
    Dismc,
    /// The same without the disturbance observer (thesis Fig. 10).
    DismcNoDob,
    /// Exactly the thesis' law: fixed saturation, no anti-windup, no T_max
    /// cap, no deadband or switch hysteresis.
    DismcThesis,
    /// The thesis' law without its observer: Fig. 10's other half (run by
    /// `simulate`, not in the suite's tables).
    DismcThesisNoDob,
    /// PID with model feed-forward on the same arbiter, without the preview.
    Pid,
    /// The same PID with the DISMC's preview (pre-cooling, pre-heating,
    /// interlock scheduling): what the sliding surface and observer add on
    /// their own is `dismc` against this.
    PidPreview,
}

impl ControllerKind {
    /// Every kind, in report order.
    pub const ALL: [Self; 5] = [
        Self::Dismc,
        Self::DismcNoDob,
        Self::DismcThesis,
        Self::Pid,
        Self::PidPreview,
    ];

    /// The name used on the command line and in file names.
    pub fn name(self) -> &'static str {
        match self {
            Self::Dismc => "dismc",
            Self::DismcNoDob => "dismc-no-dob",
            Self::DismcThesis => "dismc-thesis",
            Self::DismcThesisNoDob => "dismc-thesis-no-dob",
            Self::Pid => "pid",
            Self::PidPreview => "pid-preview",
        }
    }

    /// Every kind a name selects: [`ControllerKind::ALL`] and the ones only
    /// `simulate` runs.
    pub const NAMED: [Self; 6] = [
        Self::Dismc,
        Self::DismcNoDob,
        Self::DismcThesis,
        Self::DismcThesisNoDob,
        Self::Pid,
        Self::PidPreview,
    ];

    /// Parses a name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::NAMED.into_iter().find(|k| k.name() == name)
    }

    /// The controller parameters of this kind on top of `base` (the
    /// scenario's interlock setting is applied by the caller). A `base`
    /// whose law is already the PID (a tuned controller file) keeps its
    /// gains for `pid` and `pid-preview`; any other base gets the tuned gains
    /// of its kind ([`PidGains::tuned_without_preview`], [`PidGains::tuned_with_preview`]
    /// and its preheat).
    pub fn params(self, base: ControllerParams<f64>) -> ControllerParams<f64> {
        // A PID file keeps its own gains; otherwise the tuned ones of each kind.
        let pid = |gains: PidGains<f64>| match base.law {
            ControlLaw::Pid(_) => base,
            _ => base.pid(gains),
        };
        match self {
            Self::Dismc => base,
            Self::DismcNoDob => ControllerParams {
                dob_enabled: false,
                ..base
            },
            Self::DismcThesis => base.thesis_literal(),
            Self::DismcThesisNoDob => ControllerParams {
                dob_enabled: false,
                ..base.thesis_literal()
            },
            Self::Pid => ControllerParams {
                preview: None,
                ..pid(PidGains::tuned_without_preview())
            },
            Self::PidPreview => match base.law {
                ControlLaw::Pid(_) => base,
                // The tuned gains with the preheat they were tuned with.
                _ => {
                    let mut p = base.pid(PidGains::tuned_with_preview());
                    if let Some(preview) = p.preview.as_mut() {
                        preview.preheat_c = preview
                            .preheat_c
                            .map(|t| t + smartjoint_core::PID_PREVIEW_PREHEAT_ABOVE_DEFAULT_C);
                    }
                    p
                }
            },
        }
    }

    /// Whether this kind runs the PID law.
    pub fn is_pid(self) -> bool {
        matches!(self, Self::Pid | Self::PidPreview)
    }

    /// Whether `base` (a controller file) runs as this kind under its label:
    /// a file whose law is the PID does only as `pid` or `pid-preview` (as a
    /// DISMC kind it would run the PID under the DISMC's name).
    pub fn fits(self, base: &ControllerParams<f64>) -> bool {
        self.is_pid() || !matches!(base.law, ControlLaw::Pid(_))
    }
}

/// One part of a scenario: a fresh rig from rest (the thesis let the wires
/// cool fully between such tests).
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// One reference per joint.
    pub references: Vec<JointReference>,
    /// Length, s.
    pub duration_s: f64,
    /// Windows (start, end) in segment time over which the steady-state error is averaged.
    pub steady_windows_s: Vec<(f64, f64)>,
    /// Changes of the room during the part (segment time), the controller not told.
    pub room_changes: Vec<RoomChange>,
}

/// A named thesis experiment.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Name (file names, command line).
    pub name: String,
    /// What it reproduces.
    pub description: &'static str,
    /// The simulated plant of every joint (what the rig runs; the controller never sees it).
    pub plant: PlantParams,
    /// The wire the controller is designed on: its own nominal model (thesis
    /// Table 1 for every scenario). Changing `plant` (a parameter file, a
    /// robustness draw) leaves it alone.
    pub controller_model: WireParams<f64>,
    /// Number of joints in series.
    pub joints: usize,
    /// Feedback sensor.
    pub sensor: SensorKind,
    /// The interlock on or off (at the controller's threshold: 26 °C for Table 1).
    pub interlock: bool,
    /// Whether the controller's preview may act: off on the single-wire
    /// bench in the thesis table (its entries predate the single-wire rule
    /// of the controller, which pre-heats SMA_B only to A_s when there is no
    /// SMA_R; `simulate single-staircase --preview on` shows it).
    pub preview: bool,
    /// Consecutive parts, each from rest.
    pub segments: Vec<Segment>,
    /// The thesis' figure number.
    pub thesis_figure: Option<&'static str>,
    /// The thesis' number for it, rad.
    pub thesis_value_rad: Option<f64>,
    /// Which of our metrics the thesis' number compares with.
    pub thesis_metric: ThesisMetric,
    /// A held-out reference (issue 31): no shipped parameter was tuned on
    /// it; `report.md` gives it its own table.
    pub held_out: bool,
}

impl Scenario {
    /// `params` with the scenario's interlock — off, or on at the given
    /// threshold (the default one when `params` has none) — and without the
    /// preview where the scenario has no antagonist.
    pub fn with_settings(&self, params: ControllerParams<f64>) -> ControllerParams<f64> {
        let default = ControllerParams::for_wire(&self.controller_model).interlock_threshold_c;
        ControllerParams {
            interlock_threshold_c: if self.interlock {
                params.interlock_threshold_c.or(default)
            } else {
                None
            },
            preview: params.preview.filter(|_| self.preview),
            // The bench's wiring (whether an SMA_R is connected), which its
            // user knows, not a parameter of the plant's physics.
            resetting_wire: params.resetting_wire && self.plant.joint.resetting_wire,
            ..params
        }
    }

    /// Runs the scenario on `plant` (a parameter file's) instead of its own,
    /// keeping the scenario's mechanics: the single-wire bench stays one, and
    /// the hard stop stays where the scenario puts it.
    pub fn set_plant(&mut self, mut plant: PlantParams) {
        if !self.plant.joint.resetting_wire {
            plant = plant.single_wire_bench();
        }
        plant.joint.hard_stop_rad = self.plant.joint.hard_stop_rad;
        self.plant = plant;
    }

    /// The controller the bench runs for this scenario: the default tuning on
    /// the controller's own model, with the scenario's interlock (and preview).
    pub fn bench_controller(&self) -> Result<smartjoint_core::JointConfig<f64>, ModelError> {
        let params = self.with_settings(ControllerParams::for_wire(&self.controller_model));
        Ok(smartjoint_core::JointConfig::try_new(
            self.controller_model,
            params,
        )?)
    }
}

/// The metric the thesis quotes for a scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum ThesisMetric {
    /// RMS tracking error.
    Rms,
    /// Mean steady-state error.
    SteadyState,
    /// Only a qualitative result.
    Qualitative,
}

/// Degrees to rad.
fn deg(d: f64) -> f64 {
    d.to_radians()
}

/// Levels in degrees, each `dwell_s`, with the steady windows at the end of each.
fn levels_segment(levels_deg: &[f64], dwell_s: f64) -> Result<Segment, ModelError> {
    let rad: Vec<f64> = levels_deg.iter().map(|d| deg(*d)).collect();
    let profile = Profile::levels(&rad, dwell_s)?;
    let n = levels_deg.len() as f64;
    Ok(Segment {
        references: vec![JointReference {
            profile,
            delay_s: 0.0,
        }],
        duration_s: n * dwell_s,
        steady_windows_s: (0..levels_deg.len())
            .map(|i| ((i as f64 + 1.0) * dwell_s - 5.0, (i as f64 + 1.0) * dwell_s))
            .collect(),
        room_changes: vec![],
    })
}

/// θ_r = 20°·(1 − cos 2πFt) for 4 periods.
fn sine_segment(freq_hz: f64) -> Result<Segment, ModelError> {
    let a = deg(20.0);
    Ok(Segment {
        references: vec![JointReference {
            profile: Profile::sine(a, a, freq_hz, -std::f64::consts::FRAC_PI_2)?,
            delay_s: 0.0,
        }],
        duration_s: 4.0 / freq_hz,
        steady_windows_s: vec![],
        room_changes: vec![],
    })
}

/// The sine frequencies of thesis Fig. 19–20, Hz.
pub const SINE_FREQUENCIES_HZ: [f64; 7] = [0.028, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08];

/// Every thesis experiment (Fig. 10–27) plus the obstacle, in report
/// order, built from the table of `scenario_table` (the list is data).
pub fn all() -> Result<Vec<Scenario>, ModelError> {
    THESIS.iter().map(build).collect()
}

/// One row of the table as a scenario.
fn build(row: &Row) -> Result<Scenario, ModelError> {
    let joint = PlantParams::thesis_joint();
    let plant = match row.plant {
        Plant::Joint => joint,
        Plant::SingleWire => PlantParams::thesis_single_wire(),
        Plant::HardStop(at_deg) => {
            let mut blocked = joint;
            blocked.joint.hard_stop_rad = Some(deg(at_deg));
            blocked
        }
        Plant::WarmRoom(offset_c) => {
            let mut warm = joint;
            warm.wire.ambient_c += offset_c;
            warm
        }
    };
    let mut segments = segments(row.reference, row.joints)?;
    if let Some(change) = row.room_change {
        for s in &mut segments {
            s.room_changes.push(change);
        }
    }
    Ok(Scenario {
        name: row.name.to_string(),
        description: row.description,
        plant,
        // The controller is designed on the thesis' Table 1 wire whatever the plant.
        controller_model: joint.wire,
        joints: row.joints,
        sensor: row.sensor,
        interlock: row.interlock,
        preview: row.preview,
        segments,
        thesis_figure: row.thesis_figure,
        thesis_value_rad: row.thesis_value_rad,
        thesis_metric: row.thesis_metric,
        held_out: row.held_out,
    })
}

/// A row's reference as the scenario's parts (`joints` in series).
fn segments(reference: Reference, joints: usize) -> Result<Vec<Segment>, ModelError> {
    Ok(match reference {
        Reference::Levels {
            levels_deg,
            dwell_s,
        } => vec![levels_segment(levels_deg, dwell_s)?],
        Reference::EachLevel {
            levels_deg,
            dwell_s,
            back_to_zero,
        } => levels_deg
            .iter()
            .map(|&l| {
                if !back_to_zero {
                    return levels_segment(&[l], dwell_s);
                }
                let mut s = levels_segment(&[l, 0.0], dwell_s)?;
                s.steady_windows_s = vec![(2.0 * dwell_s - 5.0, 2.0 * dwell_s)];
                Ok(s)
            })
            .collect::<Result<_, ModelError>>()?,
        Reference::Sine { freq_hz } => vec![sine_segment(freq_hz)?],
        Reference::Wave {
            mean_deg,
            swing_deg,
            freq_hz,
            periods,
        } => vec![Segment {
            references: vec![JointReference {
                profile: Profile::sine(
                    deg(mean_deg),
                    deg(swing_deg),
                    freq_hz,
                    -std::f64::consts::FRAC_PI_2,
                )?,
                delay_s: 0.0,
            }],
            duration_s: periods / freq_hz,
            steady_windows_s: vec![],
            room_changes: vec![],
        }],
        Reference::Chain {
            levels_deg,
            dwell_s,
            delay_s,
            duration_s,
        } => {
            let rad: Vec<f64> = levels_deg.iter().map(|d| deg(*d)).collect();
            let steps = Profile::levels(&rad, dwell_s)?;
            vec![Segment {
                references: (0..joints)
                    .map(|j| JointReference {
                        profile: steps.clone(),
                        delay_s: j as f64 * delay_s,
                    })
                    .collect(),
                duration_s,
                steady_windows_s: vec![],
                room_changes: vec![],
            }]
        }
    })
}

/// The thesis' second joint figure (Fig. 27, joint 2), rad.
pub const THESIS_TWO_JOINTS_SECOND_RAD: f64 = 0.03665;

/// Looks a scenario up by name.
pub fn by_name(name: &str) -> Result<Option<Scenario>, ModelError> {
    Ok(all()?.into_iter().find(|s| s.name == name))
}

/// A scenario's run: the concatenated trace of its segments.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioRun {
    /// Every sample; segment times are offset so that time increases.
    pub samples: Vec<Sample>,
    /// Joints.
    pub joints: usize,
    /// Energy, J.
    pub energy_j: f64,
    /// Steady windows in run time.
    pub steady_windows_s: Vec<(f64, f64)>,
    /// The controller's T_max cap, °C (`None` when it ran without one):
    /// what the true wire temperature is judged against.
    pub t_max_c: Option<f64>,
    /// The interlock's threshold, °C (`None` when it was off).
    pub interlock_c: Option<f64>,
}

/// Runs `scenario` with the controller parameters `controller` (its
/// interlock is set from the scenario) and the given seed.
pub fn run(
    scenario: &Scenario,
    controller: ControllerParams<f64>,
    seed: u64,
) -> Result<ScenarioRun, ModelError> {
    Ok(run_segments(scenario, controller, seed, None, false)?.0)
}

/// [`run`], also returning the run's recording (one [`Recording`] per
/// segment), and reusing `base`, the recording of a run of the same scenario
/// and seed with other controller parameters: see [`run_loop_reusing`]. The
/// run is identical to [`run`]'s; what `base` saves is the rig's steps for
/// as long as the two controllers set the same currents.
pub fn run_reusing(
    scenario: &Scenario,
    controller: ControllerParams<f64>,
    seed: u64,
    base: Option<&[Recording]>,
) -> Result<(ScenarioRun, Vec<Recording>), ModelError> {
    run_segments(scenario, controller, seed, base, true)
}

fn run_segments(
    scenario: &Scenario,
    controller: ControllerParams<f64>,
    seed: u64,
    base: Option<&[Recording]>,
    record: bool,
) -> Result<(ScenarioRun, Vec<Recording>), ModelError> {
    let controller = scenario.with_settings(controller);
    let mut out = ScenarioRun {
        samples: Vec::new(),
        joints: scenario.joints,
        energy_j: 0.0,
        steady_windows_s: Vec::new(),
        t_max_c: controller.max_temperature_c,
        interlock_c: controller.interlock_threshold_c,
    };
    let mut recordings = Vec::new();
    let mut offset = 0.0;
    for (i, seg) in scenario.segments.iter().enumerate() {
        let spec = LoopSpec {
            plants: vec![scenario.plant; scenario.joints],
            references: seg.references.clone(),
            controller_model: scenario.controller_model,
            controller,
            sensor: scenario.sensor,
            duration_s: seg.duration_s,
            seed: seed.wrapping_add(i as u64),
            room_changes: seg.room_changes.clone(),
        };
        let trace: Trace = if record {
            let (trace, recording) = run_loop_reusing(&spec, base.and_then(|b| b.get(i)))?;
            recordings.push(recording);
            trace
        } else {
            run_loop(&spec)?
        };
        out.samples
            .extend(trace.samples.into_iter().map(|s| Sample {
                time_s: s.time_s + offset,
                ..s
            }));
        out.steady_windows_s.extend(
            seg.steady_windows_s
                .iter()
                .map(|(a, b)| (a + offset, b + offset)),
        );
        out.energy_j += trace.energy_j;
        offset += seg.duration_s;
    }
    Ok((out, recordings))
}
