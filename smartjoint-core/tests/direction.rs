//! The wrong-direction check (`smartjoint_core::direction`): what trips it,
//! what does not, and that no input (NaN, ±∞, huge values, missing readings)
//! makes it panic or trip without motion against the heated wire.

use proptest::prelude::*;
use smartjoint_core::direction::{DirectionCheck, DirectionFault, DirectionParams};
use smartjoint_core::ConfigError;

const TAU_S: f64 = 0.05;

fn check() -> DirectionCheck<f64> {
    DirectionCheck::new(DirectionParams::default(), TAU_S).expect("valid")
}

/// The first sample at which `angle(k)` trips the check with SMA_B at `amps`
/// and the reference at `reference_rad`.
fn trips_at(reference_rad: f64, amps: f64, angle: impl Fn(usize) -> Option<f64>) -> Option<usize> {
    let mut c = check();
    (0..2000).find(|&k| c.update(reference_rad, angle(k), amps, 0.0))
}

#[test]
fn a_joint_moving_against_the_heated_wire_trips_within_a_second_of_moving() {
    // A flipped axis: still for 1.2 s (the wire warms), then away at 4°/s.
    let angle = |k: usize| {
        let t = k as f64 * TAU_S;
        Some(-(t - 1.2).max(0.0) * 4f64.to_radians())
    };
    let k = trips_at(0.3, 1.1, angle).expect("trips");
    let t = k as f64 * TAU_S;
    assert!((1.2..2.2).contains(&t), "tripped at {t} s");
    let mut c = check();
    let _ = (0..=k).map(|k| c.update(0.3, angle(k), 1.1, 0.0)).last();
    assert_eq!(c.fault(), Some(DirectionFault::Away { sma_b: true }));
}

#[test]
fn a_joint_that_never_moves_trips_once_the_wire_had_its_heat() {
    // 1.1 A: 4 A²·s after 3.3 s.
    let k = trips_at(0.3, 1.1, |_| Some(0.0)).expect("trips");
    let t = k as f64 * TAU_S;
    assert!((3.2..3.5).contains(&t), "tripped at {t} s");
    // Near the reference (the error under 3°) a still joint is no fault.
    assert_eq!(trips_at(0.04, 1.1, |_| Some(0.0)), None);
}

/// SMA_R heated right after SMA_B (which holds the joint while it cools
/// out of austenite): its heat counts only once SMA_B has been off 3 s, so
/// the fault comes 3 s later than for a wire whose antagonist was never
/// heated — and comes all the same.
#[test]
fn a_still_wire_heated_after_its_antagonist_counts_once_that_has_cooled() {
    let mut c = check();
    // SMA_B heats for 2 s and moves the joint up 10°.
    for k in 0..40 {
        let theta = (k as f64 / 40.0) * 10f64.to_radians();
        assert!(!c.update(0.3, Some(theta), 1.0, 0.0));
    }
    let held = 10f64.to_radians();
    // Now SMA_R heats at 1.1 A toward a reference 10° lower; the joint stays.
    let k = (0..2000)
        .find(|_| c.update(held - 10f64.to_radians(), Some(held), 0.0, 1.1))
        .expect("trips");
    let t = k as f64 * TAU_S;
    // 3 s of grace, then 3.3 s to 4 A²·s (the reading filter's settling within).
    assert!((6.2..6.6).contains(&t), "tripped at {t} s");
    assert_eq!(c.fault(), Some(DirectionFault::NoResponse { sma_b: false }));
    // Without the grace it trips as a first heating would.
    let mut c = DirectionCheck::new(
        DirectionParams {
            antagonist_cooling_s: 0.0,
            ..DirectionParams::default()
        },
        TAU_S,
    )
    .expect("valid");
    for k in 0..40 {
        let theta = (k as f64 / 40.0) * 10f64.to_radians();
        assert!(!c.update(0.3, Some(theta), 1.0, 0.0));
    }
    let k = (0..2000)
        .find(|_| c.update(held - 10f64.to_radians(), Some(held), 0.0, 1.1))
        .expect("trips");
    let t = k as f64 * TAU_S;
    assert!((3.2..3.6).contains(&t), "tripped at {t} s");
}

#[test]
fn a_wire_that_has_moved_the_joint_may_stand_still_later() {
    let mut c = check();
    // SMA_B moves the joint 5° …
    for k in 0..40 {
        assert!(!c.update(0.5, Some(k as f64 * 0.0022), 1.0, 0.0));
    }
    // … then SMA_R pulls it back a little, and SMA_B holds it still at its
    // limit far from the reference for a minute (the T_max cap, the stroke's end).
    for k in 0..20 {
        assert!(!c.update(0.0, Some(0.088 - k as f64 * 0.001), 0.0, 1.0));
    }
    for _ in 0..1200 {
        assert!(!c.update(0.5, Some(0.068), 1.1, 0.0));
    }
}

#[test]
fn creep_on_a_holding_current_and_noise_do_not_trip() {
    // SMA_B moves the joint to 0.5 rad, then holds it on a small current
    // while it creeps back 0.8°/s for a minute, with ±0.8° of noise.
    let angle = |k: usize| {
        let t = k as f64 * TAU_S;
        let noise = if k.is_multiple_of(2) { 0.014 } else { -0.014 };
        Some((t * 0.25).min(0.5) - (t - 2.0).max(0.0) * 0.8f64.to_radians() + noise)
    };
    let mut c = check();
    for k in 0..1240 {
        let amps = if k < 40 { 1.1 } else { 0.4 };
        assert!(!c.update(0.9, angle(k), amps, 0.0), "tripped at {k}");
    }
}

#[test]
fn pre_heating_against_the_error_is_not_counted() {
    // SMA_B pre-heated for a coming reversal while SMA_R's error is still
    // being closed: the joint moves down, away from SMA_B's pull.
    let angle = |k: usize| Some(0.4 - k.min(200) as f64 * 0.004);
    let mut c = check();
    for k in 0..200 {
        assert!(!c.update(-0.9, angle(k), 0.8, 0.0), "tripped at {k}");
    }
}

#[test]
fn a_missing_reading_neither_counts_nor_resets() {
    let angle = |k: usize| {
        let t = k as f64 * TAU_S;
        (!(k + 2).is_multiple_of(3)).then(|| -(t - 1.2).max(0.0) * 4f64.to_radians())
    };
    assert!(trips_at(0.3, 1.1, angle).is_some());
}

#[test]
fn parameters_are_checked_naming_the_field() {
    let bad = |p: DirectionParams<f64>, period: f64| DirectionCheck::new(p, period).unwrap_err();
    let d = DirectionParams::<f64>::default();
    assert_eq!(
        bad(
            DirectionParams {
                away_rad: f64::NAN,
                ..d
            },
            TAU_S
        ),
        ConfigError::NonFinite("away_rad")
    );
    assert_eq!(
        bad(
            DirectionParams {
                still_heat_a2s: 0.0,
                ..d
            },
            TAU_S
        ),
        ConfigError::NotPositive("still_heat_a2s")
    );
    assert_eq!(
        bad(DirectionParams { samples: 0, ..d }, TAU_S),
        ConfigError::NotPositive("samples")
    );
    assert_eq!(bad(d, -1.0), ConfigError::NotPositive("period_s"));
    for cooling in [-0.1, f64::NAN, f64::INFINITY] {
        let e = bad(
            DirectionParams {
                antagonist_cooling_s: cooling,
                ..d
            },
            TAU_S,
        );
        assert_eq!(e.field(), "antagonist_cooling_s", "{cooling}");
    }
}

fn value() -> impl Strategy<Value = f64> {
    prop_oneof![
        10 => -1.0f64..1.0,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(1e308),
        1 => Just(-f64::MAX),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    /// No input panics; a joint whose readings never move never trips Away.
    #[test]
    fn no_input_panics_and_a_still_reading_never_trips_away(
        samples in prop::collection::vec(
            (value(), prop::option::weighted(0.9, value()), value(), value()), 1..120),
        still in -0.5f64..0.5,
    ) {
        let mut c = check();
        for (r, m, b, rr) in &samples {
            c.update(*r, *m, *b, *rr);
        }
        let mut s = check();
        for (r, _, b, rr) in &samples {
            s.update(*r, Some(still), *b, *rr);
        }
        let away = matches!(s.fault(), Some(DirectionFault::Away { .. }));
        prop_assert!(!away, "a still reading tripped Away");
    }
}
