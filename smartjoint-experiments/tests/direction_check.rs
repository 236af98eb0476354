//! The bench's wrong-direction check (`smartjoint_core::direction`) never
//! trips on a correct setup: every scenario, with the DISMC and the PID, with
//! its own sensor and with the EMT chain's noise and lost frames, on the
//! nominal plant and on plants drawn at spread 0.3. The runs are the rig's
//! real closed loops; the check reads only what the bench loop gives it (the
//! reference, the measured angle, the currents set).

use smartjoint_core::direction::{DirectionCheck, DirectionFault, DirectionParams};
use smartjoint_core::ControllerParams;
use smartjoint_experiments::robustness::draw;
use smartjoint_experiments::run::SensorKind;
use smartjoint_experiments::scenario::{self, ControllerKind, Scenario, ScenarioRun};

/// The first sample (time, joint, finding) at which the check trips, if any.
fn trips(run: &ScenarioRun, period_s: f64) -> Option<(f64, usize, Option<DirectionFault>)> {
    let check = DirectionCheck::new(DirectionParams::<f64>::default(), period_s).expect("valid");
    let mut checks = vec![check; run.joints];
    let found = run.samples.iter().enumerate().find_map(|(i, s)| {
        checks[s.joint]
            .update(
                s.reference_rad,
                s.measured_rad,
                s.current_b_a,
                s.current_r_a,
            )
            .then_some((i, s.time_s, s.joint))
    });
    found.map(|(_, t, j)| (t, j, checks[j].fault()))
}

/// Runs each part of `sc` as the bench would (one part, the plant from
/// rest) and checks it; returns the samples checked.
fn check(sc: &Scenario, kind: ControllerKind, seed: u64) -> usize {
    let period_s = sc
        .bench_controller()
        .expect("valid")
        .params()
        .sample_period_s;
    let mut samples = 0;
    for (i, segment) in sc.segments.iter().enumerate() {
        let mut part = sc.clone();
        part.segments = vec![segment.clone()];
        let r = scenario::run(
            &part,
            kind.params(ControllerParams::for_wire(&sc.controller_model)),
            seed,
        )
        .expect("runs");
        assert_eq!(
            trips(&r, period_s),
            None,
            "{} part {i} with {} (seed {seed}): the check tripped on a correct setup",
            sc.name,
            kind.name()
        );
        samples += r.samples.len();
    }
    samples
}

#[test]
fn a_correct_setup_never_trips_the_check() {
    let mut samples = 0;
    for sc in scenario::all().expect("scenarios") {
        for kind in ControllerKind::ALL {
            samples += check(&sc, kind, 1);
            let mut emt = sc.clone();
            emt.sensor = SensorKind::Emt;
            samples += check(&emt, kind, 2);
        }
    }
    println!("{samples} joint samples checked");
    assert!(samples > 100_000, "the scenarios ran: {samples}");
}

#[test]
fn drawn_plants_never_trip_the_check() {
    let mut samples = 0;
    for nominal in scenario::all().expect("scenarios") {
        for i in 0..8 {
            let mut sc = nominal.clone();
            sc.plant = draw(&nominal.plant, 0.3, 7, i);
            sc.sensor = SensorKind::Emt;
            for kind in [ControllerKind::Dismc, ControllerKind::Pid] {
                samples += check(&sc, kind, i);
            }
        }
    }
    println!("{samples} joint samples checked");
}
