//! Property tests of the controller's safety invariants, at least 1,000 cases each
//! (more with PROPTEST_CASES=N). Inputs include NaN, ±∞, huge values and
//! missing samples.

use nalgebra::{RealField, SMatrix, Vector1};
use proptest::prelude::*;
use smartjoint_core::{
    AntiWindup, ControllerParams, Dismc, DismcConfig, GainForm, JointConfig, JointController, Mode,
    PidGains, PreviewParams, Setpoint, ThermalBound, ThermalModel, ThermalUncertainty, Wire,
    WireParams,
};

fn config() -> ProptestConfig {
    let mut c = ProptestConfig::default();
    c.cases = c.cases.max(1000);
    c
}

/// A measured angle: mostly plausible, sometimes absurd or missing.
fn measurement() -> impl Strategy<Value = Option<f64>> {
    prop_oneof![
        12 => (-0.5f64..1.5).prop_map(Some),
        1 => Just(None),
        1 => Just(Some(f64::NAN)),
        1 => Just(Some(f64::INFINITY)),
        1 => Just(Some(f64::NEG_INFINITY)),
        1 => Just(Some(1e300)),
        1 => Just(Some(-f64::MAX)),
        1 => (-10.0f64..10.0).prop_map(Some),
    ]
}

/// A reference value: mostly plausible, sometimes absurd.
fn reference_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        14 => -0.2f64..1.2,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(-1e308),
        1 => Just(f64::MIN_POSITIVE),
    ]
}

#[derive(Debug, Clone)]
struct Case {
    convection: f64,
    resistance: f64,
    a_s: f64,
    span: f64,
    g: f64,
    dob: bool,
    filter: f64,
    /// κ, the share of d̂ the law compensates.
    weight: f64,
    back_calc: bool,
    thesis_gain: bool,
    i_max: f64,
    t_max_above_af: Option<f64>,
    interlock: Option<f64>,
    deadband: f64,
    switch_extra: f64,
    stall_time: f64,
    start_b: f64,
    start_r: f64,
    pid: Option<(f64, f64, f64, bool)>,
    /// (window samples, reversal band rad, pre-heat °C above ambient); the
    /// window each sample gets is the drawn future of `now`.
    preview: Option<(u32, f64, Option<f64>)>,
    steps: Vec<(f64, f64, Option<f64>, bool)>,
    /// Per step, the power readings after it as × I² R_nominal (any value,
    /// NaN and negative included); empty: no readings at all.
    power: Vec<Option<(f64, f64)>>,
    /// (relative uncertainty of h and c_p, ambient margin °C) of the cap's bound.
    thermal_uncertainty: Option<(f64, f64)>,
    /// Horizon of the nonlinear feed-forward, s.
    feed_forward: Option<f64>,
    /// Whether an SMA_R is wired.
    resetting_wire: bool,
    /// The stroke the latent heat is booked over, rad.
    latent_stroke: Option<f64>,
}

/// A power reading factor: mostly plausible, sometimes absurd.
fn power_factor() -> impl Strategy<Value = f64> {
    prop_oneof![
        10 => 0.5f64..1.5,
        1 => Just(f64::NAN),
        1 => Just(-1.0),
        1 => Just(f64::INFINITY),
        1 => 0.0f64..20.0,
    ]
}

fn case() -> impl Strategy<Value = Case> {
    (
        (20.0f64..500.0, 0.3f64..3.0, 25.0f64..50.0, 5.0f64..40.0),
        (
            0.02f64..1.95,
            any::<bool>(),
            0.0f64..0.95,
            any::<bool>(),
            any::<bool>(),
            0.0f64..=1.0,
        ),
        (
            0.3f64..4.0,
            proptest::option::of(5.0f64..60.0),
            proptest::option::of(21.0f64..40.0),
        ),
        (
            0.0f64..0.05,
            0.0f64..0.3,
            0.05f64..5.0,
            0.0f64..1.0,
            0.0f64..1.0,
        ),
        proptest::option::of((0.0f64..20.0, 0.0f64..10.0, 0.0f64..1.0, any::<bool>())),
        proptest::option::of((1u32..40, 0.0f64..0.05, proptest::option::of(0.0f64..80.0))),
        proptest::collection::vec(
            (
                reference_value(),
                reference_value(),
                measurement(),
                proptest::bool::weighted(0.02),
            ),
            1..300,
        ),
        prop_oneof![
            Just(Vec::new()),
            proptest::collection::vec(proptest::option::of((power_factor(), power_factor())), 300),
        ],
        proptest::option::of((0.0f64..0.9, 0.0f64..4.0)),
        proptest::option::of(0.05f64..20.0),
        proptest::bool::weighted(0.8),
        proptest::option::of(0.05f64..3.0),
    )
        .prop_map(
            |(
                w,
                l,
                lim,
                gates,
                pid,
                preview,
                steps,
                power,
                thermal_uncertainty,
                feed_forward,
                resetting_wire,
                latent_stroke,
            )| {
                Case {
                    convection: w.0,
                    resistance: w.1,
                    a_s: w.2,
                    span: w.3,
                    g: l.0,
                    dob: l.1,
                    filter: l.2,
                    weight: l.5,
                    back_calc: l.3,
                    thesis_gain: l.4,
                    i_max: lim.0,
                    t_max_above_af: lim.1,
                    interlock: lim.2,
                    deadband: gates.0,
                    switch_extra: gates.1,
                    stall_time: gates.2,
                    start_b: gates.3,
                    start_r: gates.4,
                    pid,
                    preview,
                    steps,
                    power,
                    thermal_uncertainty,
                    feed_forward,
                    resetting_wire,
                    latent_stroke,
                }
            },
        )
}

fn cv<T: RealField + Copy>(x: f64) -> T {
    nalgebra::convert(x)
}

/// Builds the controller of a case in T; returns it with (I_max, T_max, threshold).
fn build<T: RealField + Copy>(case: &Case) -> (JointController<T>, T, Option<T>, Option<T>) {
    let wire = WireParams::<T> {
        convection_w_m2_c: cv(case.convection),
        resistance_ohm: cv(case.resistance),
        austenite_start_c: cv(case.a_s),
        austenite_finish_c: cv(case.a_s + case.span),
        ..WireParams::thesis_table1()
    };
    let t_max = case
        .t_max_above_af
        .map(|dt| wire.austenite_finish_c + cv(dt));
    let params = ControllerParams::<T> {
        integral_gain: cv(case.g),
        dob_enabled: case.dob,
        dob_filter: cv(case.filter),
        dob_weight: cv(case.weight),
        anti_windup: if case.back_calc {
            AntiWindup::BackCalculation
        } else {
            AntiWindup::None
        },
        gain_form: if case.thesis_gain {
            GainForm::ThesisEq12
        } else {
            GainForm::Exact
        },
        max_current_a: cv(case.i_max),
        max_temperature_c: t_max,
        interlock_threshold_c: case.interlock.map(cv),
        deadband_a2: cv(case.deadband),
        switch_threshold_a2: cv(case.deadband + case.switch_extra),
        stall_time_s: cv(case.stall_time),
        preview: case.preview.map(|(window, band, preheat)| PreviewParams {
            window_samples: window,
            reversal_band_rad: cv(band),
            preheat_c: preheat.map(|dt| wire.ambient_c + cv(dt)),
            // Drawn from the band too: 0 (off) up to half the window.
            aim_samples: (band * 1e3) as u32 % (window / 2 + 1),
            least_squares_waits: window % 2 == 0,
        }),
        thermal_uncertainty: case
            .thermal_uncertainty
            .map(|(u, margin)| ThermalUncertainty {
                relative: cv(u),
                ambient_margin_c: cv(margin),
            }),
        feed_forward_s: case.feed_forward.map(cv),
        resetting_wire: case.resetting_wire,
        latent_stroke_rad: case.latent_stroke.map(cv),
        ..ControllerParams::for_wire(&wire)
    };
    let params = match case.pid {
        Some((kp, ki, kd, ff)) => params.pid(PidGains {
            kp_a2_per_rad: cv(kp),
            ki_a2_per_rad_s: cv(ki),
            kd_a2_s_per_rad: cv(kd),
            feed_forward: ff,
        }),
        None => params,
    };
    let cfg = JointConfig::try_new(wire, params).expect("the strategy only draws valid parameters");
    let hi = t_max.unwrap_or(cv(150.0));
    let start = |f: f64| wire.ambient_c + (hi - wire.ambient_c) * cv(f);
    let ctl = JointController::with_temperatures(cfg, start(case.start_b), start(case.start_r))
        .expect("start temperatures are in range");
    (ctl, cv(case.i_max), t_max, case.interlock.map(cv))
}

/// Steps a case and checks every per-sample invariant; returns the outputs.
fn check_invariants<T: RealField + Copy>(case: &Case) -> Result<(), TestCaseError> {
    let (mut ctl, i_max, t_max, threshold) = build::<T>(case);
    let (mut prev_b, mut prev_r) = ctl.temperatures_c();
    let preheat_c = ctl.config().params().preview.and_then(|p| p.preheat_c);
    let mut ahead: Vec<T> = Vec::new();
    for (k, &(now, next, meas, reset)) in case.steps.iter().enumerate() {
        if reset {
            ctl.reset();
        }
        let out = match case.preview {
            // r_{k+1} is the drawn `next`, the rest the drawn future (short near the end).
            Some((window, ..)) => {
                ahead.clear();
                ahead.push(cv::<T>(next));
                let future = case.steps.iter().skip(k + 2).take(window as usize - 1);
                ahead.extend(future.map(|s| cv::<T>(s.0)));
                ctl.step_preview(cv::<T>(now), &ahead, meas.map(cv::<T>))
            }
            None => {
                let sp = Setpoint {
                    now_rad: cv::<T>(now),
                    next_rad: cv::<T>(next),
                };
                ctl.step(sp, meas.map(cv::<T>))
            }
        };
        let zero = T::zero();
        // Pre-heating drives only its wire, and only up to its target.
        if let Mode::Preheating(wire) = out.mode {
            let (own, other, before) = match wire {
                Wire::Bending => (out.temp_b_c, out.current_r_a, prev_b),
                Wire::Resetting => (out.temp_r_c, out.current_b_a, prev_r),
            };
            prop_assert!(
                other == zero,
                "pre-heating drives the other wire: {:?}",
                out
            );
            if let Some(target) = preheat_c {
                let slack = (target.abs() + T::one()) * cv(1e-4);
                prop_assert!(
                    own <= target.max(before) + slack,
                    "pre-heated past {:?}: {:?}",
                    target,
                    out
                );
            }
        }
        // Without an SMA_R, nothing ever drives or waits on output 2.
        if !case.resetting_wire {
            prop_assert!(
                out.current_r_a == zero
                    && !matches!(
                        out.mode,
                        Mode::Resetting | Mode::Preheating(Wire::Resetting)
                    ),
                "SMA_R driven without one: {:?}",
                out
            );
        }
        // Never both wires energized.
        prop_assert!(
            out.current_b_a == zero || out.current_r_a == zero,
            "both on: {:?}",
            out
        );
        // 0 ≤ I ≤ I_max and every output finite.
        for i in [out.current_b_a, out.current_r_a] {
            prop_assert!(
                i >= zero && i <= i_max,
                "current {:?} outside [0, {:?}]",
                i,
                i_max
            );
        }
        for v in [
            out.u_requested_a2,
            out.u_applied_a2,
            out.temp_b_c,
            out.temp_r_c,
            out.eta_rad,
            out.d_hat_rad,
        ] {
            prop_assert!(v.is_finite(), "non-finite output {:?}", out);
        }
        // No activation while the antagonist is above the threshold.
        if let Some(th) = threshold {
            if out.current_b_a > zero {
                prop_assert!(prev_r <= th, "SMA_B on with SMA_R at {:?}", prev_r);
            }
            if out.current_r_a > zero {
                prop_assert!(prev_b <= th, "SMA_R on with SMA_B at {:?}", prev_b);
            }
        }
        // The latent heat booked lies in [0, ΔH/c_p], and none without a stroke.
        let (latent_b, latent_r) = ctl.latent_deficits_c();
        let whole =
            ctl.config().params().latent_heat_j_kg / ctl.config().wire().specific_heat_j_kg_c;
        let booked_ok =
            |d: T| d >= zero && d <= whole && (case.latent_stroke.is_some() || d == zero);
        prop_assert!(
            booked_ok(latent_b) && booked_ok(latent_r),
            "latent heat booked ({:?}, {:?}) outside [0, {:?}]",
            latent_b,
            latent_r,
            whole
        );
        // A heated wire's estimate less the latent heat booked never above
        // T_max, any estimate never above T_max + ΔH/c_p (exactly T_max
        // without a stroke: nothing is booked); with power readings a reading
        // may reveal it above (more resistance than assumed), and then no
        // sample heats that wire while it ends above.
        if let Some(cap) = t_max {
            if case.power.is_empty() {
                let heated_ok = |t: T, booked: T, i: T| i == zero || t - booked <= cap;
                prop_assert!(
                    heated_ok(out.temp_b_c, latent_b, out.current_b_a)
                        && heated_ok(out.temp_r_c, latent_r, out.current_r_a),
                    "heated over T_max: {:?} less ({:?}, {:?})",
                    out,
                    latent_b,
                    latent_r
                );
                let ceiling = if case.latent_stroke.is_some() {
                    cap + whole
                } else {
                    cap
                };
                prop_assert!(
                    out.temp_b_c <= ceiling && out.temp_r_c <= ceiling,
                    "over T_max (+ ΔH/c_p with a stroke): {:?}",
                    out
                );
            }
            if out.temp_b_c - latent_b > cap {
                prop_assert!(
                    out.current_b_a == zero,
                    "SMA_B heated past T_max {:?}: {:?} from {:?} R {:?} k {}",
                    cap,
                    out,
                    prev_b,
                    ctl.resistances_ohm(),
                    k
                );
            }
            if out.temp_r_c - latent_r > cap {
                prop_assert!(
                    out.current_r_a == zero,
                    "SMA_R heated past T_max: {:?}",
                    out
                );
            }
        }
        // With a thermal bound the cap acts on it: the bound never heats past
        // T_max (without readings), never sits below the estimate, and a wire
        // whose bound a reading revealed above T_max is not heated.
        if let Some((bound_b, bound_r)) = ctl.temperature_bounds_c() {
            prop_assert!(
                bound_b.is_finite() && bound_r.is_finite(),
                "non-finite bound"
            );
            let slack = |t: T| (t.abs() + T::one()) * cv(1e-5);
            prop_assert!(
                bound_b + slack(bound_b) >= out.temp_b_c
                    && bound_r + slack(bound_r) >= out.temp_r_c,
                "bound ({:?}, {:?}) below the estimate: {:?}",
                bound_b,
                bound_r,
                out
            );
            if let Some(cap) = t_max {
                if case.power.is_empty() {
                    prop_assert!(
                        bound_b <= cap + slack(cap) && bound_r <= cap + slack(cap),
                        "bound ({:?}, {:?}) over T_max {:?}",
                        bound_b,
                        bound_r,
                        cap
                    );
                }
                if bound_b > cap + slack(cap) {
                    prop_assert!(out.current_b_a == zero, "SMA_B heated past the bound's cap");
                }
                if bound_r > cap + slack(cap) {
                    prop_assert!(out.current_r_a == zero, "SMA_R heated past the bound's cap");
                }
            }
        }
        // Off whenever the controller is not sure.
        if matches!(
            out.mode,
            Mode::Fault(_) | Mode::MissingSample | Mode::Waiting(_) | Mode::Idle
        ) {
            prop_assert!(out.current_b_a == zero && out.current_r_a == zero);
        }
        if let Some(Some((fb, fr))) = case.power.get(k) {
            let r = ctl.config().wire().resistance_ohm;
            let p = |i: T, f: f64| i * i * r * cv::<T>(f);
            ctl.record_power(Some(p(out.current_b_a, *fb)), Some(p(out.current_r_a, *fr)));
        }
        let (b, r) = ctl.temperatures_c();
        prop_assert!(b.is_finite() && r.is_finite(), "non-finite estimate");
        prev_b = b;
        prev_r = r;
    }
    Ok(())
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn joint_invariants_hold_for_any_input_f64(case in case()) {
        check_invariants::<f64>(&case)?;
    }

    #[test]
    fn joint_invariants_hold_for_any_input_f32(case in case()) {
        check_invariants::<f32>(&case)?;
    }

    /// A window shorter than the preview's leaves the controller exactly the
    /// one-step controller: the preview never guesses beyond what it is given.
    #[test]
    fn a_short_window_runs_without_the_preview(case in case()) {
        let mut case = case;
        let window = case.preview.map_or(2, |p| p.0.max(2));
        case.preview = Some((window, case.preview.map_or(0.01, |p| p.1), Some(30.0)));
        let (mut with, ..) = build::<f64>(&case);
        let mut plain = with;
        for (k, &(now, next, meas, _)) in case.steps.iter().enumerate() {
            let mut ahead = vec![next];
            ahead.extend(case.steps.iter().skip(k + 2).take(window as usize - 2).map(|s| s.0));
            let a = with.step_preview(now, &ahead, meas);
            let b = plain.step(Setpoint { now_rad: now, next_rad: next }, meas);
            prop_assert_eq!(a, b);
        }
    }

    /// DOB recovers a constant disturbance exactly one sample after it starts.
    #[test]
    fn dob_recovers_constant_disturbance(
        g in 0.02f64..1.95,
        d in -0.05f64..0.05,
        start in 1usize..50,
        r in -0.5f64..1.5,
        x0 in -0.5f64..1.5,
        convection in 20.0f64..500.0,
    ) {
        let wire = WireParams { convection_w_m2_c: convection, ..WireParams::<f64>::thesis_table1() };
        let cfg = JointConfig::try_new(wire, ControllerParams::for_wire(&wire)).expect("valid");
        let plant = *cfg.dismc().plant();
        let law = DismcConfig::try_new(plant, SMatrix::identity(), SMatrix::<f64, 1, 1>::new(g), true, 0.0, AntiWindup::BackCalculation).expect("valid");
        let mut law = Dismc::new(law);
        let mut x = x0;
        for k in 0..start + 10 {
            let out = law.step(&Vector1::new(x), &Vector1::new(r), &Vector1::new(r)).expect("finite");
            if k > start {
                let scale = x.abs() + (plant.gamma.x * out.u.x).abs() + 1.0;
                prop_assert!((out.d_hat.x - d).abs() <= 1e-13 * scale, "k={} d̂={} d={}", k, out.d_hat.x, d);
            }
            x += plant.gamma.x * out.u.x + if k >= start { d } else { 0.0 };
        }
    }

    /// Nominal plant, no saturation: η_{k+1} = 0 and e_{k+1} = (1 − G) e_k.
    #[test]
    fn nominal_surface_is_deadbeat_and_error_contracts(
        g in 0.02f64..1.98,
        x0 in -1.0f64..1.0,
        offset in -0.5f64..1.0,
        amp in 0.0f64..0.5,
        freq in 0.0f64..2.0,
        dob in any::<bool>(),
    ) {
        let cfg = JointConfig::<f64>::thesis_default().expect("preset");
        let plant = *cfg.dismc().plant();
        let law = DismcConfig::try_new(plant, SMatrix::identity(), SMatrix::<f64, 1, 1>::new(g), dob, 0.0, AntiWindup::BackCalculation).expect("valid");
        let mut law = Dismc::new(law);
        let r = |k: usize| offset + amp * (freq * k as f64 * 0.05).sin();
        let mut x = x0;
        let mut prev_e: Option<f64> = None;
        for k in 0..100 {
            let out = law.step(&Vector1::new(x), &Vector1::new(r(k)), &Vector1::new(r(k + 1))).expect("finite");
            let e = r(k) - x;
            prop_assert!(out.eta.x.abs() < 1e-12, "η_{} = {}", k, out.eta.x);
            if let Some(pe) = prev_e {
                prop_assert!((e.abs() - (1.0 - g).abs() * pe.abs()).abs() < 1e-12, "|e| {} -> {}", pe, e);
            }
            prev_e = Some(e);
            x += plant.gamma.x * out.u.x;
        }
    }

    /// The thermal estimator matches the analytic solution of Eq. 3 for a held current.
    #[test]
    fn thermal_estimator_matches_analytic_solution(
        current in 0.0f64..3.0,
        t0 in 0.0f64..150.0,
        n in 1u32..2000,
        convection in 20.0f64..500.0,
        resistance in 0.3f64..3.0,
        period in 0.001f64..0.5,
    ) {
        let wire = WireParams { convection_w_m2_c: convection, resistance_ohm: resistance, ..WireParams::<f64>::thesis_table1() };
        let model = ThermalModel::try_new(&wire, period).expect("valid");
        let mut t = t0;
        for _ in 0..n {
            t = model.next_c(t, current);
        }
        let tau_th = wire.mass_kg * wire.specific_heat_j_kg_c / (convection * wire.surface_area_m2);
        let steady = wire.ambient_c + current * current * resistance / (convection * wire.surface_area_m2);
        let exact = steady + (t0 - steady) * (-(f64::from(n) * period) / tau_th).exp();
        prop_assert!((t - exact).abs() <= 1e-9 * (exact.abs() + 1.0), "{} vs {}", t, exact);
    }

    /// The latent heat booked from the motion never lets a heated wire past
    /// T_max: along any plausible walk of the measured angle (toward either
    /// wire, dithering, stalled) and any held reference, each heated wire's
    /// estimate less its book stays at or below the cap, the book within
    /// [0, ΔH/c_p], and it is empty for a wire that is off.
    #[test]
    fn the_latent_book_never_lets_a_heated_wire_past_t_max(
        stroke in 0.05f64..3.0,
        start_b in 0.0f64..1.0,
        start_r in 0.0f64..1.0,
        reference in -0.2f64..1.2,
        walk in proptest::collection::vec(-0.015f64..0.02, 50..400),
    ) {
        let wire = WireParams::<f64>::thesis_table1();
        let params = ControllerParams {
            latent_stroke_rad: Some(stroke),
            stall_time_s: 1000.0,
            ..ControllerParams::for_wire(&wire)
        };
        let cap = params.max_temperature_c.expect("capped by default");
        let whole = params.latent_heat_j_kg / wire.specific_heat_j_kg_c;
        let cfg = JointConfig::try_new(wire, params).expect("valid");
        let at = |f: f64| wire.ambient_c + (cap - wire.ambient_c) * f;
        let mut ctl = JointController::with_temperatures(cfg, at(start_b), at(start_r)).expect("in range");
        let mut theta: f64 = 0.3;
        for &step in &walk {
            // Toward the wire the reference calls for, dithering and stalling on the way.
            theta = (theta + if reference > 0.3 { step } else { -step }).clamp(-0.1, 1.2);
            let out = ctl.step(Setpoint::hold(reference), Some(theta));
            let (booked_b, booked_r) = ctl.latent_deficits_c();
            for (t, booked, i) in [(out.temp_b_c, booked_b, out.current_b_a), (out.temp_r_c, booked_r, out.current_r_a)] {
                prop_assert!((0.0..=whole).contains(&booked), "book {} outside [0, {}]", booked, whole);
                if i > 0.0 {
                    prop_assert!(t - booked <= cap, "heated past T_max: {} less {} ({:?})", t, booked, out);
                } else {
                    prop_assert!(booked == 0.0, "a wire that is off keeps a book of {}", booked);
                }
            }
        }
    }

    /// f32 and f64 runs of the same closed loop agree within 2e-3 rad (a third
    /// of the encoder's 0.6° step) at every sample. The discrete gates
    /// (interlock, deadband, switch threshold) are off: with them a threshold
    /// crossing can fall one sample apart in f32 and f64 and the runs then
    /// differ by one sample's motion for a while. `closed_loop.rs` compares a
    /// staircase with every gate on.
    #[test]
    fn f32_and_f64_agree(
        g in 0.05f64..0.9,
        levels in proptest::collection::vec(0.0f64..1.0, 1..5),
        cooling in 0.0f64..0.005,
    ) {
        fn cfg<T: RealField + Copy>(g: f64) -> JointConfig<T> {
            let wire = WireParams::thesis_table1();
            let params = ControllerParams {
                integral_gain: cv(g),
                interlock_threshold_c: None,
                deadband_a2: T::zero(),
                switch_threshold_a2: T::zero(),
                ..ControllerParams::for_wire(&wire)
            };
            JointConfig::try_new(wire, params).expect("valid")
        }
        let (cfg64, cfg32) = (cfg::<f64>(g), cfg::<f32>(g));
        let (g64, g32) = (cfg64.dismc().plant().gamma.x, cfg32.dismc().plant().gamma.x);
        let (mut c64, mut c32) = (JointController::new(cfg64), JointController::new(cfg32));
        let (mut t64, mut t32) = (0.0f64, 0.0f32);
        for k in 0..(levels.len() * 200) {
            let r = levels[k / 200];
            let rn = levels[((k + 1) / 200).min(levels.len() - 1)];
            let o64 = c64.step(Setpoint { now_rad: r, next_rad: rn }, Some(t64));
            let o32 = c32.step(Setpoint { now_rad: r as f32, next_rad: rn as f32 }, Some(t32));
            t64 += g64 * o64.u_applied_a2 - cooling * t64;
            t32 += g32 * o32.u_applied_a2 - cooling as f32 * t32;
            prop_assert!((t64 - f64::from(t32)).abs() < 2e-3, "k={} {} vs {}", k, t64, t32);
        }
    }
}

proptest! {
    #![proptest_config(config())]

    /// The comparison principle: a wire whose h, c_p and ambient lie within
    /// the uncertainty, heated by the same power, is never warmer than the
    /// bound — whatever the powers (0 to far past I_max²R) and the period.
    #[test]
    fn the_thermal_bound_is_never_below_a_wire_within_its_uncertainty(
        relative in 0.0f64..0.9,
        margin in 0.0f64..10.0,
        draw in (-1.0f64..1.0, -1.0f64..1.0, 0.0f64..1.0),
        period in prop_oneof![Just(0.05f64), 0.001f64..2.0],
        powers in proptest::collection::vec(prop_oneof![3 => Just(0.0f64), 5 => 0.0f64..3.0, 1 => 3.0f64..30.0], 1..400),
    ) {
        let nominal = WireParams::<f64>::thesis_table1();
        let u = ThermalUncertainty { relative, ambient_margin_c: margin };
        let bound = ThermalBound::try_new(&nominal, period, &u).expect("valid");
        let real = WireParams {
            convection_w_m2_c: nominal.convection_w_m2_c * (1.0 + relative * draw.0),
            specific_heat_j_kg_c: nominal.specific_heat_j_kg_c * (1.0 + relative * draw.1),
            ambient_c: nominal.ambient_c + margin * draw.2,
            ..nominal
        };
        let real_model = ThermalModel::try_new(&real, period).expect("valid");
        let (mut t, mut hi) = (real.ambient_c, nominal.ambient_c + margin);
        for (k, &p) in powers.iter().enumerate() {
            t = real_model.next_with_power_c(t, p);
            hi = bound.next_with_power_c(hi, p);
            prop_assert!(t <= hi + 1e-9 * (hi.abs() + 1.0), "sample {}: real {} > bound {}", k, t, hi);
        }
    }
}
