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
    let single = JointController::new(cfg);
    let mut array = JointArray::new([single, single]);
    let mut reference = single;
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
}

#[test]
fn pid_baseline_runs_on_the_same_arbiter_and_tracks_the_nominal_plant() {
    let mut c = controller(|p| p.pid(PidGains::baseline()));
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
