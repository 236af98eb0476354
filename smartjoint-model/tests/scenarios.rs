//! The thesis scenarios on the rig: the closed-loop effects the thesis reports.

use smartjoint_core::{ControllerParams, Mode};
use smartjoint_model::metrics::metrics;
use smartjoint_model::scenario::{self, ControllerKind};

fn run(
    name: &str,
    kind: ControllerKind,
    interlock: Option<bool>,
) -> (
    smartjoint_model::scenario::ScenarioRun,
    smartjoint_model::metrics::Metrics,
) {
    let mut sc = scenario::by_name(name)
        .expect("scenarios build")
        .expect("scenario exists");
    if let Some(i) = interlock {
        sc.interlock = i;
    }
    let r = scenario::run(
        &sc,
        kind.params(ControllerParams::for_wire(&sc.controller_model)),
        1,
    )
    .expect("runs");
    let m = metrics(&r);
    (r, m)
}

#[test]
fn every_scenario_of_the_issue_exists() {
    let names: Vec<String> = scenario::all()
        .expect("builds")
        .into_iter()
        .map(|s| s.name)
        .collect();
    for n in [
        "single-staircase",
        "bend-levels",
        "reset-levels",
        "joint-steps",
        "large-steps",
        "sine-0.028",
        "sine-0.03",
        "sine-0.04",
        "sine-0.05",
        "sine-0.06",
        "sine-0.07",
        "sine-0.08",
        "continuous-interlock",
        "two-joints",
        "obstacle",
    ] {
        assert!(names.iter().any(|x| x == n), "missing {n}");
    }
}

/// Thesis Fig. 10: without the observer a steady-state error remains.
#[test]
fn the_observer_removes_the_steady_state_error_of_the_single_wire() {
    let (_, with) = run("single-staircase", ControllerKind::Dismc, None);
    let (_, without) = run("single-staircase", ControllerKind::DismcNoDob, None);
    let (w, wo) = (
        with.steady_state_error_rad.expect("levels"),
        without.steady_state_error_rad.expect("levels"),
    );
    println!("steady-state error with DOB {w:.4} rad, without {wo:.4} rad");
    assert!(wo > 3.0 * w, "with {w}, without {wo}");
}

/// Thesis Fig. 17: without the interlock the thesis' law heats both wires
/// at once (co-contraction at high stress); the 26 °C interlock prevents it.
#[test]
fn the_interlock_prevents_co_contraction_on_large_steps() {
    let both_hot_s = |r: &smartjoint_model::scenario::ScenarioRun| {
        r.samples
            .iter()
            .filter(|s| s.temp_b_c > 35.0 && s.temp_r_c > 35.0)
            .count() as f64
            * 0.05
    };
    let (off, m_off) = run("large-steps", ControllerKind::DismcThesis, Some(false));
    let (on, m_on) = run("large-steps", ControllerKind::DismcThesis, Some(true));
    let (t_off, t_on) = (both_hot_s(&off), both_hot_s(&on));
    println!("both wires above A_s: {t_off:.1} s without the interlock, {t_on:.1} s with; max T {:.0} / {:.0} °C", m_off.max_temperature_c, m_on.max_temperature_c);
    assert!(t_off > 20.0, "{t_off} s");
    assert!(t_on < 0.1 * t_off, "{t_on} s");
}

/// An obstacle at 20°: the stall fault trips, outputs go off, no wire passes T_max.
#[test]
fn an_obstacle_trips_the_stall_fault() {
    let (r, m) = run("obstacle", ControllerKind::Dismc, None);
    assert_eq!(m.faults, vec!["stall".to_string()]);
    let first = r
        .samples
        .iter()
        .position(|s| matches!(s.mode, Mode::Fault(_)))
        .expect("faulted");
    assert!(r.samples[first..]
        .iter()
        .all(|s| s.current_b_a == 0.0 && s.current_r_a == 0.0));
    assert!(m.max_temperature_c <= 90.0, "{} °C", m.max_temperature_c);
    // It trips within the stall time (4 s) after the joint reaches the stop (≈3 s).
    assert!(
        r.samples[first].time_s < 10.0,
        "tripped at {} s",
        r.samples[first].time_s
    );
}

#[test]
fn runs_are_reproducible_for_a_seed_and_differ_across_seeds() {
    let sc = scenario::by_name("two-joints")
        .expect("builds")
        .expect("exists");
    let p = ControllerParams::for_wire(&sc.controller_model);
    let a = scenario::run(&sc, p, 7).expect("runs");
    let b = scenario::run(&sc, p, 7).expect("runs");
    let c = scenario::run(&sc, p, 8).expect("runs");
    assert_eq!(a, b);
    assert_ne!(a.samples, c.samples);
    // EMT feedback: some frames are missing, and the controller rides them out.
    assert!(a.samples.iter().any(|s| s.measured_rad.is_none()));
    assert!(a.samples.iter().all(|s| !matches!(s.mode, Mode::Fault(_))));
}
