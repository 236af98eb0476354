//! Closed loop on the nominal discrete plant x_{k+1} = Φ x_k + Γ u_k + d_k
//! (the controller's own model plus a chosen disturbance).

use nalgebra::{SMatrix, SVector, Vector1};
use smartjoint_core::{
    zoh, AntiWindup, ControllerParams, Dismc, DismcConfig, GainForm, JointConfig, JointController,
    Mode, Profile, ReferenceGenerator, Setpoint, WireParams,
};

const TAU: f64 = 0.05;

fn siso(g: f64, dob: bool) -> (Dismc<f64, 1, 1>, f64) {
    siso_weighted(g, dob, 1.0)
}

/// [`siso`] compensating κ d̂ (`weight`).
fn siso_weighted(g: f64, dob: bool, weight: f64) -> (Dismc<f64, 1, 1>, f64) {
    let cfg = JointConfig::<f64>::thesis_default().expect("preset");
    let plant = *cfg.dismc().plant();
    let law = DismcConfig::try_new(
        plant,
        SMatrix::identity(),
        SMatrix::<f64, 1, 1>::new(g),
        dob,
        0.0,
        AntiWindup::BackCalculation,
    )
    .and_then(|l| l.with_dob_weight(weight))
    .expect("valid");
    (Dismc::new(law), plant.gamma.x)
}

/// Runs the SISO law on θ⁺ = θ + Γ u + d_k from θ = 0; returns (e_k, η_k, d̂_k) per sample.
fn run_siso(
    law: &mut Dismc<f64, 1, 1>,
    gamma: f64,
    steps: usize,
    reference: impl Fn(usize) -> f64,
    disturbance: impl Fn(usize) -> f64,
) -> Vec<(f64, f64, f64)> {
    let mut x = 0.0;
    let mut log = Vec::new();
    for k in 0..steps {
        let r = reference(k);
        let out = law
            .step(
                &Vector1::new(x),
                &Vector1::new(r),
                &Vector1::new(reference(k + 1)),
            )
            .expect("finite");
        log.push((r - x, out.eta.x, out.d_hat.x));
        x += gamma * out.u.x + disturbance(k);
    }
    log
}

#[test]
fn sliding_is_deadbeat_and_error_contracts_by_one_minus_g() {
    for g in [0.1, 0.3, 0.5, 1.0, 1.5, 1.9] {
        let (mut law, gamma) = siso(g, true);
        let log = run_siso(
            &mut law,
            gamma,
            60,
            |k| 0.5 + 0.2 * (0.3 * k as f64).sin(),
            |_| 0.0,
        );
        for w in log.windows(2) {
            let (e0, _, _) = w[0];
            let (e1, eta1, _) = w[1];
            assert!(eta1.abs() < 1e-12, "G={g}: η = {eta1}");
            assert!((e1 - (1.0 - g) * e0).abs() < 1e-12, "G={g}: e {e0} -> {e1}");
        }
        let first = log[0].0.abs();
        let last = log[59].0.abs();
        assert!(last <= first * (1.0f64 - g).abs().powi(59) + 1e-12);
    }
}

#[test]
fn dob_recovers_a_constant_disturbance_one_sample_after_it_starts() {
    let d = -0.0123;
    let start = 20;
    let (mut law, gamma) = siso(0.3, true);
    let log = run_siso(
        &mut law,
        gamma,
        80,
        |_| 0.4,
        |k| if k >= start { d } else { 0.0 },
    );
    // d_start first acts between samples start and start+1, so d̂_{start+1} = d.
    assert!(log[start].2.abs() < 1e-15);
    assert!(
        (log[start + 1].2 - d).abs() < 1e-15,
        "d̂ = {}",
        log[start + 1].2
    );
    for &(_, _, d_hat) in &log[start + 1..] {
        assert!((d_hat - d).abs() < 1e-15);
    }
    // The disturbance kicks the error once; it then contracts back to zero.
    assert!(log[start + 1].0.abs() > 0.01);
    assert!(log[79].0.abs() < 1e-9);
}

#[test]
fn dob_follows_a_slowly_varying_disturbance() {
    let d = |k: usize| -0.01 - 0.004 * (2.0 * std::f64::consts::PI * 0.05 * k as f64 * TAU).sin();
    let (mut law, gamma) = siso(0.3, true);
    let log = run_siso(&mut law, gamma, 800, |_| 0.5, d);
    for (k, sample) in log.iter().enumerate().skip(2) {
        assert!(
            (sample.2 - d(k - 1)).abs() < 1e-12,
            "d̂ is the previous disturbance"
        );
    }
    let worst_with = log[100..].iter().map(|s| s.0.abs()).fold(0.0, f64::max);
    let (mut off, gamma) = siso(0.3, false);
    let log_off = run_siso(&mut off, gamma, 800, |_| 0.5, d);
    let worst_without = log_off[100..].iter().map(|s| s.0.abs()).fold(0.0, f64::max);
    assert!(worst_with < 1e-5, "with DOB {worst_with}");
    assert!(
        worst_without > 10.0 * worst_with,
        "without DOB {worst_without}"
    );
}

/// Thesis Fig. 10 on the nominal plant: a disturbance that drifts (cooling
/// losses growing as the wire heats) leaves a steady-state error −a/G without
/// the observer, none with it. A constant disturbance is rejected by the
/// integral surface alone, so a drift is what shows the difference.
#[test]
fn without_dob_a_drifting_disturbance_leaves_steady_state_error() {
    let g = 0.3;
    let a = -0.003; // rad per sample per sample
    let drift = |k: usize| a * k as f64;
    let (mut off, gamma) = siso(g, false);
    let log_off = run_siso(&mut off, gamma, 300, |_| 0.5, drift);
    let e_off = log_off[299].0;
    assert!(
        (e_off - (-a / g)).abs() < 1e-9,
        "e_ss without DOB = {e_off}, expected {}",
        -a / g
    );
    let (mut on, gamma) = siso(g, true);
    let log_on = run_siso(&mut on, gamma, 300, |_| 0.5, drift);
    assert!(log_on[299].0.abs() < 1e-9, "with DOB {}", log_on[299].0);
}

/// Nominal joint plant: θ⁺ = θ + Γ_true u_applied + d(θ), with a cooling-like
/// disturbance pulling back toward 0. Returns the angle log and the outputs.
fn run_joint(
    ctl: &mut JointController<f64>,
    gamma_true: f64,
    setpoints: &[Setpoint<f64>],
    cooling_per_rad: f64,
) -> (Vec<f64>, Vec<smartjoint_core::JointOutput<f64>>) {
    let mut theta = 0.0;
    let mut angles = Vec::new();
    let mut outs = Vec::new();
    for sp in setpoints {
        let out = ctl.step(*sp, Some(theta));
        angles.push(theta);
        outs.push(out);
        theta += gamma_true * out.u_applied_a2 - cooling_per_rad * theta;
    }
    (angles, outs)
}

fn staircase(period: f64) -> Vec<Setpoint<f64>> {
    let deg = std::f64::consts::PI / 180.0;
    let profile = Profile::levels(&[0.0, 10.0 * deg, 20.0 * deg, 30.0 * deg, 40.0 * deg], 20.0)
        .expect("valid");
    ReferenceGenerator::new(profile, period)
        .expect("valid")
        .take(2000)
        .collect()
}

/// The thesis' Eq. 12 drops a_A, so its model gain is ≈ 9.5× too
/// large (true/model = 0.105). With the observer absorbing the mismatch the
/// joint still converges, provided G is small: the linear DOB + surface loop
/// is stable for true/model gain ratios in about (0.9 G, 1.3), so G = 0.05
/// converges and G = 0.3 does not. The arbiter's gates are off here (as in
/// the thesis): sized for the exact gain, a deadband and switch threshold are
/// 9.5× wider in true authority under this error and turn the slowly damped
/// oscillation into a limit cycle between the wires.
#[test]
fn thesis_gain_error_still_converges_with_dob() {
    let wire = WireParams::<f64>::thesis_table1();
    let exact = JointConfig::try_new(wire, ControllerParams::for_wire(&wire)).expect("valid");
    let ratio_of =
        |cfg: &JointConfig<f64>| cfg.plant().slope_rad_per_c / exact.plant().slope_rad_per_c;
    let gamma_true = exact.dismc().plant().gamma.x;
    let sps = staircase(TAU);
    let run = |g: f64| {
        let cfg = JointConfig::try_new(
            wire,
            ControllerParams {
                gain_form: GainForm::ThesisEq12,
                integral_gain: g,
                // The thesis' full compensation: κ < 1 widens the range (at
                // κ = 0.85, G = 0.3 ends within 7 mrad).
                dob_weight: 1.0,
                deadband_a2: 0.0,
                switch_threshold_a2: 0.0,
                ..ControllerParams::for_wire(&wire)
            },
        )
        .expect("valid");
        let ratio = ratio_of(&cfg);
        assert!(
            (ratio - 1.0 / exact.plant().a_a_per_c).abs() < 1e-9 && ratio > 9.0,
            "ratio {ratio}"
        );
        let mut ctl = JointController::new(cfg);
        let (angles, outs) = run_joint(&mut ctl, gamma_true, &sps, 0.002);
        assert!(outs.iter().all(|o| !matches!(o.mode, Mode::Fault(_))));
        (1..5)
            .map(|level| {
                let end = level * 400 + 399;
                (sps[end].now_rad - angles[end]).abs()
            })
            .fold(0.0, f64::max)
    };
    let small_g = run(0.05);
    let large_g = run(0.3);
    println!("thesis gain: worst end-of-level error G=0.05 {small_g:e} rad, G=0.3 {large_g:e} rad");
    assert!(small_g < 1e-3, "G = 0.05: {small_g} rad");
    assert!(
        large_g > 0.01,
        "G = 0.3 was expected to be unstable with the thesis gain: {large_g}"
    );
}

/// Anti-windup: after a 20 s interlock wait the first commands stay bounded and
/// the overshoot is far below the naive (thesis) law's on the same run.
#[test]
fn back_calculation_prevents_windup_during_a_long_interlock_wait() {
    // Still-air wire (h = 50 W/m²°C, τ_th ≈ 17 s) so a warm SMA_R (45 °C)
    // needs over 20 s to reach the 26 °C threshold.
    let wire = WireParams {
        convection_w_m2_c: 50.0,
        ..WireParams::thesis_table1()
    };
    let overshoot = |anti_windup: AntiWindup| {
        let params = ControllerParams {
            anti_windup,
            angle_limit_rad: 100.0, // let the naive law's overshoot show in full
            // The thesis' gain: the 2 I_max² bound below is stated on it.
            latent_heat_j_kg: 0.0,
            ..ControllerParams::for_wire(&wire)
        };
        let cfg = JointConfig::try_new(wire, params).expect("valid");
        let gamma = cfg.dismc().plant().gamma.x;
        let mut ctl = JointController::with_temperatures(cfg, 20.0, 45.0).expect("valid");
        let target = 20f64.to_radians();
        let sps = vec![Setpoint::hold(target); 1600];
        let (angles, outs) = run_joint(&mut ctl, gamma, &sps, 0.0);
        let waited = outs
            .iter()
            .position(|o| o.mode == Mode::Bending)
            .expect("SMA_B is released eventually");
        // Off until SMA_R's estimate is back at 26 °C: the interlock's wait.
        let hot = outs[..waited].iter().filter(|o| o.temp_r_c > 26.0).count();
        assert!(
            hot as f64 * TAU >= 20.0,
            "interlocked for only {} s",
            hot as f64 * TAU
        );
        assert!(
            waited as f64 * TAU >= 20.0,
            "waited only {} s",
            waited as f64 * TAU
        );
        let first = outs[waited].u_requested_a2;
        let peak = angles.iter().fold(f64::MIN, |m, &a| m.max(a));
        (peak - target, first, waited)
    };
    let (naive, naive_first, waited) = overshoot(AntiWindup::None);
    let (ours, ours_first, _) = overshoot(AntiWindup::BackCalculation);
    println!(
        "wait {} s; overshoot naive {naive:.4} rad (first request {naive_first:.1} A²), \
         back-calculation {ours:.6} rad (first request {ours_first:.3} A²)",
        waited as f64 * TAU
    );
    let i_max = ControllerParams::for_wire(&wire).max_current_a;
    let max_u = i_max * i_max;
    assert!(
        ours_first.abs() <= 2.0 * max_u,
        "first request after the wait {ours_first}"
    );
    assert!(
        naive > 10.0 * ours.max(1e-6),
        "naive {naive} vs ours {ours}"
    );
}

#[test]
fn general_form_two_inputs_four_states() {
    // Two copies of x1' = -x1 + u, x2' = x1 - 3 x2 (output x1; stable zero dynamics).
    #[rustfmt::skip]
    let a = SMatrix::<f64, 4, 4>::new(
        -1.0, 0.0, 0.0, 0.0,
        1.0, -3.0, 0.0, 0.0,
        0.0, 0.0, -0.5, 0.0,
        0.0, 0.0, 2.0, -1.0,
    );
    #[rustfmt::skip]
    let b = SMatrix::<f64, 4, 2>::new(
        1.0, 0.2,
        0.0, 0.0,
        0.0, 1.0,
        0.0, 0.0,
    );
    #[rustfmt::skip]
    let c = SMatrix::<f64, 2, 4>::new(
        1.0, 0.0, 0.0, 0.0,
        0.0, 0.0, 1.0, 0.0,
    );
    let g = SMatrix::<f64, 2, 2>::from_diagonal(&SVector::<f64, 2>::new(0.4, 0.7));
    let plant = zoh(&a, &b, 0.02).expect("valid");
    let cfg =
        DismcConfig::try_new(plant, c, g, true, 0.0, AntiWindup::BackCalculation).expect("valid");
    let mut law = Dismc::new(cfg);
    let d = SVector::<f64, 4>::new(0.003, -0.001, -0.002, 0.0005);
    let mut x = SVector::<f64, 4>::zeros();
    let r = |k: usize| SVector::<f64, 2>::new(1.0, -0.5 + 0.1 * (0.05 * k as f64).sin());
    let mut prev_e: Option<SVector<f64, 2>> = None;
    for k in 0..400 {
        let out = law.step(&x, &r(k), &r(k + 1)).expect("finite");
        let e = r(k) - c * x;
        if k >= 1 {
            // Constant disturbance: recovered exactly one sample after it starts.
            assert!((out.d_hat - d).norm() < 1e-12, "k={k} d̂={:?}", out.d_hat);
        }
        if k >= 2 {
            // η_2 = C (d̂_1 − d) = 0; from then on the error contracts by I − G.
            assert!(out.eta.norm() < 1e-12, "k={k} η={:?}", out.eta);
        }
        if k >= 3 {
            let pe = prev_e.expect("set");
            assert!((e[0] - 0.6 * pe[0]).abs() < 1e-12 && (e[1] - 0.3 * pe[1]).abs() < 1e-12);
        }
        prev_e = Some(e);
        x = plant.phi * x + plant.gamma * out.u + d;
    }
    assert!((r(400) - c * x).norm() < 1e-9);
    // The internal states stay bounded (stable zero dynamics).
    assert!(x.norm() < 10.0);
}

#[test]
fn singular_input_matrix_is_rejected() {
    let plant = zoh(
        &SMatrix::<f64, 2, 2>::zeros(),
        &SMatrix::<f64, 2, 1>::new(0.0, 1.0),
        0.05,
    )
    .expect("valid");
    let c = SMatrix::<f64, 1, 2>::new(1.0, 0.0); // C Γ = 0
    let err = DismcConfig::try_new(
        plant,
        c,
        SMatrix::<f64, 1, 1>::new(0.5),
        true,
        0.0,
        AntiWindup::None,
    )
    .unwrap_err();
    assert_eq!(err.field(), "gamma");
    let (mut law, _) = siso(0.3, true);
    let before = law;
    assert!(law
        .step(
            &Vector1::new(f64::NAN),
            &Vector1::new(0.0),
            &Vector1::new(0.0)
        )
        .is_err());
    assert!(law
        .step(
            &Vector1::new(0.0),
            &Vector1::new(f64::MAX),
            &Vector1::new(-f64::MAX)
        )
        .is_err());
    assert_eq!(law, before, "a rejected step leaves no trace");
}

/// The same staircase in f32 and f64 on the nominal plant with a cooling
/// disturbance: the angle trajectories agree within 1e-3 rad (0.06°, a tenth
/// of the encoder's resolution) at every sample.
#[test]
fn f32_and_f64_runs_agree() {
    let cfg64 = JointConfig::<f64>::thesis_default().expect("preset");
    let cfg32 = JointConfig::<f32>::thesis_default().expect("preset");
    let g64 = cfg64.dismc().plant().gamma.x;
    let g32 = cfg32.dismc().plant().gamma.x;
    let sps = staircase(TAU);
    let mut c64 = JointController::new(cfg64);
    let mut c32 = JointController::new(cfg32);
    let (mut t64, mut t32) = (0.0f64, 0.0f32);
    let mut worst = 0.0f64;
    for sp in &sps {
        let o64 = c64.step(*sp, Some(t64));
        let sp32 = Setpoint {
            now_rad: sp.now_rad as f32,
            next_rad: sp.next_rad as f32,
        };
        let o32 = c32.step(sp32, Some(t32));
        t64 += g64 * o64.u_applied_a2 - 0.002 * t64;
        t32 += g32 * o32.u_applied_a2 - 0.002 * t32;
        worst = worst.max((t64 - f64::from(t32)).abs());
        assert!((o64.temp_b_c - f64::from(o32.temp_b_c)).abs() < 0.05);
    }
    println!("worst f32/f64 angle difference {worst:e} rad");
    assert!(worst < 1e-3, "{worst}");
}

/// The optional low-pass on d̂ trades a slower estimate for less
/// amplified sensor noise (d̂ differences two noisy samples).
#[test]
fn dob_low_pass_trades_noise_for_speed() {
    let cfg = JointConfig::<f64>::thesis_default().expect("preset");
    let plant = *cfg.dismc().plant();
    // Deterministic uniform noise in ±0.5 mrad (xorshift, fixed seed).
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut noise = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state as f64 / u64::MAX as f64 - 0.5) * 1e-3
    };
    let mut run = |filter: f64| {
        let law = DismcConfig::try_new(
            plant,
            SMatrix::identity(),
            SMatrix::<f64, 1, 1>::new(0.1),
            true,
            filter,
            AntiWindup::BackCalculation,
        )
        .expect("valid");
        let mut law = Dismc::new(law);
        let (mut x, d) = (0.3, -0.004);
        let mut u_log = Vec::new();
        let mut settle = None;
        for k in 0..1200 {
            let dist = if k >= 600 { d } else { 0.0 };
            let meas = x + if k < 600 { noise() } else { 0.0 };
            let out = law
                .step(&Vector1::new(meas), &Vector1::new(0.3), &Vector1::new(0.3))
                .expect("finite");
            if (200..600).contains(&k) {
                u_log.push(out.u.x);
            }
            if k > 600 && settle.is_none() && (out.d_hat.x - d).abs() < 0.05 * d.abs() {
                settle = Some(k - 600);
            }
            x += plant.gamma.x * out.u.x + dist;
        }
        let mean = u_log.iter().sum::<f64>() / u_log.len() as f64;
        let std =
            (u_log.iter().map(|u| (u - mean).powi(2)).sum::<f64>() / u_log.len() as f64).sqrt();
        (std, settle.expect("d̂ settles"))
    };
    let (std_raw, settle_raw) = run(0.0);
    let (std_filtered, settle_filtered) = run(0.8);
    println!("noise std(u): raw {std_raw:.4} A², β=0.8 {std_filtered:.4} A²; d̂ within 5 %: {settle_raw} vs {settle_filtered} samples");
    assert!(std_filtered < 0.7 * std_raw, "{std_filtered} vs {std_raw}");
    assert!(settle_raw <= 2 && settle_filtered > 5 * settle_raw);
}

/// κ scales what the law compensates, nothing else: κ = 0 is the law
/// without the observer sample for sample, and under a drifting
/// disturbance the steady-state error is (1 − κ) times the observer-less
/// −a/G (the uncompensated share of the drift).
#[test]
fn the_observer_weight_compensates_that_share_of_the_disturbance() {
    let (g, a) = (0.3, -0.003);
    let drift = |k: usize| a * k as f64;
    let reference = |k: usize| 0.5 + 0.1 * (0.05 * k as f64).sin();
    let (mut zero, gamma) = siso_weighted(g, true, 0.0);
    let (mut off, _) = siso(g, false);
    let log_zero = run_siso(&mut zero, gamma, 300, reference, drift);
    let log_off = run_siso(&mut off, gamma, 300, reference, drift);
    for (z, o) in log_zero.iter().zip(&log_off) {
        assert_eq!(z.0, o.0, "κ = 0 tracks as the law without observer");
    }
    for kappa in [0.25, 0.5, 0.85] {
        let (mut law, gamma) = siso_weighted(g, true, kappa);
        let log = run_siso(&mut law, gamma, 400, |_| 0.5, drift);
        let e = log[399].0;
        let expected = (1.0 - kappa) * (-a / g);
        assert!(
            (e - expected).abs() < 1e-9,
            "κ = {kappa}: e_ss {e}, expected {expected}"
        );
    }
}

/// Why κ < 1 on the rig: with the full estimate the law is incremental
/// (u_k = u_{k−1} + …), an integrator that over-drives a plant whose angle
/// lags the input (the wire must heat before it moves); the uncompensated
/// share leaks the input back by (1 − κ) per sample, which buys phase
/// margin. Here the input passes a first-order lag before it moves the
/// angle, read through a 0.6° encoder, on a slow sine: at a 50 ms lag the
/// weighted law errs less; at 100 ms the full law diverges and κ = 0.5 does not.
#[test]
fn a_weighted_observer_tolerates_a_lagging_plant() {
    let q = 0.6f64.to_radians();
    let reference =
        |k: usize| 0.35 * (1.0 - (2.0 * std::f64::consts::PI * 0.03 * k as f64 * TAU).cos());
    let rms = |kappa: f64, lag_s: f64| {
        let lag = (-TAU / lag_s).exp();
        let (mut law, gamma) = siso_weighted(0.1, true, kappa);
        let (mut x, mut lagged, mut sum) = (0.0, 0.0, 0.0);
        let steps = 2000;
        for k in 0..steps {
            let measured = (x / q).round() * q;
            let Ok(out) = law.step(
                &Vector1::new(measured),
                &Vector1::new(reference(k)),
                &Vector1::new(reference(k + 1)),
            ) else {
                return f64::INFINITY;
            };
            lagged = lag * lagged + (1.0 - lag) * out.u.x;
            x += gamma * lagged;
            sum += (reference(k + 1) - x).powi(2);
        }
        (sum / steps as f64).sqrt()
    };
    let (full, weighted) = (rms(1.0, 0.05), rms(0.85, 0.05));
    let (full_slow, half_slow) = (rms(1.0, 0.1), rms(0.5, 0.1));
    println!("lag 50 ms: RMS κ = 1 {full:.4}, κ = 0.85 {weighted:.4} rad; lag 100 ms: κ = 1 {full_slow:e}, κ = 0.5 {half_slow:.4} rad");
    assert!(weighted < 0.85 * full, "{weighted} vs {full}");
    assert!(
        full_slow.is_nan() || full_slow >= 1.0,
        "the full law was expected to diverge: {full_slow}"
    );
    assert!(half_slow < 0.01, "{half_slow}");
}
