//! Reference generators with one-step look-ahead.

use smartjoint_core::{ConfigError, Profile, ReferenceGenerator, MAX_LEVELS};

#[test]
fn levels_hold_each_value_for_the_dwell_then_the_last_forever() {
    let p = Profile::levels(&[0.0, 0.1, 0.3], 2.0).expect("valid");
    assert_eq!(p.value_at(0.0), 0.0);
    assert_eq!(p.value_at(1.999), 0.0);
    assert_eq!(p.value_at(2.0), 0.1);
    assert_eq!(p.value_at(5.0), 0.3);
    assert_eq!(p.value_at(1e9), 0.3);
    assert_eq!(p.settles_at_s(), Some(4.0));
}

#[test]
fn staircase_goes_up_then_back_down() {
    let p = Profile::staircase(0.0, 0.1, 3, 1.0).expect("valid");
    let values: Vec<f64> = (0..8).map(|i| p.value_at(f64::from(i) + 0.5)).collect();
    let expected = [0.0, 0.1, 0.2, 0.3, 0.2, 0.1, 0.0, 0.0];
    for (v, e) in values.iter().zip(expected) {
        assert!((v - e).abs() < 1e-12, "{values:?}");
    }
    assert!(matches!(
        Profile::staircase(0.0, 0.1, 16, 1.0),
        Err(ConfigError::TooMany { .. })
    ));
}

#[test]
fn sine_step_and_ramp_values() {
    // The thesis' sine: 20°(1 − cos 2πFt) = 20° + 20° sin(2πFt − π/2).
    let a = 20f64.to_radians();
    let p = Profile::sine(a, a, 0.04, -std::f64::consts::FRAC_PI_2).expect("valid");
    assert!(p.value_at(0.0).abs() < 1e-12);
    assert!((p.value_at(12.5) - 2.0 * a).abs() < 1e-12);
    assert_eq!(p.settles_at_s(), None);
    let s = Profile::<f64>::step(0.0, 0.5, 1.0).expect("valid");
    assert_eq!((s.value_at(0.99), s.value_at(1.0)), (0.0, 0.5));
    let r = Profile::<f64>::ramp(0.1, 0.05, 2.0, 6.0).expect("valid");
    assert_eq!(r.value_at(0.0), 0.1);
    assert!((r.value_at(4.0) - 0.2).abs() < 1e-12);
    assert!((r.value_at(100.0) - 0.3).abs() < 1e-12);
}

#[test]
fn generator_looks_one_sample_ahead() {
    let p = Profile::levels(&[0.0, 0.2], 1.0).expect("valid");
    let sps: Vec<_> = ReferenceGenerator::new(p.clone(), 0.05)
        .expect("valid")
        .take(40)
        .collect();
    for (k, sp) in sps.iter().enumerate() {
        let t = k as f64 * 0.05;
        assert_eq!(sp.now_rad, p.value_at(t));
        assert_eq!(sp.next_rad, p.value_at(t + 0.05));
    }
    // The sample before the step already sees it coming.
    assert_eq!((sps[19].now_rad, sps[19].next_rad), (0.0, 0.2));
    for w in sps.windows(2) {
        assert_eq!(w[0].next_rad, w[1].now_rad);
    }
}

#[test]
fn invalid_profiles_are_rejected_with_the_field() {
    assert_eq!(Profile::levels(&[], 1.0).unwrap_err().field(), "levels");
    assert_eq!(
        Profile::levels(&[0.0, f64::NAN], 1.0).unwrap_err().field(),
        "levels"
    );
    assert_eq!(Profile::levels(&[0.0], 0.0).unwrap_err().field(), "dwell_s");
    assert_eq!(
        Profile::levels(&[0.0; MAX_LEVELS + 1], 1.0)
            .unwrap_err()
            .field(),
        "levels"
    );
    assert_eq!(
        Profile::sine(0.0, 1.0, -1.0, 0.0).unwrap_err().field(),
        "frequency_hz"
    );
    assert_eq!(
        Profile::step(0.0, f64::INFINITY, 1.0).unwrap_err().field(),
        "after_rad"
    );
    assert_eq!(
        Profile::ramp(0.0, 1.0, 5.0, 5.0).unwrap_err().field(),
        "end_s"
    );
    assert_eq!(
        ReferenceGenerator::new(Profile::step(0.0, 1.0, 0.0).expect("valid"), 0.0)
            .unwrap_err()
            .field(),
        "period_s"
    );
}
