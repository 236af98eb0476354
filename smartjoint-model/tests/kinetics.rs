//! Properties of the wire's kinetics: continuity at reversals, bounds.

use proptest::prelude::*;
use smartjoint_core::WireParams;
use smartjoint_model::{Material, Wire};

fn wire() -> Wire {
    Wire::new(WireParams::thesis_table1(), Material::spec_default()).expect("valid")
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
    ) {
        let w = wire();
        let sigma = stress_mpa * 1e6;
        let mut s = w.cold_state(0.0);
        let dt_c = 0.05;
        let mut path = Vec::new();
        let mut t = 20.0;
        while t < peak { t += dt_c; path.push(t); }
        while t > trough { t -= dt_c; path.push(t); }
        while t < second_peak { t += dt_c; path.push(t); }
        // Largest slope of either cosine branch, per °C, with margin.
        let max_slope = 0.5 * std::f64::consts::PI / 10.0 * 1.5;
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
