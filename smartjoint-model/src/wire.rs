//! One SMA wire: Liang-Rogers cosine kinetics in the stress–temperature plane,
//! Brinson's split of oriented martensite, the constitutive law and Eq. 3.
//!
//! State: temperature T, martensite fraction ξ, transformation strain ε_tr
//! (the strain carried by oriented martensite, |ε_tr| ≤ ε_L ξ) and the two
//! branch memories ξ_A, ξ_M. Stress σ = E(ξ)(ε − ε_tr), E(ξ) = E_A + ξ(E_M − E_A)
//! (Eq. 5 with Ω = −ε_L E(ξ) acting on the oriented part only; thermal
//! expansion produces no bending strain and is left out).

use crate::error::ModelError;
use crate::material::{Kinetics, Material};
use smartjoint_core::WireParams;
use std::f64::consts::PI;

/// The evolving state of one simulated wire.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmaWireState {
    /// Temperature, °C.
    pub temp_c: f64,
    /// Martensite fraction ξ in [0, 1].
    pub xi: f64,
    /// Transformation strain of oriented martensite (signed).
    pub eps_tr: f64,
    /// Forward-branch memory: the fraction the A→M curve starts from.
    pub xi_a: f64,
    /// Reverse-branch memory: the fraction the M→A curve starts from.
    pub xi_m: f64,
    /// Recoverable strain ε_L (reduced by damage).
    pub eps_l: f64,
    /// Stress at the last solve, Pa.
    pub stress_pa: f64,
}

/// The constants of one simulated SMA wire (the rig's truth; the
/// controller's own model of a wire is `smartjoint_core::WireParams`, and
/// `smartjoint_core::Wire` names which of the joint's two it drives).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmaWire {
    /// Geometry, thermal and transformation constants (thesis Table 1).
    pub params: WireParams<f64>,
    /// Full-model constants.
    pub material: Material,
}

impl SmaWire {
    /// Validates both parameter sets.
    pub fn new(params: WireParams<f64>, material: Material) -> Result<Self, ModelError> {
        params.validate()?;
        material.validate(&params)?;
        Ok(Self { params, material })
    }

    /// A cold wire in twinned martensite carrying `strain` as oriented
    /// martensite (stress-free: it was deformed in martensite).
    pub fn cold_state(&self, strain: f64) -> SmaWireState {
        let eps_l = self.params.max_recoverable_strain;
        SmaWireState {
            temp_c: self.params.ambient_c,
            xi: 1.0,
            eps_tr: strain.clamp(-eps_l, eps_l),
            xi_a: 1.0,
            xi_m: 1.0,
            eps_l,
            stress_pa: 0.0,
        }
    }

    /// E(ξ), Pa.
    pub fn modulus_pa(&self, xi: f64) -> f64 {
        let m = &self.material;
        m.young_austenite_pa + xi * (m.young_martensite_pa - m.young_austenite_pa)
    }

    /// R(ξ), Ω: linear between austenite and martensite (thesis Fig. 4).
    pub fn resistance_ohm(&self, xi: f64) -> f64 {
        let m = &self.material;
        m.resistance_austenite_ohm + xi * (m.resistance_martensite_ohm - m.resistance_austenite_ohm)
    }

    /// Where |σ| lies in the reorientation band: 0 at or below σ_s^cr, 1 at
    /// or above σ_f^cr, linear between.
    fn ramp_position(&self, stress_abs: f64) -> f64 {
        let (s, f) = (
            self.material.reorientation_start_pa,
            self.material.reorientation_finish_pa,
        );
        ((stress_abs - s) / (f - s)).clamp(0.0, 1.0)
    }

    /// Fraction of new or reoriented martensite that is oriented at band
    /// position `x` ([`Self::ramp_position`]): a cosine ramp from 0 to 1 (Brinson).
    fn orientation(x: f64) -> f64 {
        // Outside the band the ramp is exactly 0 or 1: no `cos` (bit-identical).
        if x == 0.0 {
            0.0
        } else if x == 1.0 {
            1.0
        } else {
            0.5 * (1.0 - (PI * x).cos())
        }
    }

    /// A bound at or above [`Self::orientation`]`(x)` as computed, without a
    /// `cos`: (1 − cos u)/2 for u = πx ≤ π is an alternating series of
    /// decreasing terms, so ending on a positive term (u¹⁰) bounds it from
    /// above (by at most u¹²/(2·12!) < 1e-3); the margin covers `cos`'s last
    /// bit and the rounding here. Exact (the same value) outside the band.
    fn orientation_upper_bound(x: f64) -> f64 {
        if x == 0.0 || x == 1.0 {
            return x;
        }
        let u2 = (PI * x) * (PI * x);
        let series = u2
            * (1.0 / 4.0
                - u2 * (1.0 / 48.0 - u2 * (1.0 / 1440.0 - u2 * (1.0 / 80640.0 - u2 / 7257600.0))));
        let bound = series * (1.0 + 1e-9) + 1e-15;
        if bound < 1.0 {
            bound
        } else {
            1.0
        }
    }

    /// The kinetic update from `prev` to (σ, T): the transformation is driven
    /// by where (σ, T) lies relative to the stress-shifted bands, not by the
    /// sign of dT, so loading at constant temperature forms martensite.
    pub fn kinetics(&self, prev: &SmaWireState, stress_pa: f64, temp_c: f64) -> SmaWireState {
        let (w, m) = (&self.params, &self.material);
        let s = stress_pa.abs();
        // Stress-shifted "effective" temperatures: T − |σ|/C (Liang-Rogers b = −a/C).
        let t_eff_a = temp_c - s / w.stress_influence_pa_c;
        let t_eff_m = temp_c - s / m.stress_influence_m_pa_c;
        let mut next = *prev;
        next.temp_c = temp_c;
        next.stress_pa = stress_pa;
        // Each branch and the orientation ramp are evaluated once, and only
        // when used (they hold every `cos` of a step).
        let x = self.ramp_position(s);
        let mut orientation = None;
        // No austenite left to form (ξ = 0) or none to lose (ξ = 1): skip
        // the branch and its `cos` (the comparison could not pass).
        let reverse_target = if prev.xi > 0.0 {
            self.reverse_curve(prev.xi_m, t_eff_a)
        } else {
            prev.xi
        };
        if reverse_target < prev.xi {
            // M → A: oriented and twinned martensite recover in proportion.
            next.xi = reverse_target.max(0.0);
            next.eps_tr = if prev.xi > 0.0 {
                prev.eps_tr * next.xi / prev.xi
            } else {
                0.0
            };
            // Memory: the A→M branch through the present point (background §2.1).
            next.xi_a = self.forward_memory(next.xi, t_eff_m);
        } else if prev.xi < 1.0 {
            let forward_target = self.forward_curve(prev.xi_a, t_eff_m);
            if forward_target > prev.xi {
                // A → M: the new martensite is oriented in proportion to the stress.
                next.xi = forward_target.min(1.0);
                let formed = next.xi - prev.xi;
                let oriented = Self::orientation(x);
                orientation = Some(oriented);
                next.eps_tr += prev.eps_l * formed * oriented * stress_pa.signum();
                next.xi_m = self.reverse_memory(next.xi, t_eff_a);
            }
        }
        // Reorientation of martensite above σ_s^cr (Brinson): twinned variants
        // take up strain in the direction of the stress; never undone by unloading.
        // When a bound of the ramp already shows the wire oriented at least
        // as far, the exact ramp could not move it either: its `cos` is skipped.
        let scale = prev.eps_l * next.xi;
        let settled = orientation.is_none() && {
            let most = scale * Self::orientation_upper_bound(x);
            (stress_pa > 0.0 && next.eps_tr >= most) || (stress_pa < 0.0 && next.eps_tr <= -most)
        };
        if !settled {
            let target = scale * orientation.unwrap_or_else(|| Self::orientation(x));
            if stress_pa > 0.0 && next.eps_tr < target {
                next.eps_tr = target;
            } else if stress_pa < 0.0 && next.eps_tr > -target {
                next.eps_tr = -target;
            }
        }
        next.eps_tr = next.eps_tr.clamp(-scale, scale);
        next
    }

    /// Rates of the two branches: (a_A, a_M) for the cosine, (k_A, k_M) for Tanaka.
    fn rates(&self) -> (f64, f64) {
        let (w, m) = (&self.params, &self.material);
        let (span_a, span_m) = (
            w.austenite_finish_c - w.austenite_start_c,
            m.martensite_start_c - m.martensite_finish_c,
        );
        match m.kinetics {
            Kinetics::Cosine => (PI / span_a, PI / span_m),
            Kinetics::Tanaka => (100f64.ln() / span_a, 100f64.ln() / span_m),
        }
    }

    /// M→A branch from `xi_m` at effective temperature `t` (Eq. 2 or Eq. 1).
    fn reverse_curve(&self, xi_m: f64, t: f64) -> f64 {
        let (a_s, a_f) = (
            self.params.austenite_start_c,
            self.params.austenite_finish_c,
        );
        let (rate, _) = self.rates();
        if t <= a_s {
            return xi_m;
        }
        match self.material.kinetics {
            Kinetics::Cosine if t >= a_f => 0.0,
            Kinetics::Cosine => 0.5 * xi_m * ((rate * (t - a_s)).cos() + 1.0),
            Kinetics::Tanaka => xi_m * (-rate * (t - a_s)).exp(),
        }
    }

    /// The ξ_M for which the M→A branch passes through (t, ξ).
    fn reverse_memory(&self, xi: f64, t: f64) -> f64 {
        let (a_s, a_f) = (
            self.params.austenite_start_c,
            self.params.austenite_finish_c,
        );
        let (rate, _) = self.rates();
        if t <= a_s {
            return xi;
        }
        let scale = match self.material.kinetics {
            Kinetics::Cosine if t >= a_f => return xi,
            Kinetics::Cosine => 0.5 * ((rate * (t - a_s)).cos() + 1.0),
            Kinetics::Tanaka => (-rate * (t - a_s)).exp(),
        };
        (xi / scale).clamp(xi, 1.0)
    }

    /// A→M branch from `xi_a` at effective temperature `t`.
    fn forward_curve(&self, xi_a: f64, t: f64) -> f64 {
        let (m_s, m_f) = (
            self.material.martensite_start_c,
            self.material.martensite_finish_c,
        );
        let (_, rate) = self.rates();
        if t >= m_s {
            return xi_a;
        }
        match self.material.kinetics {
            Kinetics::Cosine if t <= m_f => 1.0,
            Kinetics::Cosine => 0.5 * (1.0 - xi_a) * (rate * (t - m_f)).cos() + 0.5 * (1.0 + xi_a),
            Kinetics::Tanaka => 1.0 - (1.0 - xi_a) * (-rate * (m_s - t)).exp(),
        }
    }

    /// The ξ_A for which the A→M branch passes through (t, ξ).
    fn forward_memory(&self, xi: f64, t: f64) -> f64 {
        let (m_s, m_f) = (
            self.material.martensite_start_c,
            self.material.martensite_finish_c,
        );
        let (_, rate) = self.rates();
        if t >= m_s {
            return xi;
        }
        // Remaining austenite on the branch: (1 − ξ) = (1 − ξ_A)·g(t).
        let g = match self.material.kinetics {
            Kinetics::Cosine if t <= m_f => return xi,
            Kinetics::Cosine => 0.5 * (1.0 - (rate * (t - m_f)).cos()),
            Kinetics::Tanaka => (-rate * (m_s - t)).exp(),
        };
        (1.0 - (1.0 - xi) / g).clamp(0.0, xi)
    }

    /// σ − E(ξ(σ)) (ε − ε_tr(σ)) for the state reached from `prev` at (σ, T).
    fn residual(
        &self,
        prev: &SmaWireState,
        strain: f64,
        temp_c: f64,
        stress_pa: f64,
    ) -> (f64, SmaWireState) {
        let next = self.kinetics(prev, stress_pa, temp_c);
        (
            stress_pa - self.modulus_pa(next.xi) * (strain - next.eps_tr),
            next,
        )
    }

    /// Solves the constitutive law and the kinetics together for the stress at
    /// `strain` and `temp_c`, starting from the committed state `prev`.
    /// Bounded bracketing (Illinois) solver; errors instead of looping.
    pub fn solve(
        &self,
        prev: &SmaWireState,
        strain: f64,
        temp_c: f64,
    ) -> Result<SmaWireState, ModelError> {
        if !(strain.is_finite() && temp_c.is_finite()) {
            return Err(ModelError::NonFinite("wire strain or temperature"));
        }
        // To 1e-4 Pa, as the joint's balance (1 Pa here would leave the angle
        // ≈ 1e-8 rad off where the balance is shallow).
        let tol = |s: f64| 1e-4 + 4.0 * f64::EPSILON * s.abs();
        // Elastic guess from the previous transformation state: exact when
        // the step does not transform (the residual is then rounding only).
        let guess = self.modulus_pa(prev.xi) * (strain - prev.eps_tr);
        let (g0, s0) = self.residual(prev, strain, temp_c, guess);
        if g0.abs() <= tol(guess) {
            return Ok(s0);
        }
        let (mut lo, mut hi) = (guess - 1e6, guess + 1e6);
        let (mut g_lo, mut s_lo) = self.residual(prev, strain, temp_c, lo);
        let (mut g_hi, mut s_hi) = self.residual(prev, strain, temp_c, hi);
        let mut width = 1e6;
        let mut expansions = 0;
        while g_lo > 0.0 {
            width *= 4.0;
            hi = lo;
            g_hi = g_lo;
            s_hi = s_lo;
            lo -= width;
            (g_lo, s_lo) = self.residual(prev, strain, temp_c, lo);
            expansions += 1;
            if expansions > 40 {
                return Err(ModelError::NotConverged {
                    solver: "wire stress bracket",
                    iterations: 40,
                });
            }
        }
        while g_hi < 0.0 {
            width *= 4.0;
            lo = hi;
            g_lo = g_hi;
            s_lo = s_hi;
            hi += width;
            (g_hi, s_hi) = self.residual(prev, strain, temp_c, hi);
            expansions += 1;
            if expansions > 40 {
                return Err(ModelError::NotConverged {
                    solver: "wire stress bracket",
                    iterations: 40,
                });
            }
        }
        let mut side = 0i8;
        for i in 0..200 {
            if hi - lo < tol(hi) || g_lo == 0.0 || g_hi == 0.0 {
                break;
            }
            // Illinois, with a bisection every third step: kinks of the
            // kinetics can stall false position, never bisection.
            let falsi = (lo * g_hi - hi * g_lo) / (g_hi - g_lo);
            let mid = if i % 3 != 2 && falsi > lo && falsi < hi {
                falsi
            } else {
                0.5 * (lo + hi)
            };
            let (g, s) = self.residual(prev, strain, temp_c, mid);
            if g < 0.0 {
                lo = mid;
                g_lo = g;
                s_lo = s;
                if side == -1 {
                    g_hi *= 0.5;
                }
                side = -1;
            } else {
                hi = mid;
                g_hi = g;
                s_hi = s;
                if side == 1 {
                    g_lo *= 0.5;
                }
                side = 1;
            }
        }
        if hi - lo >= tol(hi) && g_lo != 0.0 && g_hi != 0.0 {
            return Err(ModelError::NotConverged {
                solver: "wire stress",
                iterations: 200,
            });
        }
        Ok(if g_lo.abs() <= g_hi.abs() { s_lo } else { s_hi })
    }

    /// The temperature of a step whose heat input alone would bring the wire
    /// to `joule_c`, once the transformation it drives has paid its latent
    /// heat: T* = T_J + (ΔH/c_p)(ξ(T*) − ξ_prev) on the branch the point
    /// demands, at the committed stress (M→A absorbs, A→M releases); `joule_c`
    /// when nothing transforms or ΔH = 0. Solved implicitly so a transforming
    /// wire heats steadily instead of stepping and pausing; the rig then
    /// commits T_J + (ΔH/c_p)Δξ with the Δξ the balance found, so energy is
    /// conserved exactly ([`SmaWire::latent_rise_c`]).
    pub fn latent_temperature_c(&self, prev: &SmaWireState, joule_c: f64) -> f64 {
        let (w, m) = (&self.params, &self.material);
        let lambda = m.latent_heat_j_kg / w.specific_heat_j_kg_c;
        if lambda <= 0.0 {
            return joule_c;
        }
        let s = prev.stress_pa.abs();
        let (shift_a, shift_m) = (s / w.stress_influence_pa_c, s / m.stress_influence_m_pa_c);
        let reverse = |t: f64| self.reverse_curve(prev.xi_m, t - shift_a);
        let target = if prev.xi > 0.0 {
            reverse(joule_c)
        } else {
            prev.xi
        };
        if target < prev.xi {
            // T* in [T_J + λ(ξ(T_J) − ξ_prev), T_J].
            let lo = joule_c + lambda * (target - prev.xi);
            return latent_temperature(
                joule_c,
                lambda,
                prev.xi,
                (lo, None),
                (joule_c, Some(target)),
                reverse,
            );
        }
        if prev.xi >= 1.0 {
            return joule_c;
        }
        let forward = |t: f64| self.forward_curve(prev.xi_a, t - shift_m);
        let target = forward(joule_c);
        if target > prev.xi {
            // T* in [T_J, T_J + λ(ξ(T_J) − ξ_prev)].
            let hi = joule_c + lambda * (target - prev.xi);
            return latent_temperature(
                joule_c,
                lambda,
                prev.xi,
                (joule_c, Some(target)),
                (hi, None),
                forward,
            );
        }
        joule_c
    }

    /// Temperature change from the latent heat of a change of ξ from
    /// `xi_before` to `xi_after`, °C: ΔH Δξ / c_p (M→A cools, A→M warms).
    pub fn latent_rise_c(&self, xi_before: f64, xi_after: f64) -> f64 {
        self.material.latent_heat_j_kg * (xi_after - xi_before) / self.params.specific_heat_j_kg_c
    }

    /// Exact temperature after `dt_s` at `current_a`, with convection to
    /// ambient and a conductance `exchange_w_c` to a neighbour at
    /// `neighbour_c` (both held over the step), Eq. 3 plus exchange.
    pub fn heat(
        &self,
        state: &SmaWireState,
        current_a: f64,
        dt_s: f64,
        exchange_w_c: f64,
        neighbour_c: f64,
    ) -> f64 {
        let decay = self.heat_decay(dt_s, exchange_w_c);
        self.heat_with_decay(state, current_a, decay, exchange_w_c, neighbour_c)
    }

    /// e^(−dt (h A_c + H_x)/(m c_p)): the part of [`SmaWire::heat`] that depends
    /// only on the step, computed once for many steps of the same length.
    pub fn heat_decay(&self, dt_s: f64, exchange_w_c: f64) -> f64 {
        let w = &self.params;
        let g = w.convection_w_m2_c * w.surface_area_m2 + exchange_w_c;
        (-dt_s * g / (w.mass_kg * w.specific_heat_j_kg_c)).exp()
    }

    /// [`SmaWire::heat`] with its `decay` from [`SmaWire::heat_decay`].
    pub fn heat_with_decay(
        &self,
        state: &SmaWireState,
        current_a: f64,
        decay: f64,
        exchange_w_c: f64,
        neighbour_c: f64,
    ) -> f64 {
        let w = &self.params;
        let convection = w.convection_w_m2_c * w.surface_area_m2;
        let g = convection + exchange_w_c;
        let t_eq = (convection * w.ambient_c + exchange_w_c * neighbour_c) / g;
        let power = current_a * current_a * self.resistance_ohm(state.xi);
        t_eq + (state.temp_c - t_eq) * decay + power / g * (1.0 - decay)
    }
}

/// The T in [lo, hi] with T = t_j + λ(ξ(T) − ξ_prev). h(T) = T − t_j −
/// λ(ξ(T) − ξ_prev) increases with slope ≥ 1 (ξ falls with T on either
/// branch), h(lo) ≤ 0 ≤ h(hi), and the bracket is λ|Δξ| wide (≈ 0.01 °C per
/// 1 ms step) with h nearly linear across it: secant steps from the two ends
/// (superlinear, ≈ 2 evaluations to |h| ≤ 1e-12 °C, the temperature error),
/// bisection if one leaves the bracket. An end whose ξ is known is not
/// evaluated again. Always returns a bracketed point.
fn latent_temperature(
    t_j: f64,
    lambda: f64,
    xi_prev: f64,
    (mut lo, xi_lo): (f64, Option<f64>),
    (mut hi, xi_hi): (f64, Option<f64>),
    curve: impl Fn(f64) -> f64,
) -> f64 {
    let h = |t: f64, xi: Option<f64>| t - t_j - lambda * (xi.unwrap_or_else(|| curve(t)) - xi_prev);
    let (h_lo, h_hi) = (h(lo, xi_lo), h(hi, xi_hi));
    if h_lo >= 0.0 {
        return lo;
    }
    if h_hi <= 0.0 {
        return hi;
    }
    // The two latest points of the secant.
    let (mut a, mut h_a, mut b, mut h_b) = (lo, h_lo, hi, h_hi);
    for _ in 0..60 {
        let secant = b - h_b * (b - a) / (h_b - h_a);
        let next = if secant > lo && secant < hi {
            secant
        } else {
            0.5 * (lo + hi)
        };
        let h_next = h(next, None);
        if h_next.abs() <= 1e-12 || hi - lo <= 1e-12 + 4.0 * f64::EPSILON * hi.abs() {
            return next;
        }
        if h_next < 0.0 {
            lo = next;
        } else {
            hi = next;
        }
        (a, h_a, b, h_b) = (b, h_b, next, h_next);
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::SmaWire;
    use proptest::prelude::*;

    /// The bound the kinetics skip a `cos` on must never be below the ramp as
    /// computed, or a wire would miss a reorientation it should take.
    fn check_bound(x: f64) -> Result<(), TestCaseError> {
        let (exact, bound) = (SmaWire::orientation(x), SmaWire::orientation_upper_bound(x));
        prop_assert!(
            bound >= exact,
            "x = {x:e}: bound {bound:e} < ramp {exact:e}"
        );
        // Tight enough to decide most samples without the `cos`.
        prop_assert!(
            bound - exact < 1e-3,
            "x = {x:e}: bound {bound:e}, ramp {exact:e}"
        );
        Ok(())
    }

    #[test]
    fn the_orientation_bound_is_exact_outside_the_band_and_above_it_inside() {
        assert_eq!(SmaWire::orientation_upper_bound(0.0), 0.0);
        assert_eq!(SmaWire::orientation_upper_bound(1.0), 1.0);
        // Dense over the band and geometric towards both of its ends.
        for i in 1..1_000_000 {
            check_bound(f64::from(i) * 1e-6).unwrap();
        }
        for k in 1..300 {
            let tiny = 10f64.powf(-f64::from(k));
            check_bound(tiny).unwrap();
            check_bound(1.0 - tiny.max(f64::EPSILON)).unwrap();
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(10_000))]
        #[test]
        fn the_orientation_bound_never_falls_below_the_ramp(x in 0.0f64..=1.0) {
            check_bound(x)?;
        }
    }
}
