//! The joint controller's modes and faults, stepped by hand.

use smartjoint_core::{
    ControllerParams, FaultReason, JointArray, JointConfig, JointController, Mode, PidGains,
    Setpoint, Wire, WireParams,
};

fn table1() -> (WireParams<f64>, ControllerParams<f64>) {
    let wire = WireParams::thesis_table1();
    (wire, ControllerParams::for_wire(&wire))
}

fn controller(
    params: impl FnOnce(ControllerParams<f64>) -> ControllerParams<f64>,
) -> JointController<f64> {
    let (wire, p) = table1();
    JointController::new(JointConfig::try_new(wire, params(p)).expect("valid"))
}

fn off(out: &smartjoint_core::JointOutput<f64>) -> bool {
    out.current_b_a == 0.0 && out.current_r_a == 0.0
}

#[test]
fn positive_request_bends_negative_resets() {
    let mut c = controller(|p| p);
    let out = c.step(Setpoint::hold(0.6), Some(0.0));
    assert_eq!(out.mode, Mode::Bending);
    assert!(out.current_b_a > 0.0 && out.current_r_a == 0.0 && out.u_applied_a2 > 0.0);
    let mut c = controller(|p| p);
    let out = c.step(Setpoint::hold(0.0), Some(0.6));
    assert_eq!(out.mode, Mode::Resetting);
    assert!(out.current_r_a > 0.0 && out.current_b_a == 0.0 && out.u_applied_a2 < 0.0);
    assert!((out.u_applied_a2 + out.current_r_a * out.current_r_a).abs() < 1e-12);
}

#[test]
fn saturation_limits_the_current_to_i_max() {
    let mut c = controller(|p| ControllerParams {
        max_current_a: 0.5,
        ..p
    });
    let out = c.step(Setpoint::hold(1.0), Some(0.0));
    assert!(out.u_requested_a2 > 0.25);
    assert!((out.current_b_a - 0.5).abs() < 1e-12, "{}", out.current_b_a);
    assert!((out.u_applied_a2 - 0.25).abs() < 1e-12);
}

#[test]
fn interlock_waits_until_the_antagonist_cools_to_the_threshold() {
    let (wire, p) = table1();
    let cfg = JointConfig::try_new(wire, p).expect("valid");
    let mut c = JointController::with_temperatures(cfg, 20.0, 60.0).expect("valid");
    let thermal = *cfg.thermal();
    let mut expected_r = 60.0;
    let mut waited = 0;
    loop {
        let out = c.step(Setpoint::hold(0.6), Some(0.0));
        if out.mode != Mode::Waiting(Wire::Bending) {
            assert_eq!(out.mode, Mode::Bending);
            assert!(expected_r <= 26.0, "released with SMA_R at {expected_r}");
            break;
        }
        assert!(off(&out));
        assert!(expected_r > 26.0, "waited with SMA_R at {expected_r}");
        expected_r = thermal.next_c(expected_r, 0.0);
        assert!((out.temp_r_c - expected_r).abs() < 1e-9);
        waited += 1;
        assert!(waited < 1000);
    }
    // 60 → 26 °C with τ_th = 3.49 s: 3.49·ln(40/6) ≈ 6.6 s.
    let wait_s = f64::from(waited) * 0.05;
    assert!((wait_s - 6.6).abs() < 0.2, "waited {wait_s} s");
    // Interlock off: no wait at all.
    let cfg_off = JointConfig::try_new(
        wire,
        ControllerParams {
            interlock_threshold_c: None,
            ..p
        },
    )
    .expect("valid");
    let mut c = JointController::with_temperatures(cfg_off, 20.0, 60.0).expect("valid");
    assert_eq!(c.step(Setpoint::hold(0.6), Some(0.0)).mode, Mode::Bending);
}

#[test]
fn temperature_cap_holds_the_estimate_at_t_max() {
    let mut c = controller(|p| ControllerParams {
        stall_time_s: 100.0,
        ..p
    });
    let t_max = 65.0 + 25.0;
    let mut peak: f64 = 0.0;
    // Measured angle stuck at 0 (the stall fault is pushed out of the way).
    for _ in 0..200 {
        let out = c.step(Setpoint::hold(1.0), Some(0.0));
        peak = peak.max(out.temp_b_c);
        assert!(out.temp_b_c <= t_max);
    }
    assert!(peak > t_max - 0.5, "peak {peak}: the cap should be reached");
    // Thesis-literal law: no cap, the estimate goes past T_max.
    let mut c = controller(|p| ControllerParams {
        stall_time_s: 100.0,
        ..p.thesis_literal()
    });
    let mut peak: f64 = 0.0;
    for _ in 0..200 {
        peak = peak.max(c.step(Setpoint::hold(1.0), Some(0.0)).temp_b_c);
    }
    // At I_max = 1.10 A the estimate heads for 20 + I²R/(h A_c) ≈ 128 °C.
    assert!(peak > t_max + 25.0, "peak {peak}");
}

/// The T_max cap takes off the latent heat the motion shows
/// (`latent_stroke_rad`, on by default): while SMA_B is heated and the joint
/// bends 0.6 rad in 3 s, the Joule estimate may run past T_max by what was booked
/// (at most ΔH/c_p ≈ 28.9 °C) and the wire gets more heat; with the book off
/// it stops at T_max. A joint that does not move books nothing (the test
/// above runs the default with the angle stuck at 0).
#[test]
fn the_cap_takes_off_the_latent_heat_the_motion_shows() {
    let run = |stroke: Option<f64>| {
        let mut c = controller(|p| ControllerParams {
            latent_stroke_rad: stroke,
            stall_time_s: 100.0,
            ..p
        });
        let (mut peak, mut most_booked, mut heat_a2) = (0.0f64, 0.0f64, 0.0);
        for k in 0..300 {
            // Still for 1.5 s (the heating dead time), then 0.2 rad/s up to 0.6 rad.
            let theta = (f64::from(k - 30) * 0.01).clamp(0.0, 0.6);
            let out = c.step(Setpoint::hold(1.0), Some(theta));
            let (booked, _) = c.latent_deficits_c();
            if out.current_b_a > 0.0 {
                assert!(out.temp_b_c - booked <= 90.0, "{out:?} less {booked}");
            }
            peak = peak.max(out.temp_b_c);
            most_booked = most_booked.max(booked);
            heat_a2 += out.current_b_a * out.current_b_a;
        }
        (peak, heat_a2, most_booked)
    };
    let (peak, heat, booked) = run(Some(60f64.to_radians()));
    let (peak_off, heat_off, booked_off) = run(None);
    // Today: peak 100.6 °C, at most 11.0 °C booked, 275.6 vs 265.9 A² samples.
    println!(
        "peak {peak:.1} °C, booked at most {booked:.1} °C, {heat:.1} vs {heat_off:.1} A² samples"
    );
    assert_eq!(booked_off, 0.0);
    assert!(peak_off <= 90.0 && peak_off > 89.5, "{peak_off}");
    assert!(
        booked > 5.0 && peak > 95.0 && peak <= 90.0 + 28.9,
        "{peak} {booked}"
    );
    assert!(heat > 1.02 * heat_off, "{heat} vs {heat_off} A² samples");
}

#[test]
fn deadband_and_switch_hysteresis_gate_the_idle_wire() {
    let (wire, p) = table1();
    let cfg = JointConfig::try_new(wire, p).expect("valid");
    let thermal = *cfg.thermal();
    let limits = smartjoint_core::ArbiterLimits {
        max_current_a: p.max_current_a,
        deadband_a2: p.deadband_a2,
        switch_threshold_a2: p.switch_threshold_a2,
        interlock_threshold_c: p.interlock_threshold_c,
        max_temperature_c: p.max_temperature_c,
    };
    let mut arbiter = smartjoint_core::Arbiter::new(limits).expect("valid limits");
    let mut decide = |u: f64| arbiter.decide(u, 20.0, 20.0, &thermal).selection;
    use smartjoint_core::Selection::{Energized, Idle};
    // Deadband: nothing, whatever the history.
    assert_eq!(decide(0.004), Idle);
    // At first both wires are idle: a request must exceed the switch threshold (0.3 A²).
    assert_eq!(decide(0.2), Idle);
    assert_eq!(decide(0.5), Energized(Wire::Bending));
    // The wire in use keeps going down to the deadband.
    assert_eq!(decide(0.01), Energized(Wire::Bending));
    // A small reverse request (sensor noise, a slight overshoot) does not switch wires.
    assert_eq!(decide(-0.2), Idle);
    assert_eq!(decide(-0.31), Energized(Wire::Resetting));
    assert_eq!(decide(0.2), Idle);
    // Thesis-literal: no gates, so the same small reverse request switches at once.
    let mut literal = smartjoint_core::Arbiter::new(smartjoint_core::ArbiterLimits {
        deadband_a2: 0.0,
        switch_threshold_a2: 0.0,
        ..limits
    })
    .expect("valid limits");
    assert_eq!(
        literal.decide(0.5, 20.0, 20.0, &thermal).selection,
        Energized(Wire::Bending)
    );
    assert_eq!(
        literal.decide(-0.01, 20.0, 20.0, &thermal).selection,
        Energized(Wire::Resetting)
    );
}

#[test]
fn bad_measurements_latch_a_fault_with_outputs_off_until_reset() {
    for (meas, reason) in [
        (f64::NAN, FaultReason::NonFiniteMeasurement),
        (f64::INFINITY, FaultReason::NonFiniteMeasurement),
        (f64::NEG_INFINITY, FaultReason::NonFiniteMeasurement),
        (4.0, FaultReason::MeasurementOutOfRange),
        (-1e300, FaultReason::MeasurementOutOfRange),
    ] {
        let mut c = controller(|p| p);
        c.step(Setpoint::hold(0.6), Some(0.0));
        let out = c.step(Setpoint::hold(0.6), Some(meas));
        assert_eq!(out.mode, Mode::Fault(reason));
        assert!(off(&out));
        // Latched: good data does not clear it.
        let out = c.step(Setpoint::hold(0.6), Some(0.0));
        assert_eq!(out.mode, Mode::Fault(reason));
        assert!(off(&out));
        assert_eq!(c.fault(), Some(reason));
        c.reset();
        assert_eq!(c.step(Setpoint::hold(0.6), Some(0.0)).mode, Mode::Bending);
    }
}

#[test]
fn bad_references_latch_a_fault() {
    for r in [f64::NAN, f64::INFINITY, 10.0] {
        let mut c = controller(|p| p);
        let out = c.step(
            Setpoint {
                now_rad: 0.3,
                next_rad: r,
            },
            Some(0.0),
        );
        assert_eq!(out.mode, Mode::Fault(FaultReason::InvalidReference));
        assert!(off(&out));
    }
}

#[test]
fn a_missing_sample_holds_outputs_off_and_too_many_is_a_timeout() {
    let mut c = controller(|p| ControllerParams {
        max_missing_samples: 3,
        ..p
    });
    assert_eq!(c.step(Setpoint::hold(0.6), Some(0.0)).mode, Mode::Bending);
    for _ in 0..3 {
        let out = c.step(Setpoint::hold(0.6), None);
        assert_eq!(out.mode, Mode::MissingSample);
        assert!(off(&out) && out.u_applied_a2 == 0.0);
    }
    // A sample resumes normal control (and resets the count).
    assert_eq!(c.step(Setpoint::hold(0.6), Some(0.05)).mode, Mode::Bending);
    for _ in 0..3 {
        assert_eq!(c.step(Setpoint::hold(0.6), None).mode, Mode::MissingSample);
    }
    let out = c.step(Setpoint::hold(0.6), None);
    assert_eq!(out.mode, Mode::Fault(FaultReason::SensorTimeout));
    assert!(off(&out));
}

#[test]
fn resuming_after_a_gap_is_bumpless() {
    let mut c = controller(|p| p);
    let cfg = *c.config();
    let gamma = cfg.dismc().plant().gamma.x;
    let mut theta = 0.0;
    let mut peak_u: f64 = 0.0;
    for k in 0..400 {
        let meas = if (100..103).contains(&k) {
            None
        } else {
            Some(theta)
        };
        let out = c.step(Setpoint::hold(0.6), meas);
        if k > 103 {
            peak_u = peak_u.max(out.u_requested_a2.abs());
        }
        theta += gamma * out.u_applied_a2 - 0.002 * theta;
    }
    assert!((theta - 0.6).abs() < 2e-3, "θ = {theta}");
    // Holding 0.6 rad against the drift takes 0.0012/Γ ≈ 0.0075 A²; a bump
    // would show as a request near saturation.
    assert!(peak_u < 0.5, "request after the gap {peak_u} A²");
}

#[test]
fn stall_trips_after_the_stall_time_and_not_before() {
    let mut c = controller(|p| ControllerParams {
        stall_time_s: 2.0,
        ..p
    });
    let samples = c.config().stall_samples();
    assert_eq!(samples, 40);
    let mut tripped_at = None;
    // An obstacle: the measured angle never leaves 0.2 rad while the reference asks for 0.7.
    for k in 0..200u32 {
        let out = c.step(Setpoint::hold(0.7), Some(0.2));
        assert!(out.temp_b_c <= 90.0);
        if out.mode == Mode::Fault(FaultReason::Stall) {
            assert!(off(&out));
            tripped_at = Some(k);
            break;
        }
    }
    let k = tripped_at.expect("stall must trip");
    // The request is at I_max² (then the T_max cap) within a few samples;
    // the window is 40 samples after that.
    assert!((40..60).contains(&k), "tripped at sample {k}");
    // Moving joint: never a stall, even at saturation.
    let mut c = controller(|p| ControllerParams {
        stall_time_s: 2.0,
        ..p
    });
    for k in 0..100 {
        let out = c.step(Setpoint::hold(3.0), Some(f64::from(k) * 0.025));
        assert_ne!(out.mode, Mode::Fault(FaultReason::Stall));
    }
}

#[test]
fn joint_array_steps_each_joint_independently() {
    let (wire, p) = table1();
    let cfg = JointConfig::try_new(wire, p).expect("valid");
    let mut array = JointArray::<f64, 2>::new(cfg);
    let mut reference = JointController::new(cfg);
    let outs = array.step(
        &[Setpoint::hold(0.6), Setpoint::hold(0.0)],
        &[Some(0.0), Some(0.6)],
    );
    assert_eq!(outs[0].mode, Mode::Bending);
    assert_eq!(outs[1].mode, Mode::Resetting);
    assert_eq!(outs[0], reference.step(Setpoint::hold(0.6), Some(0.0)));
    // A fault in one joint leaves the other running.
    let outs = array.step(
        &[Setpoint::hold(0.6), Setpoint::hold(0.0)],
        &[Some(f64::NAN), Some(0.6)],
    );
    assert!(matches!(outs[0].mode, Mode::Fault(_)));
    assert_eq!(outs[1].mode, Mode::Resetting);
    // Resetting one state clears its fault alone.
    array.states_mut()[0].reset();
    assert_eq!(array.states()[0].fault(), None);
    assert_eq!(array.states()[1].fault(), None);
}

#[test]
fn a_state_stepped_on_a_shared_config_matches_the_owner() {
    let (wire, p) = table1();
    let cfg = JointConfig::try_new(wire, p).expect("valid");
    let mut owner = JointController::new(cfg);
    let mut state = smartjoint_core::JointState::new(&cfg);
    for k in 0..400 {
        let sp = Setpoint::hold(if k < 200 { 0.5 } else { -0.2 });
        let theta = Some(0.001 * f64::from(k % 37));
        assert_eq!(state.step(&cfg, sp, theta), owner.step(sp, theta));
    }
    assert_eq!(&state, owner.state());
}

#[test]
fn a_state_stepped_with_the_other_law_restarts_it() {
    let (wire, p) = table1();
    let dismc = JointConfig::try_new(wire, p).expect("valid");
    let pid = JointConfig::try_new(wire, p.pid(PidGains::baseline())).expect("valid");
    let mut state = smartjoint_core::JointState::new(&dismc);
    state.step(&dismc, Setpoint::hold(0.4), Some(0.0));
    // The PID's first sample from a fresh law, no fault, as a fresh PID state.
    let fresh = smartjoint_core::JointState::new(&pid).step(&pid, Setpoint::hold(0.4), Some(0.0));
    let out = state.step(&pid, Setpoint::hold(0.4), Some(0.0));
    assert!(!matches!(out.mode, Mode::Fault(_)));
    assert_eq!(out.u_requested_a2, fresh.u_requested_a2);
}

#[test]
fn pid_baseline_runs_on_the_same_arbiter_and_tracks_the_nominal_plant() {
    // The thesis' gain (no latent heat): the baseline gains are tuned on it.
    let mut c = controller(|p| {
        ControllerParams {
            latent_heat_j_kg: 0.0,
            ..p
        }
        .pid(PidGains::baseline())
    });
    let gamma = c.config().dismc().plant().gamma.x;
    let mut theta = 0.0;
    let mut both_on = false;
    for k in 0..1200 {
        let r = if k < 600 { 0.3 } else { 0.1 };
        let out = c.step(Setpoint::hold(r), Some(theta));
        both_on |= out.current_b_a > 0.0 && out.current_r_a > 0.0;
        assert_eq!(out.eta_rad, 0.0);
        theta += gamma * out.u_applied_a2 - 0.002 * theta;
        if k == 599 {
            assert!(
                (theta - 0.3).abs() < 5e-3,
                "θ = {theta} at the end of the first level"
            );
        }
    }
    assert!(!both_on);
    // Downward, the request for SMA_R stays under the switch threshold for a
    // while, so the cooling drift does most of the work: within 10 mrad.
    assert!((theta - 0.1).abs() < 0.01, "θ = {theta}");
    // Same faults as the DISMC.
    assert_eq!(
        c.step(Setpoint::hold(0.1), Some(f64::NAN)).mode,
        Mode::Fault(FaultReason::NonFiniteMeasurement)
    );
    // Bad gains are rejected with the field's name.
    let (wire, p) = table1();
    let bad = p.pid(PidGains {
        kp_a2_per_rad: -1.0,
        ..PidGains::baseline()
    });
    assert_eq!(
        JointConfig::try_new(wire, bad).unwrap_err().field(),
        "kp_a2_per_rad"
    );
}

/// A window that falls away ahead while the law still bends: SMA_B goes off
/// and SMA_R is heated, up to the pre-heat temperature and no further; with
/// the window cut short the same controller leaves SMA_R cold.
#[test]
fn a_coming_reversal_preheats_the_antagonist_and_stops_the_active_wire() {
    let (wire, p) = table1();
    let p = ControllerParams {
        interlock_threshold_c: None,
        ..p
    };
    let preview = p.preview.expect("the default previews");
    let target = preview.preheat_c.expect("a pre-heat target");
    let cfg = JointConfig::try_new(wire, p).expect("valid");
    let theta = 0.60;
    // r_k = 0.7 (above θ: the law bends), then a fall to 0.3 rad in 2 s.
    let window: Vec<f64> = (1..=preview.window_samples)
        .map(|i| 0.3f64.max(0.7 - 0.01 * f64::from(i)))
        .collect();
    let mut c = JointController::with_temperatures(cfg, 70.0, 20.0).expect("valid");
    let mut heated = false;
    for _ in 0..200 {
        let out = c.step_preview(0.7, &window, Some(theta));
        match out.mode {
            Mode::Preheating(Wire::Resetting) => {
                heated = true;
                assert_eq!(out.current_b_a, 0.0, "{out:?}");
                assert!(out.current_r_a > 0.0, "{out:?}");
            }
            // At the target the law takes over again.
            Mode::Bending | Mode::Idle => assert!(heated, "pre-heats first: {out:?}"),
            m => panic!("unexpected {m:?}"),
        }
        assert!(out.temp_r_c <= target + 1e-6, "{out:?}");
    }
    assert!(heated);
    assert!(
        c.temperatures_c().1 > target - 1.0,
        "SMA_R reached its target"
    );
    let mut c = JointController::with_temperatures(cfg, 70.0, 20.0).expect("valid");
    let short = &window[..window.len() - 1];
    let out = c.step_preview(0.7, short, Some(theta));
    assert!(
        !matches!(out.mode, Mode::Preheating(_)) && out.current_r_a == 0.0,
        "{out:?}"
    );
}

/// A preview window with a NaN in it is an invalid reference: latched off.
#[test]
fn a_non_finite_preview_value_latches_invalid_reference() {
    let mut c = controller(|p| p);
    let n = c
        .config()
        .params()
        .preview
        .expect("previews")
        .window_samples as usize;
    let mut window = vec![0.2; n];
    window[n - 1] = f64::NAN;
    let out = c.step_preview(0.2, &window, Some(0.2));
    assert_eq!(out.mode, Mode::Fault(FaultReason::InvalidReference));
    assert!(off(&out));
}

/// Readings of a wire whose resistance differs from the model's converge
/// to it over a few samples, and a reading at a low current (where a
/// readback's last digit is a larger share of the voltage) weighs less.
#[test]
fn measured_resistance_converges_and_low_currents_weigh_less() {
    let (wire, p) = table1();
    let cfg = JointConfig::try_new(wire, p).expect("valid");
    let mut c = JointController::new(cfg);
    let mut first_move = None;
    for k in 0..40 {
        let out = c.step(Setpoint::hold(0.6), Some(0.0));
        let i = out.current_b_a;
        assert!(i > 0.5, "sample {k}: {i} A");
        let before = c.resistances_ohm().0;
        c.record_power(Some(i * i * 1.08), Some(0.0));
        first_move.get_or_insert(c.resistances_ohm().0 - before);
    }
    let r = c.resistances_ohm().0;
    assert!((r - 1.08).abs() < 1.08 * 0.01, "after 40 readings: {r} Ω");
    // At 0.25 A a reading carries (0.25 / 0.5)² = a quarter of the weight.
    let mut c = JointController::new(cfg);
    let out = c.step(Setpoint::hold(0.6), Some(0.0));
    assert!(out.current_b_a > 0.25);
    // A controller saturated at 0.25 A gives the low-current reading.
    let capped = JointConfig::try_new(
        wire,
        ControllerParams {
            max_current_a: 0.25,
            ..p
        },
    )
    .expect("valid");
    let mut low = JointController::new(capped);
    let out_low = low.step(Setpoint::hold(0.6), Some(0.0));
    assert!((out_low.current_b_a - 0.25).abs() < 1e-12);
    low.record_power(Some(0.25 * 0.25 * 1.08), Some(0.0));
    c.record_power(Some(out.current_b_a * out.current_b_a * 1.08), Some(0.0));
    let full = c.resistances_ohm().0 - wire.resistance_ohm;
    let quarter = low.resistances_ohm().0 - wire.resistance_ohm;
    assert!((full - 0.2 * 0.18).abs() < 1e-12, "{full}");
    assert!((quarter - 0.25 * full).abs() < 1e-12, "{quarter}");
    assert!(first_move.is_some_and(|m| (m - full).abs() < 1e-12));
}

/// The supply's power reading replaces I² R_nominal in the last sample's
/// update, and P / I² becomes the resistance of the next samples' estimate
/// and cap; readings that cannot be right are ignored.
#[test]
fn measured_power_corrects_the_estimate_and_the_resistance() {
    let (wire, p) = table1();
    let cfg = JointConfig::try_new(wire, p).expect("valid");
    let thermal = *cfg.thermal();
    let mut c = JointController::new(cfg);
    let out = c.step(Setpoint::hold(0.6), Some(0.0));
    assert_eq!(out.mode, Mode::Bending);
    let i = out.current_b_a;
    // The nominal estimate first …
    assert!((out.temp_b_c - thermal.next_c(20.0, i)).abs() < 1e-12);
    // … then the wire turns out to be 0.72 Ω: less heat than the model says.
    c.record_power(Some(i * i * 0.72), Some(0.0));
    let (temp_b, _) = c.temperatures_c();
    assert!((temp_b - thermal.next_with_power_c(20.0, i * i * 0.72)).abs() < 1e-12);
    assert!(temp_b < out.temp_b_c);
    // One reading at ≥ 0.5 A moves the resistance a fifth of the way (a
    // readback's last digit is averaged out over several).
    assert!(i >= 0.5, "{i} A");
    let moved = wire.resistance_ohm + 0.2 * (0.72 - wire.resistance_ohm);
    assert!((c.resistances_ohm().0 - moved).abs() < 1e-12);
    assert_eq!(
        c.resistances_ohm().1,
        wire.resistance_ohm,
        "SMA_R carried no current"
    );
    // The next sample predicts with that resistance.
    let out = c.step(Setpoint::hold(0.6), Some(0.0));
    let model = thermal.with_resistance(moved);
    assert!((out.temp_b_c - model.next_c(temp_b, out.current_b_a)).abs() < 1e-12);
    // Readings that cannot be right leave the estimate and the resistance alone.
    let before = (c.temperatures_c(), c.resistances_ohm());
    let i = out.current_b_a;
    // 0.4 Ω and 2 Ω are under half and over twice the nominal 0.9 Ω.
    for bad in [
        f64::NAN,
        -1.0,
        f64::INFINITY,
        i * i * 0.01,
        i * i * 0.4,
        i * i * 2.0,
        i * i * 50.0,
    ] {
        c.record_power(Some(bad), None);
        assert_eq!((c.temperatures_c(), c.resistances_ohm()), before, "{bad}");
    }
    // Power on a wire that was asked for no current: distrusted.
    c.record_power(None, Some(0.5));
    assert_eq!((c.temperatures_c(), c.resistances_ohm()), before);
    // Switched off, the readings are ignored.
    let cfg = JointConfig::try_new(
        wire,
        ControllerParams {
            power_feedback: false,
            ..p
        },
    )
    .expect("valid");
    let mut c = JointController::new(cfg);
    let out = c.step(Setpoint::hold(0.6), Some(0.0));
    c.record_power(Some(out.current_b_a * out.current_b_a * 0.72), None);
    assert_eq!(c.temperatures_c().0, out.temp_b_c);
}

/// The T_max cap uses the measured resistance: a wire measured at 0.72 Ω may
/// take more current before its estimate reaches the cap, one at 1.3 Ω less,
/// and the estimate corrected by the readings stays at it once the averaged
/// resistance has caught up.
#[test]
fn the_temperature_cap_uses_the_measured_resistance() {
    let (wire, p) = table1();
    let cfg = JointConfig::try_new(wire, p).expect("valid");
    let t_max = p.max_temperature_c.expect("a cap");
    let run = |r: Option<f64>| {
        let mut c = JointController::with_temperatures(cfg, 89.0, 20.0).expect("valid");
        let mut i_last = 0.0;
        for k in 0..20 {
            let out = c.step(Setpoint::hold(1.0), Some(0.0));
            assert!(out.temp_b_c <= t_max, "{out:?}");
            if let Some(r) = r {
                c.record_power(Some(out.current_b_a * out.current_b_a * r), None);
                // The first reading is the first news of the resistance, and
                // the estimator averages the readings: from the second sample
                // on the corrected estimate passes the cap by at most half a
                // degree, and by nothing once the average has caught up.
                let over = c.temperatures_c().0 - t_max;
                assert!(k == 0 || over <= 0.5, "sample {k}: {over} °C over");
                assert!(k < 15 || over <= 0.02, "sample {k}: {over} °C over");
            }
            i_last = out.current_b_a;
        }
        i_last
    };
    let nominal = run(None);
    let measured = run(Some(0.72));
    assert!(measured > nominal * 1.05, "{measured} vs {nominal}");
    // A wire of more resistance than the model's: the cap keeps the
    // corrected estimate at T_max (with the nominal R it would overshoot).
    let hot = run(Some(1.3));
    assert!(hot < nominal, "{hot} vs {nominal}");
}

/// A reference that keeps moving beyond what the joint reaches (the wire at
/// its T_max cap, the angle still) is given up in that direction instead of
/// tripping the stall fault, and taken up again once it comes back within
/// reach; switched off, the same run trips the stall fault.
#[test]
fn a_moving_reference_out_of_reach_is_given_up_not_a_stall() {
    let (wire, p) = table1();
    let run = |p: ControllerParams<f64>| {
        let cfg = JointConfig::try_new(wire, p).expect("valid");
        let mut c = JointController::with_temperatures(cfg, 89.5, 20.0).expect("valid");
        let mut given_up_at = None;
        let mut released_at = None;
        // Up from 0.7 rad for 10 s, then down below the stuck angle (0.2 rad).
        for k in 0..400u32 {
            let r = |k: u32| {
                let k = f64::from(k);
                if k < 200.0 {
                    0.7 + 0.001 * k
                } else {
                    0.9 - 0.005 * (k - 200.0)
                }
            };
            let out = c.step(
                Setpoint {
                    now_rad: r(k),
                    next_rad: r(k + 1),
                },
                Some(0.2),
            );
            if let Mode::Fault(reason) = out.mode {
                return (given_up_at, released_at, Some(reason));
            }
            match (c.unreachable(), given_up_at) {
                (Some((w, reached)), None) => {
                    assert_eq!((w, reached), (Wire::Bending, 0.2));
                    given_up_at = Some(k);
                }
                (None, Some(_)) if released_at.is_none() => {
                    assert!(r(k) < 0.2, "released at {}", r(k));
                    released_at = Some(k);
                }
                _ => {}
            }
        }
        (given_up_at, released_at, None)
    };
    let (given_up, released, fault) = run(p);
    assert_eq!(fault, None);
    // 1 s at the cap: 20 samples once the estimate has reached it.
    assert!(
        given_up.is_some_and(|k| (20..40).contains(&k)),
        "{given_up:?}"
    );
    assert!(released.is_some(), "taken up again");
    let (_, _, fault) = run(ControllerParams {
        unreachable_time_s: None,
        ..p
    });
    assert_eq!(fault, Some(FaultReason::Stall));
}

/// `reachable_range_rad` clamps the reference before the law sees it.
#[test]
fn the_reachable_range_clamps_the_reference() {
    let clamped = controller(|p| ControllerParams {
        reachable_range_rad: Some([0.05, 0.5]),
        ..p
    });
    let plain = controller(|p| p);
    for (r, seen) in [(0.9, 0.5), (-0.3, 0.05), (0.3, 0.3)] {
        let (mut a, mut b) = (clamped, plain);
        assert_eq!(
            a.step(Setpoint::hold(r), Some(0.2)),
            b.step(Setpoint::hold(seen), Some(0.2)),
            "{r}"
        );
    }
    let (wire, p) = table1();
    for bad in [[0.5, 0.5], [0.6, 0.1], [f64::NAN, 1.0]] {
        let e = JointConfig::try_new(
            wire,
            ControllerParams {
                reachable_range_rad: Some(bad),
                ..p
            },
        )
        .expect_err("refused");
        assert!(format!("{e}").contains("reachable_range_rad"), "{e}");
    }
}

/// Before an interlock wait the law aims at the mean of the reference over
/// the wait; nothing when no wait comes, when aiming is off or the window is
/// too short.
#[test]
fn the_aim_before_a_wait_is_the_mean_over_the_wait() {
    let (wire, p) = table1();
    let pv = smartjoint_core::PreviewParams {
        aim_samples: 10,
        ..p.preview.expect("previews")
    };
    // A peak at 0.7 rad 15 samples ahead, then a fall below the angle (0.55).
    let window: Vec<f64> = (1..=60)
        .map(|i| 0.7 - 0.01 * (f64::from(i) - 15.0).abs())
        .collect();
    let lead = 30;
    let aim = pv
        .hold_aim(0.55, 0.55, &window, lead, Wire::Bending)
        .expect("a wait 40 samples ahead");
    let mean = window[10..40].iter().sum::<f64>() / 30.0;
    assert!((aim - mean).abs() < 1e-12, "{aim} vs {mean}");
    assert!(aim > 0.55);
    // No wait coming in the resetting direction; aiming off; a short window.
    assert_eq!(
        pv.hold_aim(0.55, 0.55, &window, lead, Wire::Resetting),
        None
    );
    let off = smartjoint_core::PreviewParams {
        aim_samples: 0,
        ..pv
    };
    assert_eq!(off.hold_aim(0.55, 0.55, &window, lead, Wire::Bending), None);
    assert_eq!(
        pv.hold_aim(0.55, 0.55, &window[..39], lead, Wire::Bending),
        None
    );
    // A configuration that aims beyond its own window is refused.
    let bad = ControllerParams {
        preview: Some(smartjoint_core::PreviewParams {
            aim_samples: pv.window_samples,
            ..pv
        }),
        ..p
    };
    let e = JointConfig::try_new(wire, bad).expect_err("refused");
    assert!(format!("{e}").contains("preview.aim_samples"), "{e}");
}

/// A held reference just past where the joint stops (the end of its stroke,
/// within `unreachable_margin_rad`) is given up, not a stall; one farther
/// away is an obstacle and trips the stall fault.
#[test]
fn a_held_reference_just_past_the_stroke_is_given_up_an_obstacle_is_a_stall() {
    let (wire, p) = table1();
    let cfg = JointConfig::try_new(wire, p).expect("valid");
    let run = |reference: f64| {
        let mut c = JointController::with_temperatures(cfg, 89.5, 20.0).expect("valid");
        for _ in 0..400 {
            let out = c.step(Setpoint::hold(reference), Some(0.9));
            if let Mode::Fault(reason) = out.mode {
                return (Some(reason), c.unreachable());
            }
        }
        (None, c.unreachable())
    };
    assert_eq!(run(0.95), (None, Some((Wire::Bending, 0.9))));
    assert_eq!(
        run(0.9 + p.unreachable_margin_rad + 0.05).0,
        Some(FaultReason::Stall)
    );
}

/// With the interlock, a wait before a peak starts where holding errs least
/// (3/8 of the wait before the top on a parabola), later than the centred
/// rule; before a step both rules stop the wire at the same sample.
#[test]
fn interlock_waits_are_timed_by_least_squares() {
    let (_, p) = table1();
    let ls = p.preview.expect("previews");
    assert!(ls.least_squares_waits, "on by default");
    let centred = smartjoint_core::PreviewParams {
        least_squares_waits: false,
        ..ls
    };
    let lead = 40u32;
    // r(t) = 0.7 − 1e-4 (t − 100)², samples; the joint tracks it until it stops.
    let r = |t: f64| 0.7 - 1e-4 * (t - 100.0) * (t - 100.0);
    let first_stop = |pv: &smartjoint_core::PreviewParams<f64>, step: bool| {
        (0..200u32).find(|&k| {
            let at = |t: f64| {
                if step {
                    if t < 100.0 {
                        0.6
                    } else {
                        0.1
                    }
                } else {
                    r(t)
                }
            };
            let theta = at(f64::from(k));
            let window: Vec<f64> = (1..=300).map(|i| at(f64::from(k + i))).collect();
            pv.coming_wire(theta, theta, &window, lead, Some(Wire::Bending), true)
                == Some(Wire::Resetting)
        })
    };
    // Centred: r_{k+40} falls below r_k by the band at k ≈ 100 − 20 + 5 (the band).
    let c = first_stop(&centred, false).expect("the centred rule stops");
    let l = first_stop(&ls, false).expect("the least-squares rule stops");
    assert!((75..=90).contains(&c), "centred stop at {c}");
    assert!(l > c, "least squares {l} vs centred {c}");
    assert!((83..=87).contains(&l), "3/8 of 40 before the top: {l}");
    // Without the interlock the switch is no wait: the centred rule applies.
    let k = c;
    let theta = r(f64::from(k));
    let window: Vec<f64> = (1..=300).map(|i| r(f64::from(k + i))).collect();
    assert_eq!(
        ls.coming_wire(theta, theta, &window, lead, Some(Wire::Bending), false),
        Some(Wire::Resetting)
    );
    // Before a step down at 100: both stop at 100 − 40.
    assert_eq!(first_stop(&centred, true), Some(60));
    assert_eq!(first_stop(&ls, true), Some(60));
    // A window too short for the comparison never starts a wait.
    assert!(!ls.worth_waiting(theta, &window[..40], lead));
}

/// The nonlinear feed-forward adds, on a rising reference, the I² that brings
/// SMA_B's estimate in `feed_forward_s` to the temperature Eq. 11 gives for
/// the reference that far ahead; nothing on a falling one; and while a wait
/// holds SMA_B back the law is told that its own share was what it applied
/// (the wait took the feed-forward first), so its observer and surface run
/// exactly as without the feed-forward.
#[test]
fn the_feed_forward_heats_toward_the_temperature_of_the_reference_ahead() {
    let (wire, p) = table1();
    let with_ff = ControllerParams {
        feed_forward_s: Some(1.0),
        ..p
    };
    let cfg = JointConfig::try_new(wire, with_ff).expect("valid");
    let window = |from: f64, slope: f64| -> Vec<f64> {
        (1..=400).map(|i| from + slope * f64::from(i)).collect()
    };
    // Rising 0.5 mrad per sample: 20 samples (1 s) ahead the reference is 0.01 rad up.
    let rising = window(0.1, 5e-4);
    let mut a = JointController::new(cfg);
    let mut b = controller(|p| p);
    let (oa, ob) = (
        a.step_preview(0.1, &rising, Some(0.1)),
        b.step_preview(0.1, &rising, Some(0.1)),
    );
    let plant = cfg.plant();
    let th = cfg.thermal();
    let target_c =
        wire.austenite_start_c + (1.0 - rising[19] / plant.stroke_rad).acos() / plant.a_a_per_c;
    let decay_20 = th.decay.powi(20);
    let expected =
        (target_c - th.ambient_c) / (th.rise_c_per_a2 * (1.0 - decay_20) / (1.0 - th.decay));
    let added = oa.u_requested_a2 - ob.u_requested_a2;
    assert!(expected > 0.01, "{expected} A²");
    assert!(
        (added - expected).abs() < 1e-9,
        "added {added}, expected {expected} A²"
    );
    // Falling: none.
    let falling = window(0.3, -5e-4);
    let mut a = JointController::new(cfg);
    let mut b = controller(|p| p);
    let (oa, ob) = (
        a.step_preview(0.3, &falling, Some(0.3)),
        b.step_preview(0.3, &falling, Some(0.3)),
    );
    assert_eq!(oa.u_requested_a2, ob.u_requested_a2);
    // A hot SMA_R: the interlock holds SMA_B back; the laws stay identical.
    let cfg_plain = JointConfig::try_new(wire, p).expect("valid");
    let mut a = JointController::with_temperatures(cfg, 20.0, 60.0).expect("valid");
    let mut b = JointController::with_temperatures(cfg_plain, 20.0, 60.0).expect("valid");
    let mut waited = 0;
    for k in 0..400 {
        let now = 0.1 + 5e-4 * f64::from(k);
        let ahead = window(now, 5e-4);
        let (oa, ob) = (
            a.step_preview(now, &ahead, Some(0.1)),
            b.step_preview(now, &ahead, Some(0.1)),
        );
        if oa.mode != Mode::Waiting(Wire::Bending) {
            break;
        }
        assert!(off(&oa));
        assert!(
            oa.u_requested_a2 > ob.u_requested_a2,
            "the feed-forward is asked for"
        );
        assert_eq!(
            (oa.eta_rad, oa.d_hat_rad),
            (ob.eta_rad, ob.d_hat_rad),
            "sample {k}"
        );
        waited += 1;
    }
    assert!(waited > 20, "waited {waited} samples");
}

/// Without an SMA_R (the single-wire bench), a reference below the angle
/// idles the controller instead of heating output 2: SMA_R's current stays 0
/// and its estimate at ambient, the law is told nothing was applied, and when
/// the reference rises again SMA_B heats at once. With an SMA_R the same
/// history heats it, and SMA_B then waits for the interlock.
#[test]
fn without_a_resetting_wire_a_reset_request_idles() {
    let history = |resetting_wire: bool| {
        let mut c = controller(|p| ControllerParams {
            resetting_wire,
            preview: None,
            interlock_threshold_c: Some(26.0),
            ..p
        });
        let mut outs: Vec<_> = (0..40)
            .map(|_| c.step(Setpoint::hold(0.2), Some(0.35)))
            .collect();
        outs.extend((0..10).map(|_| c.step(Setpoint::hold(0.6), Some(0.35))));
        outs
    };
    let (with, without) = (history(true), history(false));
    let ambient = WireParams::<f64>::thesis_table1().ambient_c;
    assert!(with[..40]
        .iter()
        .any(|o| o.mode == Mode::Resetting && o.current_r_a > 0.0));
    assert!(with[40..]
        .iter()
        .all(|o| o.mode == Mode::Waiting(Wire::Bending) && off(o)));
    for o in &without[..40] {
        assert_eq!(o.mode, Mode::Idle, "{o:?}");
        assert!(off(o) && o.u_applied_a2 == 0.0, "{o:?}");
    }
    assert!(without
        .iter()
        .all(|o| o.current_r_a == 0.0 && o.temp_r_c == ambient));
    assert_eq!(without[40].mode, Mode::Bending, "{:?}", without[40]);
    assert!(without[40].current_b_a > 0.0);
}

#[test]
fn a_joint_state_fits_firmware_ram_budget() {
    // Issue 29's budget: a joint's RAM at most 320 B in f32 (the
    // configuration, 464 B, may be shared or kept in flash).
    let bytes = core::mem::size_of::<smartjoint_core::JointState<f32>>();
    assert!(bytes <= 320, "JointState<f32> is {bytes} bytes");
}
