//! Properties of the wire's kinetics: continuity at reversals, bounds.

use proptest::prelude::*;
use smartjoint_core::WireParams;
use smartjoint_model::material::Kinetics;
use smartjoint_model::{Material, SmaWire};

fn wire_with(kinetics: Kinetics) -> SmaWire {
    SmaWire::new(
        WireParams::thesis_table1(),
        Material {
            kinetics,
            ..Material::spec_default()
        },
    )
    .expect("valid")
}

fn wire() -> SmaWire {
    wire_with(Kinetics::Cosine)
}

fn kinetics() -> impl Strategy<Value = Kinetics> {
    prop_oneof![Just(Kinetics::Cosine), Just(Kinetics::Tanaka)]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    /// ξ moves continuously when heating reverses to cooling (and back)
    /// mid-transformation, at any constant stress: small temperature steps
    /// give small fraction steps, never a jump to another branch.
    #[test]
    fn fraction_is_continuous_across_reversals(
        stress_mpa in -150.0f64..150.0,
        peak in 40.0f64..80.0,
        trough in 15.0f64..40.0,
        second_peak in 40.0f64..90.0,
        kinetics in kinetics(),
    ) {
        let w = wire_with(kinetics);
        let sigma = stress_mpa * 1e6;
        let mut s = w.cold_state(0.0);
        let dt_c = 0.05;
        let mut path = Vec::new();
        let mut t = 20.0;
        while t < peak { t += dt_c; path.push(t); }
        while t > trough { t -= dt_c; path.push(t); }
        while t < second_peak { t += dt_c; path.push(t); }
        // Largest slope of either branch, per °C, with margin: π/2 per band
        // width for the cosine, ln(100) per band width for Tanaka (band 10 °C).
        let max_slope = 100f64.ln() / 10.0 * 1.5;
        for &temp in &path {
            let next = w.kinetics(&s, sigma, temp);
            prop_assert!((0.0..=1.0).contains(&next.xi));
            prop_assert!(next.eps_tr.abs() <= next.eps_l * next.xi + 1e-12);
            prop_assert!((next.xi - s.xi).abs() <= max_slope * dt_c + 1e-9,
                "jump {} -> {} at {} °C", s.xi, next.xi, temp);
            s = next;
        }
    }

    /// The stress solve always converges and satisfies the constitutive law.
    #[test]
    fn stress_solve_satisfies_the_constitutive_law(
        strain in -0.06f64..0.06,
        temp in 0.0f64..150.0,
    ) {
        let w = wire();
        let s = w.solve(&w.cold_state(0.0), strain, temp).expect("converges");
        let residual = s.stress_pa - w.modulus_pa(s.xi) * (strain - s.eps_tr);
        prop_assert!(residual.abs() < 1e3, "residual {} Pa", residual);
        // Bounded by the transformation plateau, never GPa.
        prop_assert!(s.stress_pa.abs() < 2e9);
    }
}

/// Tanaka's kinetics (thesis Eq. 1) heat the same single wire with its onset
/// at A_s and 99 % of the reverse transformation by A_f, like the cosine.
#[test]
fn tanaka_and_cosine_agree_on_the_band() {
    for k in [Kinetics::Cosine, Kinetics::Tanaka] {
        let w = wire_with(k);
        let mut s = w.cold_state(0.0);
        let mut at = |t: f64| {
            s = w.kinetics(&s, 0.0, t);
            s.xi
        };
        assert_eq!(at(34.9), 1.0);
        let mid = at(50.0);
        assert!(mid > 0.05 && mid < 0.95, "{k:?}: ξ(50 °C) = {mid}");
        assert!(at(65.0) <= 0.01 + 1e-12, "{k:?}");
    }
}
