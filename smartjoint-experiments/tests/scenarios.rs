//! The thesis scenarios on the rig: the closed-loop effects the thesis reports.

use smartjoint_core::{ControllerParams, Mode};
use smartjoint_experiments::metrics::metrics;
use smartjoint_experiments::scenario::{self, ControllerKind};

/// The scenario of that name (the test fails if there is none).
fn named(name: &str) -> smartjoint_experiments::scenario::Scenario {
    scenario::by_name(name)
        .expect("scenarios build")
        .expect("scenario exists")
}

fn run(
    name: &str,
    kind: ControllerKind,
    interlock: Option<bool>,
) -> (
    smartjoint_experiments::scenario::ScenarioRun,
    smartjoint_experiments::metrics::Metrics,
) {
    let mut sc = named(name);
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

/// Thesis Fig. 10: without the observer a larger steady-state error remains —
/// with the thesis' model (no latent heat in the gain), as the thesis ran it. (With
/// the latent heat in the gain, our default, the observer-less law does better
/// on this bench: its smaller Γ makes the observer's encoder noise larger; the
/// report's dismc-no-dob column shows it.)
#[test]
fn the_observer_removes_the_steady_state_error_of_the_single_wire() {
    let sc = named("single-staircase");
    let thesis_model = ControllerParams {
        latent_heat_j_kg: 0.0,
        ..ControllerParams::for_wire(&sc.controller_model)
    };
    let steady = |kind: ControllerKind| {
        metrics(&scenario::run(&sc, kind.params(thesis_model), 1).expect("runs"))
    };
    let (with, without) = (
        steady(ControllerKind::Dismc),
        steady(ControllerKind::DismcNoDob),
    );
    let (w, wo) = (
        with.steady_state_error_rad.expect("levels"),
        without.steady_state_error_rad.expect("levels"),
    );
    println!("steady-state error with DOB {w:.4} rad, without {wo:.4} rad");
    // 0.0058 against 0.0298 rad today (0.0174 / 0.0329 while the controller
    // still heated the bench's missing SMA_R and then waited for it to cool).
    assert!(wo > 1.5 * w, "with {w}, without {wo}");
}

/// The preview on the single-wire bench (`simulate single-staircase --preview
/// on`; the suite keeps it off there): with no antagonist to hold the joint,
/// pre-heating SMA_B ahead of a step stops at the model's A_s, so the joint
/// does not bend before the step — an overshoot there could not be undone,
/// and did (steady-state error 0.023 rad before this rule). It still takes
/// most of the heating dead time off each step.
#[test]
fn the_single_wire_pre_heats_without_moving_the_joint() {
    let mut sc = named("single-staircase");
    sc.preview = true;
    let a_s = sc.controller_model.austenite_start_c;
    let run = scenario::run(
        &sc,
        ControllerKind::Dismc.params(ControllerParams::for_wire(&sc.controller_model)),
        1,
    )
    .expect("runs");
    let preheating: Vec<_> = run
        .samples
        .iter()
        .filter(|s| matches!(s.mode, Mode::Preheating(_)))
        .collect();
    assert!(!preheating.is_empty(), "the preview pre-heated");
    // On its estimate, the wire is pre-heated to A_s at most (one sample's rise past it).
    let hottest = preheating
        .iter()
        .map(|s| s.est_b_c)
        .fold(f64::MIN, f64::max);
    assert!(
        hottest <= a_s + 3.0,
        "pre-heated to {hottest} °C, A_s {a_s} °C"
    );
    // Before each step (1 s ahead) the joint is still where the last level left it.
    for level_start in [20.0, 40.0, 60.0, 80.0] {
        let before = run
            .samples
            .iter()
            .filter(|s| s.time_s > level_start - 1.0 && s.time_s < level_start)
            .map(|s| (s.true_rad - s.reference_rad).abs())
            .fold(0.0, f64::max);
        assert!(
            before < 1f64.to_radians(),
            "{before} rad ahead of the step at {level_start} s"
        );
    }
    let with = metrics(&run);
    sc.preview = false;
    let without = metrics(
        &scenario::run(
            &sc,
            ControllerKind::Dismc.params(ControllerParams::for_wire(&sc.controller_model)),
            1,
        )
        .expect("runs"),
    );
    println!(
        "single wire: RMS {:.4} with the preview, {:.4} without; steady state {:?} / {:?}",
        with.rms_error_rad,
        without.rms_error_rad,
        with.steady_state_error_rad,
        without.steady_state_error_rad
    );
    assert!(with.rms_error_rad < without.rms_error_rad);
    assert!(with.steady_state_error_rad.expect("levels") < 0.006);
}

/// Thesis Fig. 17: without the interlock the thesis' law heats both wires
/// at once (co-contraction at high stress); the 26 °C interlock prevents it.
#[test]
fn the_interlock_prevents_co_contraction_on_large_steps() {
    let both_hot_s = |r: &smartjoint_experiments::scenario::ScenarioRun| {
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
    let sc = named("two-joints");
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

/// Runs `name` with the default DISMC, with and without its preview; (with, without) RMS, rad.
fn with_and_without_preview(name: &str) -> (f64, f64) {
    let sc = named(name);
    let params = ControllerParams::for_wire(&sc.controller_model);
    assert!(params.preview.is_some(), "the default DISMC previews");
    let rms = |p: ControllerParams<f64>| {
        let r = scenario::run(&sc, p, 1).expect("runs");
        assert!(metrics(&r).faults.is_empty(), "{name}: no fault");
        metrics(&r).rms_error_rad
    };
    (
        rms(params),
        rms(ControllerParams {
            preview: None,
            ..params
        }),
    )
}

/// The preview heats the coming wire ahead of each reversal (and, with the
/// interlock, stops the active one in time for it to cool): on the rig the
/// fast sine and the interlocked one lose most of their error.
#[test]
fn the_preview_removes_most_of_the_reversal_lag() {
    let (with, without) = with_and_without_preview("sine-0.08");
    assert!(with < 0.5 * without, "sine-0.08: {with} vs {without}");
    let (with, without) = with_and_without_preview("continuous-interlock");
    assert!(
        with < 0.6 * without,
        "continuous-interlock: {with} vs {without}"
    );
    let (with, without) = with_and_without_preview("sine-0.04");
    assert!(with < 0.8 * without, "sine-0.04: {with} vs {without}");
}

/// The run records which samples pre-heated, and a pre-heating sample drives
/// only the coming wire.
#[test]
fn preheating_samples_drive_only_the_coming_wire() {
    let (r, _) = run("sine-0.08", ControllerKind::Dismc, None);
    let mut preheating = 0;
    for s in &r.samples {
        match s.mode {
            Mode::Preheating(smartjoint_core::Wire::Bending) => {
                preheating += 1;
                assert_eq!(s.current_r_a, 0.0, "{s:?}");
            }
            Mode::Preheating(smartjoint_core::Wire::Resetting) => {
                preheating += 1;
                assert_eq!(s.current_b_a, 0.0, "{s:?}");
            }
            _ => {}
        }
    }
    assert!(
        preheating > 8,
        "pre-heats before each of the 8 reversals: {preheating}"
    );
}

/// With the supply's power readings the T_max cap (90 °C on the estimate)
/// bounds the true wire temperature to within 1 °C; on the nominal
/// resistance alone the estimate of a hot wire runs cold (R(ξ) falls to
/// R_A ≈ 0.8 Ω as it turns austenite, the model keeps 0.9 Ω; the exchange
/// with the neighbour is not in it): measured as the worst shortfall of the
/// estimate below the true wire while that is above A_f.
#[test]
fn power_feedback_keeps_the_true_temperature_under_the_cap() {
    let shortfall = |r: &smartjoint_experiments::scenario::ScenarioRun| {
        r.samples
            .iter()
            .flat_map(|s| [(s.temp_b_c, s.est_b_c), (s.temp_r_c, s.est_r_c)])
            .filter(|&(t, _)| t > 65.0)
            .map(|(t, est)| t - est)
            .fold(f64::MIN, f64::max)
    };
    for name in ["large-steps", "two-joints", "sine-0.08"] {
        let sc = named(name);
        let params = ControllerParams::for_wire(&sc.controller_model);
        let cap = params.max_temperature_c.expect("a cap");
        let with = scenario::run(&sc, params, 1).expect("runs");
        let max_t = metrics(&with).max_temperature_c;
        assert!(max_t <= cap + 1.0, "{name}: {max_t} °C");
        let without = scenario::run(
            &sc,
            ControllerParams {
                power_feedback: false,
                ..params
            },
            1,
        )
        .expect("runs");
        let (short_with, short_without) = (shortfall(&with), shortfall(&without));
        println!("{name}: estimate below the true wire by at most {short_with:.2} °C with power feedback, {short_without:.2} °C without");
        // Today −1.9 / 3.0 (large steps), −3.9 / 2.1 (two joints), 1.7 / 2.5
        // °C (sine-0.08, whose wires barely pass A_f: not compared).
        assert!(short_with < 2.0, "{name}: {short_with} °C");
        if name != "sine-0.08" {
            assert!(
                short_without > short_with + 3.0,
                "{name}: {short_without} vs {short_with} °C"
            );
        }
    }
}

/// The simulated loop moves each preview window on by one sample; that gives
/// exactly the window computed afresh (sample j is always at j τ).
#[test]
fn a_window_moved_on_equals_one_computed_afresh() {
    for name in ["sine-0.04", "joint-steps", "two-joints"] {
        let sc = named(name);
        for reference in &sc.segments[0].references {
            let mut rolling = vec![0.0; 200];
            let mut fresh = vec![0.0; 200];
            let mut now = reference.preview(0, 0.05, &mut rolling);
            for k in 1..600 {
                let expected = reference.preview(k, 0.05, &mut fresh);
                now = reference.advance_preview(k, 0.05, &mut rolling);
                assert_eq!(now.to_bits(), expected.to_bits(), "{name} r_{k}");
                assert_eq!(rolling, fresh, "{name} window {k}");
            }
            assert!(now.is_finite());
        }
    }
}

/// With the interlock, timing each wait by least squares lowers the error of
/// the continuous motion well below waits centred on the reversals; with
/// centred waits, aiming at the mean of the reference over each wait is what
/// lowers it (with least-squares timing the aim no longer matters: 0.093 vs
/// 0.091 rad without it, within the round-off spread of these runs).
#[test]
fn least_squares_waits_and_aiming_lower_the_interlock_error() {
    let sc = named("continuous-interlock");
    let params = ControllerParams::for_wire(&sc.controller_model);
    let pv = params.preview.expect("previews");
    let rms = |aim_samples: u32, least_squares_waits: bool| {
        let p = ControllerParams {
            preview: Some(smartjoint_core::PreviewParams {
                aim_samples,
                least_squares_waits,
                ..pv
            }),
            ..params
        };
        metrics(&scenario::run(&sc, p, 1).expect("runs")).rms_error_rad
    };
    let (timed, centred) = (rms(pv.aim_samples, true), rms(pv.aim_samples, false));
    assert!(timed < 0.8 * centred, "{timed} vs {centred}");
    let centred_no_aim = rms(0, false);
    assert!(
        centred < 0.95 * centred_no_aim,
        "{centred} vs {centred_no_aim}"
    );
}

/// The 60° level of the large steps lies just past the joint's stroke (it
/// stops at ≈ 57° under the T_max cap): held out of reach by less than the
/// margin, it is given up, not a stall fault — while the obstacle, 20° short
/// of its reference, still trips it (`an_obstacle_trips_the_stall_fault`).
#[test]
fn a_step_just_past_the_stroke_is_not_an_obstacle() {
    let (r, m) = run("large-steps", ControllerKind::Dismc, None);
    assert!(m.faults.is_empty(), "{:?}", m.faults);
    let top = r
        .samples
        .iter()
        .filter(|s| (s.reference_rad - 60f64.to_radians()).abs() < 1e-9)
        .map(|s| s.true_rad)
        .fold(f64::MIN, f64::max);
    assert!(
        top < 60f64.to_radians() && top > 50f64.to_radians(),
        "{top}"
    );
    let sc = named("large-steps");
    // With the thesis' full observer compensation, whose request stays at the
    // cap while the joint is held (at κ = 0.85 the leak of the uncompensated
    // share lets it settle below the cap, so this step never counts as a stall),
    // and the cap on the Joule estimate (with the latent heat booked the wire
    // creeps on toward the level for longer than the stall time).
    let strict = ControllerParams {
        unreachable_margin_rad: 0.0,
        dob_weight: 1.0,
        latent_stroke_rad: None,
        ..ControllerParams::for_wire(&sc.controller_model)
    };
    let m = metrics(&scenario::run(&sc, strict, 1).expect("runs"));
    assert_eq!(m.faults, vec!["stall".to_string()], "without the margin");
}

/// Each sample records the latent heat booked for the T_max cap: on the large
/// steps, whose top levels hold SMA_B at its cap, the book rises while SMA_B
/// bends and is empty whenever SMA_B is off; the CSV carries it after the mode.
#[test]
fn samples_record_the_latent_heat_booked_for_the_cap() {
    let (r, _) = run("large-steps", ControllerKind::Dismc, None);
    let most = r.samples.iter().map(|s| s.latent_b_c).fold(0.0, f64::max);
    assert!(most > 5.0, "at most {most} °C booked");
    for s in &r.samples {
        if s.current_b_a == 0.0 {
            assert_eq!(s.latent_b_c, 0.0, "{s:?}");
        }
        if s.current_r_a == 0.0 {
            assert_eq!(s.latent_r_c, 0.0, "{s:?}");
        }
    }
    let csv = String::from_utf8(smartjoint_experiments::report::csv(&r)).expect("utf-8");
    let header = csv.lines().next().expect("a header");
    assert!(
        header.ends_with(",mode,latent_b_c,latent_r_c,cooling_factor"),
        "{header}"
    );
    let widths: Vec<usize> = csv.lines().map(|l| l.split(',').count()).collect();
    assert!(widths.iter().all(|&w| w == widths[0]), "ragged rows");
}

/// The rooms of issue 30: the run is the nominal sine-0.04 until the fan
/// changes at 30 s (the controller is not told), different after it; a
/// draught that stops leaves the wire hotter than the still room.
#[test]
fn the_room_changes_at_30_s_and_the_controller_is_not_told() {
    let get = |name: &str| scenario::by_name(name).expect("builds").expect(name);
    let nominal = get("sine-0.04");
    let params = ControllerParams::for_wire(&nominal.controller_model);
    let base = scenario::run(&nominal, params, 1).expect("runs");
    for name in ["sine-0.04-fan-on", "sine-0.04-fan-off"] {
        let sc = get(name);
        assert_eq!(sc.controller_model, nominal.controller_model, "{name}");
        let run = scenario::run(&sc, params, 1).expect("runs");
        let split = base
            .samples
            .iter()
            .position(|s| s.time_s >= 30.0)
            .expect("30 s");
        assert_eq!(run.samples[..split], base.samples[..split], "{name}");
        assert_ne!(
            run.samples[split + 1..],
            base.samples[split + 1..],
            "{name}"
        );
    }
    let hotter = metrics(&scenario::run(&get("sine-0.04-fan-off"), params, 1).expect("runs"));
    let still = metrics(&base);
    assert!(hotter.max_temperature_c > still.max_temperature_c);
    let warm = get("sine-0.04-warm-room");
    assert_eq!(
        warm.plant.wire.ambient_c,
        nominal.plant.wire.ambient_c + 5.0
    );
    assert_eq!(warm.controller_model, nominal.controller_model);
}

/// Issue 30's fan (h × 1.5 at 30 s, the controller not told): the cooling
/// tracker finds it from SMA_B's own history and brings the sine to less
/// than half its untracked RMS (0.0281 against 0.0840 rad when this was
/// written; the still room's 0.0096), no wire over T_max + 2 °C; without it
/// the cap, on an estimate now hot of the wire, holds the joint short. The
/// draught that stops and the warm room are left as they were (nothing is
/// read as a fan there).
#[test]
fn the_controller_tracks_a_fan_switched_on_mid_run() {
    let get = |name: &str| scenario::by_name(name).expect("builds").expect(name);
    let nominal = get("sine-0.04");
    let params = ControllerParams::for_wire(&nominal.controller_model);
    assert!(params.cooling_tracking.is_some(), "on by default");
    let untracked = ControllerParams {
        cooling_tracking: None,
        ..params
    };
    let still = metrics(&scenario::run(&nominal, params, 1).expect("runs"));
    let t_max = params.max_temperature_c.expect("a cap");
    let fan = get("sine-0.04-fan-on");
    let tracked = scenario::run(&fan, params, 1).expect("runs");
    let m = metrics(&tracked);
    let blind = metrics(&scenario::run(&fan, untracked, 1).expect("runs"));
    assert!(
        m.rms_error_rad < 0.5 * blind.rms_error_rad,
        "fan on: {} rad tracked against {} untracked",
        m.rms_error_rad,
        blind.rms_error_rad
    );
    assert!(
        m.rms_error_rad > still.rms_error_rad,
        "not better than the still room"
    );
    assert!(
        m.max_temperature_c <= t_max + 2.0,
        "{} °C",
        m.max_temperature_c
    );
    let factor = tracked
        .samples
        .iter()
        .map(|s| s.cooling_factor)
        .fold(0.0, f64::max);
    assert!(factor > 1.2, "the factor on h reached only {factor}");
    assert!(
        tracked
            .samples
            .iter()
            .filter(|s| s.time_s < 30.0)
            .all(|s| s.cooling_factor == 1.0),
        "raised before the fan"
    );
    for name in ["sine-0.04-fan-off", "sine-0.04-warm-room"] {
        let sc = get(name);
        let with = scenario::run(&sc, params, 1).expect("runs");
        assert!(
            with.samples.iter().all(|s| s.cooling_factor == 1.0),
            "{name}"
        );
        let m = metrics(&with);
        assert!(
            m.rms_error_rad <= 1.5 * still.rms_error_rad,
            "{name}: {}",
            m.rms_error_rad
        );
        assert!(
            m.max_temperature_c <= t_max + 2.0,
            "{name}: {}",
            m.max_temperature_c
        );
    }
}

/// A wire held by an obstacle looks like a fan to the tracker once the
/// EMT's noise has recorded an angle just above the stop: each step it
/// takes must move the wire, so it is taken back and the wire stays below
/// T_max (with `confirm_rad = 0`, h raised on that evidence alone, it reaches 126 °C).
#[test]
fn an_obstacle_under_a_noisy_sensor_is_not_read_as_a_fan() {
    let mut sc = scenario::by_name("obstacle")
        .expect("builds")
        .expect("obstacle");
    sc.sensor = smartjoint_experiments::run::SensorKind::Emt;
    let params = ControllerParams::for_wire(&sc.controller_model);
    let t_max = params.max_temperature_c.expect("a cap");
    for seed in 1..=3 {
        let run = scenario::run(&sc, params, seed).expect("runs");
        let m = metrics(&run);
        assert!(
            m.max_temperature_c <= t_max,
            "seed {seed}: {} °C",
            m.max_temperature_c
        );
    }
}
