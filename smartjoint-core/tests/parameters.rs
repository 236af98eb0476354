//! Presets, the resolved misprints of thesis Table 1, and validation errors that name the field.

use approx::assert_relative_eq;
use smartjoint_core::{
    simplified_angle_rad, ConfigError, ControllerParams, GainForm, JointConfig, JointController,
    LinearizedPlant, Setpoint, ThermalUncertainty, WireParams,
};

#[test]
fn table1_preset_and_its_resolutions() {
    let w = WireParams::<f64>::thesis_table1();
    w.validate().expect("valid");
    // A_c from the geometry, not the printed 4e-3 m².
    assert_relative_eq!(w.surface_area_m2, 4.0212e-5, max_relative = 1e-4);
    // Mass agrees with ρ π d²/4 L to 0.1 %.
    let geometric_mass =
        w.density_kg_m3 * std::f64::consts::PI * w.diameter_m.powi(2) / 4.0 * w.length_m;
    assert_relative_eq!(w.mass_kg, geometric_mass, max_relative = 1e-3);
    // 0.2 cal/(g·°C).
    assert_relative_eq!(
        w.specific_heat_j_kg_c,
        0.2 * 4.186 * 1000.0,
        max_relative = 1e-12
    );
    // C_A is the inverse of 0.15 °C/MPa.
    assert_relative_eq!(w.stress_influence_pa_c, 1e6 / 0.15, max_relative = 0.01);
    // Thermal time constant ≈ 3.5 s.
    assert_relative_eq!(w.thermal_time_constant_s(), 3.486, max_relative = 1e-3);
    let dsc = WireParams::<f64>::thesis_dsc_af45();
    assert_eq!(dsc.austenite_finish_c, 45.0);
    assert_eq!(
        WireParams {
            austenite_finish_c: 65.0,
            ..dsc
        },
        w
    );
    let p = ControllerParams::for_wire(&w);
    assert_eq!(p.max_temperature_c, Some(90.0));
    assert_eq!(p.interlock_threshold_c, Some(26.0));
    assert_eq!(p.sample_period_s, 0.05);
}

#[test]
fn linearization_exact_and_thesis_forms() {
    let w = WireParams::<f64>::thesis_table1();
    let exact = LinearizedPlant::try_new(&w, GainForm::Exact).expect("valid");
    let thesis = LinearizedPlant::try_new(&w, GainForm::ThesisEq12).expect("valid");
    // k = l_c ε_L ζ_o / d = 0.01 · 0.0768 / 0.00064 = 1.2 rad.
    assert_relative_eq!(exact.stroke_rad, 1.2, max_relative = 1e-12);
    assert_relative_eq!(
        exact.a_a_per_c,
        std::f64::consts::PI / 30.0,
        max_relative = 1e-12
    );
    assert_eq!(exact.linearization_temp_c, 50.0);
    // K is the derivative of θ(T) at T_o (checked by central difference).
    let h = 1e-4;
    let numeric =
        (simplified_angle_rad(&w, 50.0 + h) - simplified_angle_rad(&w, 50.0 - h)) / (2.0 * h);
    assert_relative_eq!(exact.slope_rad_per_c, numeric, max_relative = 1e-6);
    // θ ≈ K T + H passes through θ(T_o) in both forms.
    for p in [exact, thesis] {
        assert_relative_eq!(
            p.slope_rad_per_c * 50.0 + p.offset_rad,
            simplified_angle_rad(&w, 50.0),
            max_relative = 1e-12
        );
    }
    // The thesis form drops a_A: ≈ 9.55× larger.
    assert_relative_eq!(
        thesis.slope_rad_per_c / exact.slope_rad_per_c,
        30.0 / std::f64::consts::PI,
        max_relative = 1e-12
    );
    // B = K R / (m c_p) ≈ 3.23 rad/(s·A²); Γ = B τ.
    assert_relative_eq!(
        exact.input_gain_rad_s_a2,
        0.12566 * 0.9 / (4.186e-5 * 837.2),
        max_relative = 1e-4
    );
    let cfg = JointConfig::<f64>::thesis_default().expect("valid");
    assert_eq!(cfg.dismc().plant().phi.x, 1.0);
    assert_eq!(
        cfg.dismc().plant().gamma.x,
        cfg.plant().input_gain_rad_s_a2 * 0.05
    );
    // Clamped outside [A_s, A_f]: 0 at room temperature, 2k at A_f.
    assert_eq!(simplified_angle_rad(&w, 20.0), 0.0);
    assert_relative_eq!(simplified_angle_rad(&w, 100.0), 2.4, max_relative = 1e-12);
}

fn wire_error(f: impl FnOnce(&mut WireParams<f64>)) -> ConfigError {
    let mut w = WireParams::thesis_table1();
    f(&mut w);
    let err = w.validate().expect_err("must be rejected");
    // JointConfig reports the same error.
    assert_eq!(
        JointConfig::try_new(w, ControllerParams::for_wire(&WireParams::thesis_table1()))
            .unwrap_err(),
        err
    );
    err
}

#[test]
fn bad_wire_parameters_name_the_field() {
    assert_eq!(
        wire_error(|w| w.mass_kg = -1.0),
        ConfigError::NotPositive("mass_kg")
    );
    assert_eq!(
        wire_error(|w| w.mass_kg = f64::NAN),
        ConfigError::NonFinite("mass_kg")
    );
    assert_eq!(
        wire_error(|w| w.density_kg_m3 = 0.0).field(),
        "density_kg_m3"
    );
    assert_eq!(
        wire_error(|w| w.specific_heat_j_kg_c = f64::INFINITY).field(),
        "specific_heat_j_kg_c"
    );
    assert_eq!(wire_error(|w| w.diameter_m = -0.1).field(), "diameter_m");
    assert_eq!(wire_error(|w| w.length_m = 0.0).field(), "length_m");
    assert_eq!(
        wire_error(|w| w.curved_length_m = 0.05).field(),
        "curved_length_m"
    );
    assert_eq!(
        wire_error(|w| w.surface_area_m2 = 0.0).field(),
        "surface_area_m2"
    );
    assert_eq!(
        wire_error(|w| w.convection_w_m2_c = -5.0).field(),
        "convection_w_m2_c"
    );
    assert_eq!(
        wire_error(|w| w.resistance_ohm = f64::NAN).field(),
        "resistance_ohm"
    );
    assert_eq!(
        wire_error(|w| w.ambient_c = f64::NEG_INFINITY).field(),
        "ambient_c"
    );
    assert_eq!(
        wire_error(|w| w.austenite_finish_c = 30.0),
        ConfigError::Order {
            lower: "austenite_start_c",
            upper: "austenite_finish_c"
        }
    );
    assert_eq!(
        wire_error(|w| w.austenite_start_c = f64::NAN).field(),
        "austenite_start_c"
    );
    assert_eq!(
        wire_error(|w| w.max_recoverable_strain = 0.0).field(),
        "max_recoverable_strain"
    );
    assert_eq!(
        wire_error(|w| w.initial_martensite_fraction = 1.5).field(),
        "initial_martensite_fraction"
    );
    assert_eq!(
        wire_error(|w| w.stress_influence_pa_c = 0.0).field(),
        "stress_influence_pa_c"
    );
}

fn params_error(f: impl FnOnce(&mut ControllerParams<f64>)) -> ConfigError {
    let w = WireParams::thesis_table1();
    let mut p = ControllerParams::for_wire(&w);
    f(&mut p);
    JointConfig::try_new(w, p).expect_err("must be rejected")
}

#[test]
fn bad_controller_parameters_name_the_field() {
    assert_eq!(
        params_error(|p| p.sample_period_s = 0.0).field(),
        "sample_period_s"
    );
    assert_eq!(
        params_error(|p| p.integral_gain = 2.0).field(),
        "integral_gain"
    );
    assert_eq!(
        params_error(|p| p.integral_gain = f64::NAN).field(),
        "integral_gain"
    );
    assert_eq!(params_error(|p| p.dob_filter = 1.0).field(), "dob_filter");
    for bad in [-0.1, 1.5, f64::NAN, f64::INFINITY] {
        assert_eq!(params_error(|p| p.dob_weight = bad).field(), "dob_weight");
    }
    for bad in [0.0, 0.01, 25.0, f64::NAN] {
        assert_eq!(
            params_error(|p| p.feed_forward_s = Some(bad)).field(),
            "feed_forward_s"
        );
    }
    assert_eq!(
        params_error(|p| p.max_current_a = 0.0).field(),
        "max_current_a"
    );
    assert_eq!(
        params_error(|p| p.max_temperature_c = Some(10.0)).field(),
        "max_temperature_c"
    );
    assert_eq!(
        params_error(|p| p.max_temperature_c = Some(f64::NAN)).field(),
        "max_temperature_c"
    );
    assert_eq!(
        params_error(|p| p.interlock_threshold_c = Some(20.0)).field(),
        "interlock_threshold_c"
    );
    assert_eq!(
        params_error(|p| p.deadband_a2 = -0.1).field(),
        "deadband_a2"
    );
    assert_eq!(
        params_error(|p| p.switch_threshold_a2 = 0.001).field(),
        "switch_threshold_a2"
    );
    assert_eq!(
        params_error(|p| p.stall_time_s = 0.0).field(),
        "stall_time_s"
    );
    assert_eq!(
        params_error(|p| p.stall_angle_rad = f64::NAN).field(),
        "stall_angle_rad"
    );
    assert_eq!(
        params_error(|p| p.angle_limit_rad = -1.0).field(),
        "angle_limit_rad"
    );
    assert_eq!(
        params_error(|p| p.stall_time_s = 1e9).field(),
        "stall_time_s"
    );
}

#[test]
fn start_temperatures_are_validated() {
    let cfg = JointConfig::<f64>::thesis_default().expect("valid");
    assert_eq!(
        JointController::with_temperatures(cfg, f64::NAN, 20.0)
            .unwrap_err()
            .field(),
        "temp_b_c"
    );
    assert_eq!(
        JointController::with_temperatures(cfg, 20.0, 95.0)
            .unwrap_err()
            .field(),
        "temp_r_c"
    );
    assert_eq!(
        JointController::with_temperatures(cfg, 10.0, 20.0)
            .unwrap_err()
            .field(),
        "temp_b_c"
    );
    let c = JointController::with_temperatures(cfg, 30.0, 40.0).expect("valid");
    assert_eq!(c.temperatures_c(), (30.0, 40.0));
}

#[test]
fn errors_display_the_field() {
    let text = ConfigError::Order {
        lower: "austenite_start_c",
        upper: "austenite_finish_c",
    }
    .to_string();
    assert!(
        text.contains("austenite_start_c") && text.contains("austenite_finish_c"),
        "{text}"
    );
    assert!(ConfigError::NonFinite("mass_kg")
        .to_string()
        .contains("mass_kg"));
    let boxed: Box<dyn std::error::Error> = Box::new(ConfigError::NotPositive("h"));
    assert!(boxed.to_string().contains('h'));
}

/// Values that pass a plain "finite and positive" check but break a derived
/// constant, and public constructors that used to take anything.
#[test]
fn extreme_values_are_rejected_at_construction() {
    // A subnormal area made both temperature estimates NaN from the first step.
    let w = WireParams {
        surface_area_m2: 5e-324,
        ..WireParams::<f64>::thesis_table1()
    };
    let err = JointConfig::try_new(w, ControllerParams::for_wire(&WireParams::thesis_table1()))
        .unwrap_err();
    assert_eq!(err.field(), "surface_area_m2", "{err}");
    let w32 = WireParams {
        surface_area_m2: 1e-45f32,
        ..WireParams::<f32>::thesis_table1()
    };
    let err = JointConfig::try_new(
        w32,
        ControllerParams::for_wire(&WireParams::thesis_table1()),
    )
    .unwrap_err();
    assert_eq!(err.field(), "surface_area_m2", "{err}");
    // A sample period of 1e-300 s is blamed on itself, not on stall_time_s.
    let wire = WireParams::<f64>::thesis_table1();
    let p = ControllerParams {
        sample_period_s: 1e-300,
        ..ControllerParams::for_wire(&wire)
    };
    assert_eq!(
        JointConfig::try_new(wire, p).unwrap_err().field(),
        "sample_period_s"
    );
    // In f32 a short period against a long thermal time constant rounds the
    // decay to exactly 1: caught as a derived constant, not left to drift.
    let slow = WireParams {
        convection_w_m2_c: 1e-3,
        ..WireParams::<f32>::thesis_table1()
    };
    let p32 = ControllerParams {
        sample_period_s: 1e-5f32,
        stall_time_s: 1e-3,
        ..ControllerParams::for_wire(&WireParams::thesis_table1())
    };
    let err = JointConfig::try_new(slow, p32).unwrap_err();
    assert!(matches!(err, ConfigError::Derived { .. }), "{err}");
}

#[test]
fn public_constructors_validate() {
    use smartjoint_core::{zoh, Arbiter, ArbiterLimits, Profile};
    let limits = ArbiterLimits {
        max_current_a: -1.0,
        deadband_a2: 0.0,
        switch_threshold_a2: 0.0,
        interlock_threshold_c: None,
        max_temperature_c: None,
    };
    assert_eq!(Arbiter::new(limits).unwrap_err().field(), "max_current_a");
    let nan_threshold = ArbiterLimits {
        max_current_a: 1.0,
        interlock_threshold_c: Some(f64::NAN),
        ..limits
    };
    assert_eq!(
        Arbiter::new(nan_threshold).unwrap_err().field(),
        "interlock_threshold_c"
    );
    let tiny = WireParams {
        surface_area_m2: 5e-324,
        ..WireParams::<f64>::thesis_table1()
    };
    assert_eq!(
        smartjoint_core::ThermalModel::try_new(&tiny, 0.05)
            .unwrap_err()
            .field(),
        "surface_area_m2"
    );
    assert_eq!(
        smartjoint_core::ThermalModel::try_new(&WireParams::thesis_table1(), 0.0)
            .unwrap_err()
            .field(),
        "sample_period_s"
    );
    assert_eq!(
        LinearizedPlant::try_new(&tiny, GainForm::Exact)
            .unwrap_err()
            .field(),
        "surface_area_m2"
    );
    // Finite B and τ whose product overflows: no model with a non-finite Γ.
    let a = nalgebra::SMatrix::<f64, 1, 1>::zeros();
    let b = nalgebra::SMatrix::<f64, 1, 1>::new(1e308);
    assert_eq!(zoh(&a, &b, 10.0).unwrap_err().field(), "b");
    assert_eq!(
        Profile::sine(0.0, 1.0, 1e308, 0.0).unwrap_err().field(),
        "frequency_hz"
    );
    assert_eq!(
        Profile::ramp(0.0, 1e308, 0.0, 1.0).unwrap_err().field(),
        "rate_rad_s"
    );
    assert_eq!(
        Profile::step(0.0, 1e300, 0.0).unwrap_err().field(),
        "after_rad"
    );
}

/// The latent heat enters the input gain as extra heat capacity across the
/// band: at T_o, c_p + ΔH a_A/2 (Table 1 with 24.2 J/g: 837.2 + 1,267 J/kg°C,
/// B × 0.398); 0 leaves the thesis' gain; the default controller uses it, the
/// thesis-literal one does not; a bad value is refused by name.
#[test]
fn latent_heat_lowers_the_input_gain_across_the_band() {
    let w = WireParams::<f64>::thesis_table1();
    let plain = LinearizedPlant::try_new(&w, GainForm::Exact).expect("valid");
    let latent = plain.with_latent_heat(&w, smartjoint_core::FLEXINOL_LATENT_HEAT_J_KG);
    let extra = 24_200.0 * std::f64::consts::PI / 60.0;
    assert_relative_eq!(
        latent.input_gain_rad_s_a2 / plain.input_gain_rad_s_a2,
        837.2 / (837.2 + extra),
        max_relative = 1e-12
    );
    assert_relative_eq!(
        latent.input_gain_rad_s_a2 / plain.input_gain_rad_s_a2,
        0.398,
        max_relative = 2e-3
    );
    assert_eq!(plain.with_latent_heat(&w, 0.0), plain);
    assert_eq!(latent.slope_rad_per_c, plain.slope_rad_per_c);
    let p = ControllerParams::for_wire(&w);
    assert_eq!(p.latent_heat_j_kg, 24_200.0);
    assert_eq!(p.thesis_literal().latent_heat_j_kg, 0.0);
    let cfg = smartjoint_core::JointConfig::try_new(w, p).expect("valid");
    assert_relative_eq!(
        cfg.plant().input_gain_rad_s_a2,
        latent.input_gain_rad_s_a2,
        max_relative = 1e-12
    );
    for bad in [-1.0, f64::NAN, 2e6] {
        let e = smartjoint_core::JointConfig::try_new(
            w,
            ControllerParams {
                latent_heat_j_kg: bad,
                ..p
            },
        )
        .expect_err("refused");
        assert!(format!("{e}").contains("latent_heat_j_kg"), "{e}");
    }
}

#[test]
fn a_bad_thermal_uncertainty_names_its_field() {
    let bound = |relative: f64, ambient_margin_c: f64| {
        move |p: &mut ControllerParams<f64>| {
            p.thermal_uncertainty = Some(ThermalUncertainty {
                relative,
                ambient_margin_c,
            });
        }
    };
    for (relative, margin, field) in [
        (1.0, 0.0, "thermal_uncertainty.relative"),
        (-0.1, 0.0, "thermal_uncertainty.relative"),
        (f64::NAN, 0.0, "thermal_uncertainty.relative"),
        (0.2, -1.0, "thermal_uncertainty.ambient_margin_c"),
        (0.2, f64::INFINITY, "thermal_uncertainty.ambient_margin_c"),
        // A room that warm leaves the 90 °C cap no room at all.
        (0.2, 80.0, "thermal_uncertainty.ambient_margin_c"),
    ] {
        assert_eq!(
            params_error(bound(relative, margin)).field(),
            field,
            "{relative} {margin}"
        );
    }
}

/// The bound starts at the warmest ambient, sits above the nominal estimate
/// and tightens the cap: at the same request the bounded controller gives
/// less current once the wire is warm.
#[test]
fn the_thermal_bound_starts_at_the_warmest_ambient_and_caps_first() {
    let w = WireParams::thesis_table1();
    let plain = ControllerParams::for_wire(&w);
    let bounded = ControllerParams {
        thermal_uncertainty: Some(ThermalUncertainty {
            relative: 0.2,
            ambient_margin_c: 3.0,
        }),
        ..plain
    };
    let mut a = JointController::new(JointConfig::try_new(w, plain).expect("valid"));
    let mut b = JointController::new(JointConfig::try_new(w, bounded).expect("valid"));
    assert_eq!(a.temperature_bounds_c(), None);
    assert_eq!(
        b.temperature_bounds_c(),
        Some((w.ambient_c + 3.0, w.ambient_c + 3.0))
    );
    let far = Setpoint {
        now_rad: 1.0,
        next_rad: 1.0,
    };
    let (mut first_less, mut sum_a, mut sum_b) = (None, 0.0, 0.0);
    for k in 0..400 {
        let (oa, ob) = (a.step(far, Some(0.0)), b.step(far, Some(0.0)));
        let (est, (hi_b, _)) = (b.temperatures_c().0, b.temperature_bounds_c().expect("set"));
        assert!(hi_b >= est, "sample {k}: bound {hi_b} below estimate {est}");
        assert!(hi_b <= 90.0 + 1e-6, "sample {k}: bound {hi_b} past the cap");
        if ob.current_b_a < oa.current_b_a && first_less.is_none() {
            first_less = Some(k);
        }
        sum_a += oa.current_b_a * oa.current_b_a;
        sum_b += ob.current_b_a * ob.current_b_a;
    }
    assert!(first_less.is_some(), "the bound never capped first");
    assert!(sum_b < sum_a, "{sum_b} vs {sum_a}");
}

/// C_A is validated but the controller's model has no stress: two wires
/// that differ only in it give the same controller, sample for sample (the
/// robustness study's `--oracle stress-influence` row is the nominal one).
#[test]
fn the_law_does_not_depend_on_the_stress_influence() {
    let nominal = WireParams::<f64>::thesis_table1();
    let soft = WireParams {
        stress_influence_pa_c: 0.5 * nominal.stress_influence_pa_c,
        ..nominal
    };
    let controller = |w: WireParams<f64>| {
        JointController::new(
            JointConfig::try_new(w, ControllerParams::for_wire(&w)).expect("valid"),
        )
    };
    let (mut a, mut b) = (controller(nominal), controller(soft));
    let (mut theta, mut heated_b, mut heated_r) = (0.0f64, false, false);
    for k in 0..400 {
        let target = if k < 200 { 0.5 } else { 0.1 };
        let (oa, ob) = (
            a.step(Setpoint::hold(target), Some(theta)),
            b.step(Setpoint::hold(target), Some(theta)),
        );
        assert_eq!(oa, ob, "sample {k}");
        theta += 0.02 * oa.current_b_a - 0.02 * oa.current_r_a;
        heated_b |= oa.current_b_a > 0.0;
        heated_r |= oa.current_r_a > 0.0;
    }
    assert!(heated_b && heated_r, "both wires were driven");
}

/// The default interlock sits 6 °C above the wire's room: the thesis' 26 °C
/// for Table 1, and a wire commissioned in a 30 °C room gets 36 °C and a
/// valid configuration (at 26 °C fixed it could not be configured at all).
#[test]
fn the_default_interlock_follows_the_room() {
    let wire = WireParams::<f64>::thesis_table1();
    let table1 = ControllerParams::for_wire(&wire);
    assert_eq!(table1.interlock_threshold_c, Some(26.0));
    let warm = WireParams {
        ambient_c: 30.0,
        ..wire
    };
    let params = ControllerParams::for_wire(&warm);
    assert_eq!(
        params.interlock_threshold_c,
        Some(30.0 + smartjoint_core::INTERLOCK_ABOVE_AMBIENT_C)
    );
    assert!(JointConfig::try_new(warm, params).is_ok());
    assert!(
        JointConfig::try_new(warm, table1).is_err(),
        "26 °C in a 30 °C room is refused"
    );
}
