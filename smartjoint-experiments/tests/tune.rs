//! The tuner (`smartjoint_experiments::tune`) on the real rig: a small
//! search finds a far better integral gain for the thesis' law than its untuned one and reports it on
//! a held-out run; the same seed gives the same result; a stop request ends
//! it after one generation with the best so far; a bad search space is
//! refused naming the field.

use smartjoint_experiments::scenario::ControllerKind;
use smartjoint_experiments::tune::{tune, SearchSpace, TuneError};
use std::sync::atomic::AtomicUsize;

/// PID with preview on one 50 s training run, 24 evaluations.
fn small() -> SearchSpace {
    SearchSpace {
        training: vec!["sine-0.08".into()],
        held_out: vec!["sine-0.06".into()],
        evaluations: 24,
        // The thesis' law with its untuned integral gain: the shipped PIDs
        // are the tuner's own answer now, so they leave a search nothing to find.
        ..SearchSpace::default_for(ControllerKind::DismcThesis)
    }
}

#[test]
fn a_small_search_beats_an_untuned_setting_and_is_reproducible() {
    let space = small();
    let go = AtomicUsize::new(0);
    let mut calls = Vec::new();
    let result = tune(&space, &go, |done, best| calls.push((done, best))).expect("tunes");
    println!(
        "objective {} (shipped {}), found {:?}, held out {:?} (shipped {:?})",
        result.objective,
        result.shipped_objective,
        result.found,
        result.held_out,
        result.held_out_shipped
    );
    assert!(!result.stopped);
    assert_eq!(result.evaluations, result.history.len());
    assert!(result.evaluations >= 24, "{}", result.evaluations);
    // The thesis' law at G = 0.1 lags the sine badly (0.462); the search finds a
    // setting with under half its objective, and it holds on the held-out sine.
    assert!(
        result.objective < 0.5 * result.shipped_objective,
        "{} vs {}",
        result.objective,
        result.shipped_objective
    );
    assert!(result.training[0].faults.is_empty());
    assert!(result.held_out[0].rms_error_rad < result.held_out_shipped[0].rms_error_rad);
    // The best reported is the best evaluated, and the progress saw it arrive.
    let best = result.history.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(
        (result.objective - best).abs() < 1e-12,
        "{} vs {best}",
        result.objective
    );
    assert!(calls
        .windows(2)
        .all(|w| w[1].0 > w[0].0 && w[1].1 <= w[0].1));
    // Same seed: the same search, whatever the threads did.
    let again = tune(&space, &go, |_, _| {}).expect("tunes");
    assert_eq!(again.found, result.found);
    assert_eq!(again.history, result.history);
    // Another seed: another search.
    let other = tune(
        &SearchSpace {
            seed: 2,
            ..space.clone()
        },
        &go,
        |_, _| {},
    )
    .expect("tunes");
    assert_ne!(other.history, result.history);
}

#[test]
fn a_stop_request_ends_the_search_with_the_best_so_far() {
    let space = SearchSpace {
        evaluations: 10_000,
        ..small()
    };
    let stop = AtomicUsize::new(2);
    let result = tune(&space, &stop, |_, _| {}).expect("tunes");
    assert!(result.stopped);
    // One generation (4 + 3 ln 4 ≈ 8 candidates for four parameters), not the budget.
    assert!(result.evaluations < 20, "{}", result.evaluations);
    assert!(result.params.is_some());
    assert!(result.objective <= result.shipped_objective);
}

#[test]
fn a_bad_search_space_is_refused_naming_the_field() {
    let field = |space: SearchSpace| match space.check() {
        Err(TuneError::Space { field, reason }) => format!("{field}: {reason}"),
        other => panic!("{other:?}"),
    };
    // The PID's space: its fields (kp …) are the ones the checks name.
    let base = SearchSpace {
        controller: "pid-preview".into(),
        parameters: SearchSpace::default_for(ControllerKind::PidPreview).parameters,
        ..small()
    };
    let with_param = |name: &str, min: f64, max: f64, log: bool| {
        let mut s = base.clone();
        s.parameters[0].name = name.into();
        s.parameters[0].min = min;
        s.parameters[0].max = max;
        s.parameters[0].log = log;
        s
    };
    assert!(field(with_param("gain", 0.1, 1.0, false)).contains("not a tunable field"));
    assert!(field(with_param("integral_gain", 0.1, 1.0, false)).contains("has no such field"));
    assert!(field(with_param("kp_a2_per_rad", 0.0, 1.0, true)).contains("log scale"));
    assert!(field(with_param("kp_a2_per_rad", 2.0, 1.0, false)).contains("min < max"));
    assert!(field(with_param("kp_a2_per_rad", f64::NAN, 1.0, false)).contains("finite"));
    assert!(field(with_param("ki_a2_per_rad_s", 0.1, 1.0, false)).contains("twice"));
    let mut s = base.clone();
    s.training = vec!["sine-9".into()];
    assert!(field(s).starts_with("training: no scenario `sine-9`"));
    let mut s = base.clone();
    s.held_out = vec!["sine-0.08".into()];
    assert!(field(s).contains("also a training scenario"));
    let mut s = base.clone();
    s.controller = "lqr".into();
    assert!(field(s).starts_with("controller"));
    let mut s = base.clone();
    s.evaluations = 0;
    assert!(field(s).starts_with("evaluations"));
    // The printed default space reads back as itself, and typos in it are named.
    for kind in ControllerKind::ALL {
        let space = SearchSpace::default_for(kind);
        assert_eq!(
            SearchSpace::from_toml(&space.to_toml()).expect("valid"),
            space
        );
    }
    let typo = small().to_toml().replace("evaluations", "evaluation");
    let e = SearchSpace::from_toml(&typo).expect_err("unknown field");
    assert!(e.to_string().contains("evaluation"), "{e}");
}
