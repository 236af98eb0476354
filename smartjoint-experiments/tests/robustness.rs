//! The Monte Carlo study is deterministic for a seed, whatever the thread
//! count, and shards merge into the same study.

use smartjoint_experiments::robustness::{draw, merge, run, shard_range};
use smartjoint_experiments::scenario;
use smartjoint_model::PlantParams;

/// The metrics of one run of `sc` with `params` (seed 1).
fn run_metrics(
    sc: &scenario::Scenario,
    params: smartjoint_core::ControllerParams<f64>,
) -> smartjoint_experiments::metrics::Metrics {
    smartjoint_experiments::metrics::metrics(&scenario::run(sc, params, 1).expect("runs"))
}

#[test]
fn draws_are_independent_of_threads_and_shards() {
    let sc = scenario::by_name("sine-0.08")
        .expect("builds")
        .expect("exists");
    let study = |threads: usize, range: std::ops::Range<u64>| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        pool.install(|| run(&sc, 0.2, 9, 6, range, &|| {}))
            .expect("runs")
    };
    let one = study(1, 0..6);
    let two = study(2, 0..6);
    assert_eq!(one, two);
    let parts: Vec<(String, _)> = (1..=3)
        .map(|i| {
            (
                format!("shard{i}.json"),
                study(2, shard_range(6, i, 3).expect("valid")),
            )
        })
        .collect();
    assert_eq!(merge(parts.clone()).expect("disjoint"), one);
    // Overlapping shards are refused.
    let err = merge(vec![parts[0].clone(), parts[0].clone()])
        .unwrap_err()
        .to_string();
    assert!(err.contains("appears twice"), "{err}");
    // An incomplete set names the draws it lacks.
    let err = merge(vec![parts[0].clone(), parts[2].clone()])
        .unwrap_err()
        .to_string();
    assert!(err.contains("2 of 6 draws missing (indices 2-3)"), "{err}");
    // A shard of another study names the field and the file.
    let mut other = parts[1].clone();
    other.1.total_runs = 7;
    let err = merge(vec![parts[0].clone(), other, parts[2].clone()])
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("shard2.json") && err.contains("total_runs is 7"),
        "{err}"
    );
    // Unknown controllers and indices beyond the study are refused.
    let mut alien = parts[1].clone();
    alien.1.draws[0].controller = "lqr".into();
    let err = merge(vec![parts[0].clone(), alien, parts[2].clone()])
        .unwrap_err()
        .to_string();
    assert!(err.contains("unknown controller `lqr`"), "{err}");
    let mut beyond = parts[1].clone();
    beyond.1.draws[0].index = 6;
    let err = merge(vec![parts[0].clone(), beyond, parts[2].clone()])
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("draw index 6 is not below total_runs 6"),
        "{err}"
    );
    // Unphysical values are refused, naming the file, the draw and the field.
    for (field, set) in [
        (
            "`rms_error_rad` = -0.1",
            Box::new(|d: &mut smartjoint_experiments::robustness::DrawResult| {
                d.rms_error_rad = Some(-0.1)
            }) as Box<dyn Fn(&mut _)>,
        ),
        (
            "`rms_error_rad` = NaN",
            Box::new(|d: &mut smartjoint_experiments::robustness::DrawResult| {
                d.rms_error_rad = Some(f64::NAN)
            }),
        ),
        (
            "`max_temperature_c` = 1e308",
            Box::new(|d: &mut smartjoint_experiments::robustness::DrawResult| {
                d.max_temperature_c = Some(1e308)
            }),
        ),
    ] {
        let mut bad = parts[1].clone();
        set(&mut bad.1.draws[1]);
        let err = merge(vec![parts[0].clone(), bad, parts[2].clone()])
            .unwrap_err()
            .to_string();
        let draw = &parts[1].1.draws[1];
        assert!(
            err.contains("shard2.json")
                && err.contains(&format!("draw {} ({})", draw.index, draw.controller))
                && err.contains(field),
            "{err}"
        );
    }
    // A file with a key the study does not have is refused when read.
    let text = serde_json::to_string(&parts[0].1).expect("json");
    let extra = text.replacen("\"index\"", "\"weight\": 2, \"index\"", 1);
    let e = serde_json::from_str::<smartjoint_experiments::robustness::Study>(&extra).unwrap_err();
    assert!(e.to_string().contains("unknown field `weight`"), "{e}");
    assert_eq!(one.draws.len(), 12, "6 draws × 2 controllers");
    assert!(one.stats.iter().all(|(_, s)| s.runs == 6));
}

#[test]
fn draws_spread_the_parameters_and_stay_valid() {
    let nominal = PlantParams::thesis_joint();
    let a = draw(&nominal, 0.3, 1, 0);
    let b = draw(&nominal, 0.3, 1, 1);
    assert_ne!(a, b);
    assert_eq!(
        a,
        draw(&nominal, 0.3, 1, 0),
        "the same index gives the same draw"
    );
    assert_eq!(draw(&nominal, 0.0, 1, 5), nominal, "no spread, no change");
    for i in 0..200 {
        let p = draw(&nominal, 0.3, 7, i);
        p.validate().expect("every draw is a valid plant");
        let rel = p.wire.convection_w_m2_c / nominal.wire.convection_w_m2_c - 1.0;
        assert!(rel.abs() <= 0.3 + 1e-12);
    }
    assert_eq!(shard_range(10, 1, 3), Some(0..3));
    assert_eq!(shard_range(10, 3, 3), Some(6..10));
    assert_eq!(shard_range(10, 4, 3), None);
    assert_eq!(shard_range(2, 1, 3), None, "more shards than draws");
    // No overflow near u64::MAX.
    let max = u64::MAX;
    assert_eq!(shard_range(max, 2, 2), Some(max / 2..max));
    assert!(run(
        &scenario::by_name("sine-0.08")
            .expect("builds")
            .expect("exists"),
        0.1,
        1,
        0,
        0..0,
        &|| {}
    )
    .is_err());
}

/// The controller of a robustness draw is designed on its nominal model: its
/// temperature estimate follows the nominal wire's thermal constants exactly,
/// not the drawn plant's (which the estimate would follow if it knew the plant).
/// With the power feedback off the whole estimate replays on the nominal
/// model; with it on (the supply's power readings are measurements) the
/// cooling of an unpowered wire still does.
#[test]
fn the_controller_never_sees_the_drawn_plant() {
    use smartjoint_core::ThermalModel;
    let nominal_sc = scenario::by_name("sine-0.08")
        .expect("builds")
        .expect("exists");
    let mut sc = nominal_sc.clone();
    sc.plant = draw(&nominal_sc.plant, 0.3, 1, 3);
    assert_ne!(sc.plant.wire, nominal_sc.plant.wire, "a different plant");
    assert_eq!(sc.controller_model, nominal_sc.controller_model);
    sc.segments[0].duration_s = 30.0;
    let params = smartjoint_core::ControllerParams {
        power_feedback: false,
        ..smartjoint_core::ControllerParams::for_wire(&sc.controller_model)
    };
    let run = scenario::run(&sc, params, 1).expect("runs");
    let tau = params.sample_period_s;
    let nominal = ThermalModel::try_new(&sc.controller_model, tau).expect("valid");
    let drawn = ThermalModel::try_new(&sc.plant.wire, tau).expect("valid");
    let with_power = scenario::run(
        &sc,
        smartjoint_core::ControllerParams {
            power_feedback: true,
            ..params
        },
        1,
    )
    .expect("runs");
    let (mut cooling_nominal, mut cooling_drawn) = (0.0f64, 0.0f64);
    for w in with_power.samples.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        for (est, next, current) in [
            (a.est_b_c, b.est_b_c, a.current_b_a),
            (a.est_r_c, b.est_r_c, a.current_r_a),
        ] {
            if current == 0.0 {
                cooling_nominal = cooling_nominal.max((nominal.next_c(est, 0.0) - next).abs());
                cooling_drawn = cooling_drawn.max((drawn.next_c(est, 0.0) - next).abs());
            }
        }
    }
    println!("cooling replay error with power feedback: nominal {cooling_nominal:.2e} °C, drawn {cooling_drawn:.2e} °C");
    assert!(cooling_nominal < 1e-9, "{cooling_nominal}");
    assert!(cooling_drawn > 1e-3, "{cooling_drawn}");
    let (mut worst_nominal, mut worst_drawn) = (0.0f64, 0.0f64);
    for w in run.samples.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        for (model, worst) in [(&nominal, &mut worst_nominal), (&drawn, &mut worst_drawn)] {
            let e = (model.next_c(a.est_b_c, a.current_b_a) - b.est_b_c).abs()
                + (model.next_c(a.est_r_c, a.current_r_a) - b.est_r_c).abs();
            *worst = worst.max(e);
        }
    }
    println!("estimate replay error: nominal model {worst_nominal:.2e} °C, drawn plant {worst_drawn:.2e} °C");
    assert!(worst_nominal < 1e-9, "{worst_nominal}");
    assert!(
        worst_drawn > 1e-3,
        "the drawn plant's constants differ: {worst_drawn}"
    );
    // Γ is the nominal one too.
    let spec_gamma = smartjoint_core::JointConfig::try_new(sc.controller_model, params)
        .expect("valid")
        .dismc()
        .plant()
        .gamma
        .x;
    let drawn_gamma = smartjoint_core::JointConfig::try_new(sc.plant.wire, params)
        .map(|c| c.dismc().plant().gamma.x);
    println!("Γ nominal {spec_gamma:.4}, drawn plant {drawn_gamma:?}");
    let nominal_gamma = smartjoint_core::JointConfig::try_new(nominal_sc.controller_model, params)
        .expect("valid")
        .dismc()
        .plant()
        .gamma
        .x;
    assert_eq!(spec_gamma, nominal_gamma);
    assert_ne!(drawn_gamma.expect("the drawn wire is valid"), nominal_gamma);
}

/// A plant that sheds heat worse than the controller's model (h at 0.72×, a
/// 5 °C warmer room, 20 % more resistance): the nominal estimate runs cold and the true wire passes
/// the 90 °C cap. With `thermal_uncertainty` covering that (±30 %, 6 °C) the
/// cap acts on the upper bound and the true wire stays within T_max + 1 °C,
/// with no fault. The controller knows only the bound's width, never the
/// plant. The price is tracking: the bound holds the wires well below what
/// the levels need (printed, not asserted). On the joint's steps, whose
/// levels hold a wire hot (today 111.5 → 76.8 °C).
#[test]
fn the_thermal_bound_keeps_a_poorly_cooled_wire_under_the_cap() {
    use smartjoint_core::{ControllerParams, ThermalUncertainty};
    let mut sc = scenario::by_name("joint-steps")
        .expect("builds")
        .expect("exists");
    sc.plant.wire.convection_w_m2_c *= 0.72;
    sc.plant.wire.ambient_c += 5.0;
    sc.plant.wire.resistance_ohm *= 1.2;
    sc.plant.material.resistance_martensite_ohm *= 1.2;
    sc.plant.material.resistance_austenite_ohm *= 1.2;
    let nominal = ControllerParams::for_wire(&sc.controller_model);
    let t_max = nominal.max_temperature_c.expect("capped by default");
    let plain = run_metrics(&sc, nominal);
    let bounded = run_metrics(
        &sc,
        ControllerParams {
            thermal_uncertainty: Some(ThermalUncertainty {
                relative: 0.3,
                ambient_margin_c: 6.0,
            }),
            ..nominal
        },
    );
    println!(
        "max true T: nominal estimate {:.1} °C (RMS {:.4} rad), bound {:.1} °C (RMS {:.4} rad)",
        plain.max_temperature_c,
        plain.rms_error_rad,
        bounded.max_temperature_c,
        bounded.rms_error_rad
    );
    assert!(plain.max_temperature_c > t_max + 5.0, "{plain:?}");
    assert!(bounded.max_temperature_c <= t_max + 1.0, "{bounded:?}");
    assert!(bounded.faults.is_empty(), "{bounded:?}");
}

/// The tail of the spread-0.3 study: draw 162 of seed 1 (h 1.14×, the
/// stress shift 1/0.70×, ε_L 0.81×, A_f 71.5 °C). Its Joule estimate runs hot
/// by the latent heat the wire absorbed while it bent the joint, so the T_max
/// cap on the estimate stops it near 76 °C, short of the sine's top. Booking
/// that latent heat from the measured motion (`latent_stroke_rad`, by
/// default half of it) lets it heat on: today 0.0842 → 0.0558 rad, 76.3 →
/// 78.3 °C (0.0346 rad, 80.8 °C booking all of it), the true wire still
/// under the cap. The controller sees only the angle and its own nominal model.
#[test]
fn booking_the_latent_heat_lets_a_well_cooled_wire_reach_the_top() {
    use smartjoint_core::ControllerParams;
    let mut sc = scenario::by_name("sine-0.04")
        .expect("builds")
        .expect("exists");
    sc.plant = draw(&sc.plant, 0.3, 1, 162);
    let with_book = ControllerParams::for_wire(&sc.controller_model);
    assert!(with_book.latent_stroke_rad.is_some(), "on by default");
    let t_max = with_book.max_temperature_c.expect("capped by default");
    let booked = run_metrics(&sc, with_book);
    let joule = run_metrics(
        &sc,
        ControllerParams {
            latent_stroke_rad: None,
            ..with_book
        },
    );
    println!(
        "RMS {:.4} → {:.4} rad, max true T {:.1} → {:.1} °C",
        joule.rms_error_rad,
        booked.rms_error_rad,
        joule.max_temperature_c,
        booked.max_temperature_c
    );
    assert!(joule.max_temperature_c < t_max - 10.0, "{joule:?}");
    assert!(
        booked.rms_error_rad < 0.75 * joule.rms_error_rad,
        "{booked:?}"
    );
    assert!(
        booked.max_temperature_c > joule.max_temperature_c,
        "{booked:?}"
    );
    assert!(booked.max_temperature_c <= t_max + 1.0, "{booked:?}");
    assert!(booked.faults.is_empty(), "{booked:?}");
}

/// A study from a parameter file records it, every draw records its highest
/// true temperature (the worst per controller in the stats), and its shards
/// do not merge with those of a study on the defaults.
#[test]
fn a_study_records_its_controller_parameters_and_temperatures() {
    use smartjoint_core::{ControllerParams, ThermalUncertainty};
    use smartjoint_experiments::robustness::run_with;
    let sc = scenario::by_name("sine-0.08")
        .expect("builds")
        .expect("exists");
    let bounded = ControllerParams {
        thermal_uncertainty: Some(ThermalUncertainty {
            relative: 0.2,
            ambient_margin_c: 2.0,
        }),
        ..ControllerParams::for_wire(&sc.controller_model)
    };
    let with_file = run_with(&sc, Some(bounded), 0.2, 9, 4, 0..2, &|| {}).expect("runs");
    let defaults = run(&sc, 0.2, 9, 4, 2..4, &|| {}).expect("runs");
    assert_eq!(with_file.controller_params, Some(bounded));
    assert_eq!(defaults.controller_params, None);
    for d in with_file.draws.iter().chain(&defaults.draws) {
        let t = d.max_temperature_c.expect("recorded");
        assert!(t.is_finite() && t > sc.plant.wire.ambient_c - 10.0, "{d:?}");
    }
    for (name, s) in &with_file.stats {
        let worst = with_file
            .draws
            .iter()
            .filter(|d| &d.controller == name)
            .filter_map(|d| d.max_temperature_c)
            .fold(f64::MIN, f64::max);
        assert_eq!(s.worst_temperature_c, Some(worst), "{name}");
    }
    let err = merge(vec![
        ("a.json".into(), with_file),
        ("b.json".into(), defaults),
    ])
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("b.json") && err.contains("controller_params"),
        "{err}"
    );
}

/// A screening study (a coarser internal step) records its step, gives other
/// draws than the exact one but statistics close to it, and its shards do not
/// merge with the exact study's; a file from before the field ran at 1 ms.
#[test]
fn a_screening_study_records_its_step_and_approximates_the_exact_one() {
    let exact_sc = scenario::by_name("sine-0.04")
        .expect("builds")
        .expect("exists");
    let mut screening_sc = exact_sc.clone();
    screening_sc.plant.internal_step_s = 0.005;
    let exact = run(&exact_sc, 0.3, 1, 16, 0..16, &|| {}).expect("runs");
    let screening = run(&screening_sc, 0.3, 1, 16, 0..16, &|| {}).expect("runs");
    assert_eq!(exact.internal_step_s, 1e-3);
    assert_eq!(screening.internal_step_s, 0.005);
    // The step was used: the draws are not the exact ones...
    assert_ne!(exact.draws, screening.draws);
    // ...but every draw finished, and the medians agree within 15 %.
    for (study, label) in [(&exact, "exact"), (&screening, "screening")] {
        assert!(
            study.draws.iter().all(|d| d.rms_error_rad.is_some()),
            "{label}: {:?}",
            study.draws
        );
    }
    for ((name, e), (_, s)) in exact.stats.iter().zip(&screening.stats) {
        let (e, s) = (
            e.median_rms_rad.expect("runs"),
            s.median_rms_rad.expect("runs"),
        );
        println!("{name}: median {s} screening vs {e} exact");
        assert!((s - e).abs() <= 0.15 * e, "{name}: {s} vs exact {e}");
    }
    let half = |sc: &scenario::Scenario, range| run(sc, 0.3, 1, 8, range, &|| {}).expect("runs");
    let err = merge(vec![
        ("exact.json".into(), half(&exact_sc, 0..4)),
        ("screening.json".into(), half(&screening_sc, 4..8)),
    ])
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("screening.json") && err.contains("internal_step_s is 0.005"),
        "{err}"
    );
    let mut old: serde_json::Value = serde_json::to_value(&exact).expect("JSON");
    old.as_object_mut()
        .expect("an object")
        .remove("internal_step_s");
    let old: smartjoint_experiments::robustness::Study =
        serde_json::from_value(old).expect("reads");
    assert_eq!(old, exact);
}

/// An oracle study gives the controller's model each draw's quantities (the
/// reference for what knowing them is worth): on a draw that sheds heat
/// better than the model and has a low C_A (draw 184 at spread 0.3: the
/// nominal estimate runs hot and its T_max cap stops SMA_B short of the
/// top), the model that knows the drawn wire tracks several times better.
/// The study says it is an oracle, and shards of it do not merge with a
/// robustness study's.
#[test]
fn an_oracle_study_knows_each_drawn_plant_and_says_so() {
    use smartjoint_experiments::robustness::{run_oracle, Known};
    let sc = scenario::by_name("sine-0.04")
        .expect("builds")
        .expect("exists");
    let dismc = |s: &smartjoint_experiments::robustness::Study| {
        s.draws
            .iter()
            .find(|d| d.controller == "dismc")
            .and_then(|d| d.rms_error_rad)
            .expect("a DISMC result")
    };
    let blind = run(&sc, 0.3, 1, 1000, 184..185, &|| {}).expect("runs");
    let oracle = run_oracle(
        &sc,
        None,
        &[Known::Temperatures, Known::Convection, Known::Convection],
        0.3,
        1,
        1000,
        184..185,
        &|| {},
    )
    .expect("runs");
    let all = run_oracle(&sc, None, &Known::ALL, 0.3, 1, 1000, 184..185, &|| {}).expect("runs");
    println!(
        "draw 184: nominal model {:.4} rad, knowing h and the temperatures {:.4}, the drawn wire {:.4}",
        dismc(&blind),
        dismc(&oracle),
        dismc(&all)
    );
    assert!(blind.oracle.is_empty());
    assert_eq!(oracle.oracle, [Known::Convection, Known::Temperatures]);
    assert!(dismc(&all) < 0.3 * dismc(&blind));
    assert_ne!(
        dismc(&oracle),
        dismc(&blind),
        "the oracle reached the model"
    );
    // Recorded in the JSON (absent for a robustness study), and not merged
    // with a robustness study's shard.
    let text = serde_json::to_string(&oracle).expect("serializes");
    assert!(
        text.contains(r#""oracle":["convection","temperatures"]"#),
        "{text}"
    );
    assert!(!serde_json::to_string(&blind)
        .expect("serializes")
        .contains("oracle"));
    let back: smartjoint_experiments::robustness::Study =
        serde_json::from_str(&text).expect("parses");
    assert_eq!(back, oracle);
    let rest = run(&sc, 0.3, 1, 1000, 185..186, &|| {}).expect("runs");
    let err = merge(vec![("a.json".into(), oracle), ("b.json".into(), rest)])
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("b.json") && err.contains("oracle is none"),
        "{err}"
    );
}

/// The true wire's excess over T_max is a result: 0 at or below the cap,
/// `None` without one, and the study's share counts only draws more than
/// 2 °C over (a failure beside the faults).
#[test]
fn over_temperature_is_reported_per_run_and_per_study() {
    use smartjoint_experiments::robustness::{stats, DrawResult, OVER_T_MAX_MARGIN_C};
    let sc = scenario::by_name("sine-0.04")
        .expect("builds")
        .expect("exists");
    let defaults = smartjoint_core::ControllerParams::for_wire(&sc.controller_model);
    let m = run_metrics(&sc, defaults);
    let t_max = defaults.max_temperature_c.expect("a cap by default");
    // The nominal plant stays under the cap: no excess, and it says 0, not nothing.
    assert!(m.max_temperature_c <= t_max, "{} °C", m.max_temperature_c);
    assert_eq!(m.over_t_max_c, Some(0.0));
    let uncapped = run_metrics(
        &sc,
        smartjoint_core::ControllerParams {
            max_temperature_c: None,
            ..defaults
        },
    );
    assert_eq!(uncapped.over_t_max_c, None);
    // A cap well below what the run needs: the true wire goes over it.
    let low = run_metrics(
        &sc,
        smartjoint_core::ControllerParams {
            max_temperature_c: Some(40.0),
            ..defaults
        },
    );
    assert!(
        low.over_t_max_c.is_some_and(|o| o > 0.0),
        "{:?} at {} °C",
        low.over_t_max_c,
        low.max_temperature_c
    );
    assert_eq!(low.over_t_max_c, Some(low.max_temperature_c - 40.0));
    let draw = |index, over: Option<f64>| DrawResult {
        index,
        controller: "dismc".into(),
        rms_error_rad: Some(0.01),
        faults: vec![],
        max_temperature_c: over.map(|o| 90.0 + o),
        over_t_max_c: over,
    };
    let s = stats(&[
        draw(0, Some(0.0)),
        draw(1, Some(OVER_T_MAX_MARGIN_C)),
        draw(2, Some(OVER_T_MAX_MARGIN_C + 0.5)),
        draw(3, None),
    ]);
    let dismc = &s.iter().find(|(k, _)| k == "dismc").expect("dismc").1;
    assert_eq!(dismc.over_t_max_fraction, 0.25);
    assert_eq!(dismc.worst_over_t_max_c, Some(OVER_T_MAX_MARGIN_C + 0.5));
    assert_eq!(dismc.worst_temperature_c, Some(92.5));
}

/// A study lists its hottest draws with the wire each drew, hottest first,
/// and a merge of shards lists the same ones as the whole study.
#[test]
fn a_study_lists_its_hottest_draws_with_their_wires() {
    use smartjoint_experiments::robustness::HOT_DRAWS;
    let sc = scenario::by_name("sine-0.08")
        .expect("builds")
        .expect("exists");
    let whole = run(&sc, 0.3, 4, 8, 0..8, &|| {}).expect("runs");
    for controller in ["dismc", "pid-preview"] {
        let hot: Vec<_> = whole
            .hottest
            .iter()
            .filter(|h| h.controller == controller)
            .collect();
        assert_eq!(hot.len(), HOT_DRAWS, "{controller}");
        assert!(hot
            .windows(2)
            .all(|w| w[0].max_temperature_c >= w[1].max_temperature_c));
        let hottest_draw = whole
            .draws
            .iter()
            .filter(|d| d.controller == controller)
            .filter_map(|d| d.max_temperature_c)
            .fold(f64::MIN, f64::max);
        assert_eq!(hot[0].max_temperature_c, hottest_draw);
        // The wire listed is the one the draw drew.
        assert_eq!(hot[0].wire, draw(&sc.plant, 0.3, 4, hot[0].index).wire);
    }
    let parts: Vec<(String, _)> = (1..=2)
        .map(|i| {
            let range = shard_range(8, i, 2).expect("valid");
            (
                format!("s{i}.json"),
                run(&sc, 0.3, 4, 8, range, &|| {}).expect("runs"),
            )
        })
        .collect();
    assert_eq!(merge(parts).expect("disjoint").hottest, whole.hottest);
}
