//! The phenomena the rig must show on the frozen preset.

use smartjoint_core::WireParams;
use smartjoint_model::calibration::{
    cooling_time_constant_s, experiment_current_a, joint_cycle, single_wire_heating,
};
use smartjoint_model::{
    JointMechanics, Material, MechanicsParams, ModelError, PlantParams, Rig, SmaWire,
};

#[test]
fn single_wire_onset_near_a_s_and_completion_near_shifted_a_f() {
    let p = PlantParams::thesis_single_wire();
    let fig7 = single_wire_heating(p, 0.8, 20.0).expect("runs");
    println!("{fig7:?}");
    // Onset within a few degrees of A_s = 35 °C (the setup's small stress shifts it up a little).
    assert!(
        (35.0..42.0).contains(&fig7.onset_c),
        "onset at {} °C",
        fig7.onset_c
    );
    // 90 % of the stroke near A_f = 65 °C (the shift is σ/C_A, a few °C here).
    assert!(
        (55.0..75.0).contains(&fig7.ninety_percent_c),
        "90 % at {} °C",
        fig7.ninety_percent_c
    );
    // The stroke is most of the trained 60° bend.
    assert!(
        fig7.stroke_rad > 50f64.to_radians(),
        "stroke {}°",
        fig7.stroke_rad.to_degrees()
    );
}

#[test]
fn joint_cycle_matches_thesis_fig_11_and_14() {
    let p = PlantParams::thesis_joint();
    let c = joint_cycle(p, experiment_current_a(&p.wire)).expect("runs");
    println!("{c:?}");
    // SMA_B for 5 s bends the joint to about 60°, and the bend holds while it cools.
    assert!(
        c.bent_rad > 50f64.to_radians(),
        "bent to {}°",
        c.bent_rad.to_degrees()
    );
    assert!(c.after_wait_rad > 45f64.to_radians());
    // SMA_R with SMA_B cold straightens it (thesis Fig. 13: reset levels within ±0.0095 rad).
    assert!(
        c.reset_rad < 0.5f64.to_radians(),
        "reset to {}°",
        c.reset_rad.to_degrees()
    );
    // Fig. 14: the idle wire warms while the active one heats.
    assert!(c.idle_peak_c > 21.0 && c.idle_peak_c < c.active_peak_c);
    // No GPa stresses: the plateau bounds them.
    assert!(c.peak_stress_pa < 400e6, "{} MPa", c.peak_stress_pa / 1e6);
}

#[test]
fn resetting_while_the_bending_wire_is_hot_fails_to_straighten() {
    let p = PlantParams::thesis_joint();
    let current = experiment_current_a(&p.wire);
    let run = |b_during_reset: f64, wait_s: f64| {
        let mut rig = Rig::new(p).expect("valid");
        rig.step(current, 0.0, 5.0).expect("runs");
        rig.step(0.0, 0.0, wait_s.max(0.001)).expect("runs");
        let mut peak: f64 = 0.0;
        for _ in 0..100 {
            rig.step(b_during_reset, current, 0.05).expect("runs");
            peak = peak
                .max(rig.state().wire_b.stress_pa)
                .max(rig.state().wire_r.stress_pa);
        }
        (rig.angle_rad(), peak)
    };
    let (hot, hot_stress) = run(0.8, 0.0);
    let (cold, cold_stress) = run(0.0, 20.0);
    println!(
        "R with B hot: {:.1}° at {:.0} MPa; after B cooled: {:.1}° at {:.0} MPa",
        hot.to_degrees(),
        hot_stress / 1e6,
        cold.to_degrees(),
        cold_stress / 1e6
    );
    assert!(
        hot > 30f64.to_radians(),
        "with SMA_B hot the joint still reached {}°",
        hot.to_degrees()
    );
    assert!(cold < 0.5f64.to_radians());
    assert!(hot_stress > 1.5 * cold_stress);
}

#[test]
fn heating_and_cooling_paths_differ() {
    // Single wire: heat slowly into the band, then cool; compare the angle at the same temperature.
    let mut rig = Rig::new(PlantParams::thesis_single_wire()).expect("valid");
    let mut up = Vec::new();
    let mut down = Vec::new();
    for _ in 0..400 {
        rig.step(0.8, 0.0, 0.05).expect("runs");
        up.push((rig.temperatures_c().0, rig.angle_rad()));
    }
    for _ in 0..400 {
        rig.step(0.0, 0.0, 0.05).expect("runs");
        down.push((rig.temperatures_c().0, rig.angle_rad()));
    }
    let at = |curve: &[(f64, f64)], t: f64| {
        curve
            .iter()
            .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()))
            .map(|c| c.1)
            .unwrap_or(f64::NAN)
    };
    for t in [45.0, 55.0] {
        let (h, c) = (at(&up, t), at(&down, t));
        assert!(
            c - h > 10f64.to_radians(),
            "at {t} °C heating {}° vs cooling {}°",
            h.to_degrees(),
            c.to_degrees()
        );
    }
}

#[test]
fn the_wire_cools_with_the_thermal_time_constant() {
    let p = PlantParams::thesis_single_wire();
    let elapsed = cooling_time_constant_s(p).expect("runs");
    let tau = p.wire.thermal_time_constant_s();
    println!("cooled to 1/e in {elapsed:.2} s; m c_p/(h A_c) = {tau:.2} s");
    assert!((elapsed - tau).abs() < 0.05 * tau);
}

#[test]
fn an_impossible_configuration_is_an_error_not_a_panic() {
    let wire = SmaWire::new(WireParams::thesis_table1(), Material::spec_default()).expect("valid");
    let params = MechanicsParams {
        trained_bend_rad: 1.0,
        backbone_stiffness_nm_rad: 1e-3,
        heat_exchange_w_c: 0.0,
        // Far more than the wires and spring can hold anywhere in range.
        external_moment_nm: 5.0,
        hard_stop_rad: None,
        reset_trained_bend_rad: 0.0,
        lower_stop_rad: None,
        resetting_wire: true,
    };
    let joint = JointMechanics::new(wire, params).expect("valid parameters");
    let err = joint.balance(&joint.rest_state(), 20.0, 20.0).unwrap_err();
    assert!(matches!(err, ModelError::NoEquilibrium { .. }), "{err}");
    // Non-finite inputs are errors too.
    let mut rig = Rig::new(PlantParams::thesis_joint()).expect("valid");
    assert!(matches!(
        rig.step(f64::NAN, 0.0, 0.05),
        Err(ModelError::NonFinite(_))
    ));
    assert!(matches!(
        rig.step(-1.0, 0.0, 0.05),
        Err(ModelError::NonFinite(_))
    ));
}

#[test]
fn a_hard_stop_holds_the_angle() {
    let mut p = PlantParams::thesis_joint();
    p.joint.hard_stop_rad = Some(20f64.to_radians());
    let mut rig = Rig::new(p).expect("valid");
    rig.step(1.0, 0.0, 5.0).expect("runs");
    assert!((rig.angle_rad() - 20f64.to_radians()).abs() < 1e-9);
}

#[test]
fn damage_reduces_the_recoverable_strain_only_when_enabled() {
    let run = |enabled: bool| {
        let mut p = PlantParams::thesis_joint();
        p.damage.enabled = enabled;
        let mut rig = Rig::new(p).expect("valid");
        // Both wires fighting, hot and stressed: the thesis' Fig. 18 abuse.
        rig.step(1.2, 0.0, 4.0).expect("runs");
        rig.step(1.2, 1.2, 10.0).expect("runs");
        rig.state().wire_b.eps_l.min(rig.state().wire_r.eps_l)
    };
    let eps_l = WireParams::<f64>::thesis_table1().max_recoverable_strain;
    assert_eq!(run(false), eps_l);
    let damaged = run(true);
    // Permanent: the loss stays after the wires cool.
    assert!(damaged < 0.99 * eps_l, "ε_L {damaged}");
}

#[test]
fn wire_temperature_matches_the_analytic_solution() {
    let mut m = Material::spec_default();
    m.resistance_austenite_ohm = 0.9;
    m.resistance_martensite_ohm = 0.9;
    let params = WireParams::<f64>::thesis_table1();
    let wire = SmaWire::new(params, m).expect("valid");
    let mut s = wire.cold_state(0.0);
    let current = 0.7;
    let dt = 1e-3;
    for _ in 0..5000 {
        s.temp_c = wire.heat(&s, current, dt, 0.0, 20.0);
    }
    let ha = params.convection_w_m2_c * params.surface_area_m2;
    let steady = params.ambient_c + current * current * 0.9 / ha;
    let exact =
        steady + (params.ambient_c - steady) * (-5.0 / params.thermal_time_constant_s()).exp();
    assert!((s.temp_c - exact).abs() < 1e-9, "{} vs {}", s.temp_c, exact);
}

#[test]
fn the_heat_balance_pays_for_the_latent_heat() {
    // Nearly adiabatic (h = 1e-3 W/m²°C): the electrical energy goes into
    // sensible heat and, across the transformation, the latent heat m ΔH Δξ.
    let energy_terms = |latent_j_kg: f64| {
        let mut p = PlantParams::thesis_single_wire();
        p.wire.convection_w_m2_c = 1e-3;
        p.material.latent_heat_j_kg = latent_j_kg;
        let mut rig = Rig::new(p).expect("valid");
        rig.step(0.8, 0.0, 6.0).expect("runs");
        let s = rig.state().wire_b;
        let w = p.wire;
        let sensible = w.mass_kg * w.specific_heat_j_kg_c * (s.temp_c - w.ambient_c);
        let latent = w.mass_kg * latent_j_kg * (1.0 - s.xi);
        (rig.energy_j(), sensible, latent, s.xi)
    };
    let (e, sensible, latent, xi) = energy_terms(24.2e3);
    assert!(xi < 0.05, "transformed: ξ = {xi}");
    assert!(
        latent > 0.3 * sensible,
        "latent {latent} J vs sensible {sensible} J"
    );
    assert!(
        (e - sensible - latent).abs() < 0.01 * e,
        "{e} J in, {sensible} + {latent} J stored"
    );
    let (e0, sensible0, _, _) = energy_terms(0.0);
    assert!(
        (e0 - sensible0).abs() < 0.01 * e0,
        "{e0} J in, {sensible0} J stored"
    );
}

#[test]
fn latent_heat_slows_the_transformation_without_stalling_it() {
    // Heated at constant current, SMA_B transforms a little every 1 ms step
    // through its band (an explicit split of the latent heat would alternate
    // transforming and idle steps), and later than without latent heat.
    let p = PlantParams::thesis_joint();
    let through_band = |latent: f64| {
        let mut p = p;
        p.material.latent_heat_j_kg = latent;
        let mut rig = Rig::new(p).expect("valid");
        let (mut idle, mut steps, mut half_at) = (0, 0, f64::NAN);
        let mut xi = 1.0;
        for k in 0..6000 {
            rig.step(1.0, 0.0, 1e-3).expect("runs");
            let now = rig.state().wire_b.xi;
            if now < 0.95 && now > 0.2 {
                steps += 1;
                if now >= xi {
                    idle += 1;
                }
            }
            if half_at.is_nan() && now < 0.5 {
                half_at = k as f64 * 1e-3;
            }
            xi = now;
        }
        (idle, steps, half_at)
    };
    let (idle, steps, half_latent) = through_band(24.2e3);
    let (_, _, half_plain) = through_band(0.0);
    assert!(steps > 500, "{steps} steps in the band");
    assert_eq!(
        idle, 0,
        "{idle} of {steps} steps in the band did not transform"
    );
    assert!(
        half_latent > half_plain + 0.3,
        "half transformed at {half_latent} s vs {half_plain} s"
    );
}

#[test]
fn the_single_wire_bench_has_no_current_through_its_open_sma_r_output() {
    // The bench of thesis §3.5 has SMA_B alone: a current asked of SMA_R flows nowhere.
    let p = PlantParams::thesis_single_wire();
    let ambient = p.wire.ambient_c;
    let (mut driven, mut alone) = (Rig::new(p).expect("valid"), Rig::new(p).expect("valid"));
    for _ in 0..100 {
        driven.step(0.8, 1.0, 0.05).expect("runs");
        alone.step(0.8, 0.0, 0.05).expect("runs");
    }
    assert_eq!(driven.temperatures_c().1, ambient, "SMA_R heated");
    assert_eq!(
        driven.energy_j(),
        alone.energy_j(),
        "SMA_R's current counted"
    );
    assert_eq!(driven.angle_rad(), alone.angle_rad());
}

/// A room that changes under a running rig (a fan): the state is kept, and
/// from then on a hot wire cools faster with h × 1.5 and slower with h × 0.6.
#[test]
fn a_fan_switched_on_mid_run_cools_the_wire_faster() {
    let plant = smartjoint_model::PlantParams::thesis_joint();
    let heated = || {
        let mut rig = smartjoint_model::Rig::new(plant).expect("valid");
        rig.step(1.0, 0.0, 3.0).expect("steps");
        rig
    };
    let cooled_to = |factor: f64| {
        let mut rig = heated();
        let before = (rig.angle_rad(), rig.temperatures_c());
        rig.set_environment(plant.wire.convection_w_m2_c * factor, plant.wire.ambient_c)
            .expect("valid");
        // Nothing changes at the switch itself.
        assert_eq!((rig.angle_rad(), rig.temperatures_c()), before);
        rig.step(0.0, 0.0, 2.0).expect("steps");
        rig.temperatures_c().0
    };
    let (still, fan, draught_gone) = (cooled_to(1.0), cooled_to(1.5), cooled_to(0.6));
    assert!(
        fan < still && still < draught_gone,
        "{fan} {still} {draught_gone}"
    );
    let mut rig = heated();
    assert!(rig.set_environment(f64::NAN, 20.0).is_err());
    assert!(rig.set_environment(-1.0, 20.0).is_err());
}
