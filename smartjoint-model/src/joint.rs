//! The antagonistic joint: two wires bending about their trained shapes, a
//! backbone spring, an optional external moment and hard stop, and the
//! quasi-static moment balance solved every internal step.
//!
//! Kinematics (thesis Eq. 6): a wire bent by Δθ from its trained shape has
//! surface strain ε = Δθ d / (2 l_c). SMA_B is trained at θ_B*, so
//! ε_B = (θ_B* − θ) d/(2 l_c); SMA_R is trained straight, ε_R = θ d/(2 l_c).
//! Each wire's moment on the joint is its stress times the section modulus
//! S = π d³/32 (linear-elastic bending of a round wire), so the balance is
//! F(θ) = S σ_B(θ) − S σ_R(θ) − K_b θ − M_ext = 0, F decreasing in θ.

use crate::error::{check, ModelError};
use crate::wire::{SmaWire, SmaWireState};
use serde::{Deserialize, Serialize};

/// Mechanical parameters of the joint (the ones the thesis does not give are
/// calibrated: see the crate docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MechanicsParams {
    /// Trained bend of SMA_B θ_B*, rad.
    pub trained_bend_rad: f64,
    /// Backbone spring stiffness K_b, N·m/rad (rest at θ = 0).
    pub backbone_stiffness_nm_rad: f64,
    /// Thermal conductance between the two wires, W/°C (thesis Fig. 14).
    pub heat_exchange_w_c: f64,
    /// Constant external moment opposing bending, N·m.
    pub external_moment_nm: f64,
    /// Hard stop: the angle cannot exceed this, rad (an obstacle).
    pub hard_stop_rad: Option<f64>,
    /// Trained shape of SMA_R θ_R*, rad: 0 is straight, below 0 past straight
    /// (a wire trained or mounted with a pre-strain, so it still pulls at
    /// θ = 0). SMA_R's strain is (θ − θ_R*) d/(2 l_c).
    pub reset_trained_bend_rad: f64,
    /// Lower stop: the angle cannot go below this, rad (the links meeting
    /// when straight).
    pub lower_stop_rad: Option<f64>,
    /// `false` for the single-wire rig of thesis §3.5 (SMA_B alone).
    pub resetting_wire: bool,
}

impl MechanicsParams {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), ModelError> {
        check(self.trained_bend_rad, "trained_bend_rad", true)?;
        check(
            self.backbone_stiffness_nm_rad,
            "backbone_stiffness_nm_rad",
            true,
        )?;
        check(self.heat_exchange_w_c, "heat_exchange_w_c", false)?;
        if self.heat_exchange_w_c < 0.0 {
            return Err(ModelError::Parameter {
                field: "heat_exchange_w_c",
                reason: "must be >= 0",
            });
        }
        check(self.external_moment_nm, "external_moment_nm", false)?;
        if let Some(stop) = self.hard_stop_rad {
            check(stop, "hard_stop_rad", false)?;
        }
        check(self.reset_trained_bend_rad, "reset_trained_bend_rad", false)?;
        if !(-0.5..=0.5).contains(&self.reset_trained_bend_rad) {
            return Err(ModelError::Parameter {
                field: "reset_trained_bend_rad",
                reason: "must be within ±0.5 rad of straight",
            });
        }
        if let Some(stop) = self.lower_stop_rad {
            check(stop, "lower_stop_rad", false)?;
            if self.hard_stop_rad.is_some_and(|upper| upper <= stop) || stop > 0.0 {
                return Err(ModelError::Parameter {
                    field: "lower_stop_rad",
                    reason: "must be at most 0 (the rest angle) and below hard_stop_rad",
                });
            }
        }
        Ok(())
    }
}

/// One trial of [`JointMechanics::balance`]: SMA_B's stress, the residual, the angle and both wires.
#[derive(Debug, Clone, Copy)]
struct Trial {
    sigma_b: f64,
    g: f64,
    theta: f64,
    b: SmaWireState,
    r: SmaWireState,
}

/// Search range of the balance, rad: a joint bent past these is broken.
pub const ANGLE_RANGE_RAD: (f64, f64) = (-1.5, 3.0);

/// Both simulated wires and the angle after a balance (the plant's state;
/// the controller's is `smartjoint_core::JointState`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MechanicsState {
    /// Joint angle θ, rad.
    pub theta_rad: f64,
    /// SMA_B.
    pub wire_b: SmaWireState,
    /// SMA_R (unused when the rig has no resetting wire).
    pub wire_r: SmaWireState,
    /// |Δθ| of the last balance, rad (warm start of [`JointMechanics::balance_nested`]).
    pub last_step_rad: f64,
    /// Slope of [`JointMechanics::balance`]'s residual (SMA_R's strain mismatch per
    /// pascal of σ_B, 1/Pa; without SMA_R the net moment over S per pascal)
    /// where its last transforming step ended: the
    /// warm start of the next (0: none yet).
    pub balance_slope: f64,
    /// How far the last balance's σ_B lay from its elastic prediction, Pa:
    /// the next step's first guess adds it (a transformation moves smoothly).
    pub balance_offset_pa: f64,
}

/// The simulated joint's mechanics: one wire model for both wires, and the
/// joint's parameters (the controller of a joint is `smartjoint_core::JointController`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointMechanics {
    /// The wire model (both wires share the material, thesis §2.4.1).
    pub wire: SmaWire,
    /// Mechanics.
    pub params: MechanicsParams,
    strain_per_rad: f64,
    section_modulus_m3: f64,
}

impl JointMechanics {
    /// Validates the parameters.
    pub fn new(wire: SmaWire, params: MechanicsParams) -> Result<Self, ModelError> {
        params.validate()?;
        let d = wire.params.diameter_m;
        Ok(Self {
            strain_per_rad: d / (2.0 * wire.params.curved_length_m),
            section_modulus_m3: std::f64::consts::PI * d * d * d / 32.0,
            wire,
            params,
        })
    }

    /// Surface strain per radian of bend, d/(2 l_c).
    pub fn strain_per_rad(&self) -> f64 {
        self.strain_per_rad
    }

    /// The rest state: θ = 0, both wires cold; SMA_B carries its bend from
    /// θ_B* as oriented martensite, so nothing is stressed.
    pub fn rest_state(&self) -> MechanicsState {
        MechanicsState {
            theta_rad: 0.0,
            wire_b: self
                .wire
                .cold_state(self.params.trained_bend_rad * self.strain_per_rad),
            // Stress-free at rest: SMA_R was mounted in martensite, its
            // pre-strain carried as oriented martensite.
            wire_r: self
                .wire
                .cold_state(-self.params.reset_trained_bend_rad * self.strain_per_rad),
            last_step_rad: 0.0,
            balance_slope: 0.0,
            balance_offset_pa: 0.0,
        }
    }

    /// Solves the moment balance for the wires at `temp_b`, `temp_r` (°C),
    /// from the committed state `prev`; a hard stop clamps the angle when the
    /// net moment pushes past it.
    ///
    /// One unknown, SMA_B's stress σ_B, and no nested solve: for a trial σ_B
    /// SMA_B's kinetics give its strain and so θ, the balance then fixes σ_R,
    /// and SMA_R's kinetics give its strain; the residual is SMA_R's strain
    /// mismatch ε_R(σ_R) − (θ − θ_R*) d/(2 l_c), increasing in σ_B. The first
    /// guess is the elastic predictor (ξ and ε_tr held, the balance linear)
    /// plus the last step's offset from it; a step that transforms then takes
    /// Newton on a carried slope, secant steps to a bracket and Anderson–Björck
    /// false position (see `solve_stress_b`). Stresses converge to 1e-4 Pa (θ
    /// to ≈ 1e-13 rad); [`JointMechanics::balance_nested`] is the slow reference.
    // Inlined into `Rig::step`, so the new state is built where it is kept:
    // called, it was copied twice per 1 ms step (memcpy 3.7 % → 1.3 % of
    // `smartjoint thesis` in perf).
    #[inline]
    pub fn balance(
        &self,
        prev: &MechanicsState,
        temp_b: f64,
        temp_r: f64,
    ) -> Result<MechanicsState, ModelError> {
        if !(temp_b.is_finite() && temp_r.is_finite()) {
            return Err(ModelError::NonFinite("wire strain or temperature"));
        }
        let (min, max) = ANGLE_RANGE_RAD;
        let stop = self.params.hard_stop_rad.filter(|&s| s < max);
        let upper = stop.map_or(max, |s| s.min(max));
        let floor = self.params.lower_stop_rad.filter(|&s| s > min);
        let lower = floor.map_or(min, |s| s.max(min));
        let at_stop = |theta: f64, b: SmaWireState, r: SmaWireState| MechanicsState {
            theta_rad: theta,
            wire_b: b,
            wire_r: r,
            last_step_rad: (theta - prev.theta_rad).abs(),
            balance_slope: prev.balance_slope,
            balance_offset_pa: prev.balance_offset_pa,
        };
        // Resting on a stop: the usual case is that it still pushes.
        if stop.is_some() && prev.theta_rad >= upper {
            let (f, b, r) = self.net_moment(prev, upper, temp_b, temp_r)?;
            if f > 0.0 {
                return Ok(at_stop(upper, b, r));
            }
        }
        if floor.is_some() && prev.theta_rad <= lower {
            let (f, b, r) = self.net_moment(prev, lower, temp_b, temp_r)?;
            if f < 0.0 {
                return Ok(at_stop(lower, b, r));
            }
        }
        let (t, slope, offset) = self.solve_stress_b(prev, temp_b, temp_r)?;
        if t.theta > upper && stop.is_some() {
            let (_, b, r) = self.net_moment(prev, upper, temp_b, temp_r)?;
            return Ok(at_stop(upper, b, r));
        }
        if t.theta < lower && floor.is_some() {
            let (_, b, r) = self.net_moment(prev, lower, temp_b, temp_r)?;
            return Ok(at_stop(lower, b, r));
        }
        if !(min..=max).contains(&t.theta) {
            let low_nm = self
                .net_moment(prev, min, temp_b, temp_r)
                .map_or(f64::NAN, |m| m.0);
            let high_nm = self
                .net_moment(prev, max, temp_b, temp_r)
                .map_or(f64::NAN, |m| m.0);
            return Err(ModelError::NoEquilibrium {
                min_rad: min,
                max_rad: max,
                low_nm,
                high_nm,
            });
        }
        Ok(MechanicsState {
            theta_rad: t.theta,
            wire_b: t.b,
            wire_r: t.r,
            last_step_rad: (t.theta - prev.theta_rad).abs(),
            balance_slope: slope,
            balance_offset_pa: offset,
        })
    }

    /// Both wires' states and the residual for a trial SMA_B stress (Pa).
    fn trial(&self, prev: &MechanicsState, sigma_b: f64, temp_b: f64, temp_r: f64) -> Trial {
        let w = &self.wire;
        self.trial_with(
            prev,
            sigma_b,
            temp_r,
            |s| w.kinetics(&prev.wire_b, s, temp_b),
            |s| w.kinetics(&prev.wire_r, s, temp_r),
        )
    }

    /// [`JointMechanics::trial`] with each wire's state at a stress given by `wire_b`
    /// and `wire_r` (the kinetics, or the committed state held).
    fn trial_with(
        &self,
        prev: &MechanicsState,
        sigma_b: f64,
        temp_r: f64,
        wire_b: impl Fn(f64) -> SmaWireState,
        wire_r: impl Fn(f64) -> SmaWireState,
    ) -> Trial {
        let (w, p) = (&self.wire, &self.params);
        let k = self.strain_per_rad;
        let b = wire_b(sigma_b);
        let theta = p.trained_bend_rad - (b.eps_tr + sigma_b / w.modulus_pa(b.xi)) / k;
        // The balance S σ_B − S σ_R − K_b θ − M = 0 gives σ_R.
        let sigma_r = sigma_b
            - (p.backbone_stiffness_nm_rad * theta + p.external_moment_nm)
                / self.section_modulus_m3;
        let (g, r) = if p.resetting_wire {
            let r = wire_r(sigma_r);
            let g =
                r.eps_tr + sigma_r / w.modulus_pa(r.xi) - (theta - p.reset_trained_bend_rad) * k;
            (g, r)
        } else {
            // No SMA_R: the residual is the net moment over S, in Pa.
            let r = SmaWireState {
                temp_c: temp_r,
                ..prev.wire_r
            };
            (sigma_r, r)
        };
        Trial {
            sigma_b,
            g,
            theta,
            b,
            r,
        }
    }

    /// dg/dσ_B with both wires' ξ and ε_tr held as in `prev` (the elastic slope).
    fn elastic_slope(&self, prev: &MechanicsState) -> f64 {
        let w = &self.wire;
        let e_b = w.modulus_pa(prev.wire_b.xi);
        // dσ_R/dσ_B = 1 + K_b/(S E_B k): the spring sees the angle SMA_B's strain sets.
        let dsr = 1.0
            + self.params.backbone_stiffness_nm_rad
                / (self.section_modulus_m3 * e_b * self.strain_per_rad);
        if self.params.resetting_wire {
            dsr / w.modulus_pa(prev.wire_r.xi) + 1.0 / e_b
        } else {
            dsr
        }
    }

    /// The root of the residual in σ_B, and the residual's slope there.
    ///
    /// First guess: the elastic predictor plus the offset from it the last
    /// balance ended with (exact on a step that does not transform after one
    /// that did not; close on a transforming step after a transforming one,
    /// as the transformation moves smoothly). Then Newton on the slope the
    /// last transforming step ended with, secant steps until the root is
    /// bracketed, and Anderson–Björck false position inside the bracket,
    /// bisecting whenever that fails to halve it.
    fn solve_stress_b(
        &self,
        prev: &MechanicsState,
        temp_b: f64,
        temp_r: f64,
    ) -> Result<(Trial, f64, f64), ModelError> {
        let elastic = self.elastic_slope(prev);
        let tol = |s: f64| 1e-4 + 4.0 * f64::EPSILON * s.abs();
        let done = |t: &Trial| t.g.abs() <= elastic * tol(t.sigma_b);
        let eval = |sigma: f64| {
            let t = self.trial(prev, sigma, temp_b, temp_r);
            if t.g.is_finite() {
                Ok(t)
            } else {
                Err(ModelError::NonFinite("moment balance residual"))
            }
        };
        // Elastic predictor: the residual is linear while ξ and ε_tr are held,
        // so one Newton step from the last stress lands on its root.
        let s0 = prev.wire_b.stress_pa;
        let predicted = s0 - self.frozen_g(prev, s0) / elastic;
        let solved = |t: Trial, slope: f64| Ok((t, slope, t.sigma_b - predicted));
        let first = eval(predicted + prev.balance_offset_pa)?;
        if done(&first) {
            return solved(first, prev.balance_slope);
        }
        // The transformation only steepens the residual: a carried slope below
        // the elastic one is stale.
        let carried = prev.balance_slope;
        let mut slope = if carried.is_finite() && carried >= elastic {
            carried
        } else {
            elastic
        };
        let mut a = first;
        let (mut lo, mut hi);
        let mut steps = 0;
        loop {
            let next = eval(a.sigma_b - a.g / slope)?;
            if done(&next) {
                return solved(next, slope);
            }
            if (next.g > 0.0) != (a.g > 0.0) {
                (lo, hi) = if next.g < 0.0 { (next, a) } else { (a, next) };
                break;
            }
            // Same side: the secant slope if it is a slope (at most halving
            // the step), else double the step.
            let secant = (next.g - a.g) / (next.sigma_b - a.sigma_b);
            slope = if secant.is_finite() && secant > 0.0 {
                secant.min(2.0 * slope).max(0.25 * slope)
            } else {
                0.5 * slope
            };
            a = next;
            steps += 1;
            if steps > 60 {
                return Err(ModelError::NotConverged {
                    solver: "moment balance bracket",
                    iterations: 60,
                });
            }
        }
        let (mut g_lo, mut g_hi) = (lo.g, hi.g);
        let mut last_side = 0i8;
        let mut width = hi.sigma_b - lo.sigma_b;
        for i in 0..200 {
            if hi.sigma_b - lo.sigma_b <= tol(hi.sigma_b) {
                break;
            }
            let falsi = (lo.sigma_b * g_hi - hi.sigma_b * g_lo) / (g_hi - g_lo);
            let halved = hi.sigma_b - lo.sigma_b <= 0.5 * width;
            if i % 2 == 1 {
                width = hi.sigma_b - lo.sigma_b;
            }
            let mid = if (i % 2 == 0 || halved) && falsi > lo.sigma_b && falsi < hi.sigma_b {
                falsi
            } else {
                0.5 * (lo.sigma_b + hi.sigma_b)
            };
            let t = eval(mid)?;
            if done(&t) {
                let slope = (g_hi - g_lo) / (hi.sigma_b - lo.sigma_b);
                return solved(t, if slope.is_finite() { slope } else { 0.0 });
            }
            // Anderson–Björck: scale the stale end by 1 − g_new/g_old (0.5 if that is not positive).
            let side = if t.g < 0.0 { -1 } else { 1 };
            if side == -1 {
                if last_side == -1 {
                    let m = 1.0 - t.g / g_lo;
                    g_hi *= if m > 0.0 { m } else { 0.5 };
                }
                g_lo = t.g;
                lo = t;
            } else {
                if last_side == 1 {
                    let m = 1.0 - t.g / g_hi;
                    g_lo *= if m > 0.0 { m } else { 0.5 };
                }
                g_hi = t.g;
                hi = t;
            }
            last_side = side;
        }
        if hi.sigma_b - lo.sigma_b > tol(hi.sigma_b) {
            return Err(ModelError::NotConverged {
                solver: "moment balance",
                iterations: 200,
            });
        }
        let slope = (hi.g - lo.g) / (hi.sigma_b - lo.sigma_b);
        let slope = if slope.is_finite() { slope } else { 0.0 };
        solved(if lo.g.abs() <= hi.g.abs() { lo } else { hi }, slope)
    }

    /// The residual at σ_B with both wires' ξ and ε_tr held as in `prev`.
    fn frozen_g(&self, prev: &MechanicsState, sigma_b: f64) -> f64 {
        let held = |state: &SmaWireState, stress_pa: f64| SmaWireState {
            stress_pa,
            ..*state
        };
        self.trial_with(
            prev,
            sigma_b,
            prev.wire_r.temp_c,
            |s| held(&prev.wire_b, s),
            |s| held(&prev.wire_r, s),
        )
        .g
    }

    /// Net moment at θ given both wires' temperatures, from the committed state.
    fn net_moment(
        &self,
        prev: &MechanicsState,
        theta: f64,
        temp_b: f64,
        temp_r: f64,
    ) -> Result<(f64, SmaWireState, SmaWireState), ModelError> {
        let k = self.strain_per_rad;
        let b = self.wire.solve(
            &prev.wire_b,
            (self.params.trained_bend_rad - theta) * k,
            temp_b,
        )?;
        let r = if self.params.resetting_wire {
            self.wire.solve(
                &prev.wire_r,
                (theta - self.params.reset_trained_bend_rad) * k,
                temp_r,
            )?
        } else {
            SmaWireState {
                temp_c: temp_r,
                ..prev.wire_r
            }
        };
        let moment = self.section_modulus_m3 * (b.stress_pa - r.stress_pa)
            - self.params.backbone_stiffness_nm_rad * theta
            - self.params.external_moment_nm;
        Ok((moment, b, r))
    }

    /// The reference solver of the moment balance: a bracketing search on θ
    /// with each wire's stress solved at every trial angle (nested, about 15×
    /// the work of [`JointMechanics::balance`]). Kept for the tests, which compare the
    /// two; the rig uses [`JointMechanics::balance`].
    pub fn balance_nested(
        &self,
        prev: &MechanicsState,
        temp_b: f64,
        temp_r: f64,
    ) -> Result<MechanicsState, ModelError> {
        let (min, max) = ANGLE_RANGE_RAD;
        let upper = self.params.hard_stop_rad.map_or(max, |s| s.min(max));
        let lower = self.params.lower_stop_rad.map_or(min, |s| s.max(min));
        let eval = |theta: f64| self.net_moment(prev, theta, temp_b, temp_r);
        let start = prev.theta_rad.clamp(lower, upper);
        let (f0, b0, r0) = eval(start)?;
        if f0 == 0.0 {
            return Ok(MechanicsState {
                theta_rad: start,
                wire_b: b0,
                wire_r: r0,
                last_step_rad: 0.0,
                balance_slope: prev.balance_slope,
                balance_offset_pa: prev.balance_offset_pa,
            });
        }
        // Expand from the previous angle in the direction the moment points,
        // starting from twice the last step's motion (warm start).
        let mut step = (2.0 * prev.last_step_rad).clamp(1e-7, 1e-2);
        let (mut a, mut fa, mut sa) = (start, f0, (b0, r0));
        let (mut c, mut fc, mut sc);
        loop {
            let next = if f0 > 0.0 {
                (a + step).min(upper)
            } else {
                (a - step).max(lower)
            };
            let (f, b, r) = eval(next)?;
            if (f > 0.0) != (f0 > 0.0) || f == 0.0 {
                (c, fc, sc) = (next, f, (b, r));
                break;
            }
            if next == upper && f0 > 0.0 {
                // Still pushing at the stop (or the range end).
                if self.params.hard_stop_rad.is_some() && upper < max {
                    let moved = (upper - prev.theta_rad).abs();
                    return Ok(MechanicsState {
                        theta_rad: upper,
                        wire_b: b,
                        wire_r: r,
                        last_step_rad: moved,
                        balance_slope: prev.balance_slope,
                        balance_offset_pa: prev.balance_offset_pa,
                    });
                }
                return Err(ModelError::NoEquilibrium {
                    min_rad: min,
                    max_rad: max,
                    low_nm: f0,
                    high_nm: f,
                });
            }
            if next == lower && f0 < 0.0 {
                if self.params.lower_stop_rad.is_some() && lower > min {
                    return Ok(MechanicsState {
                        theta_rad: lower,
                        wire_b: b,
                        wire_r: r,
                        last_step_rad: (lower - prev.theta_rad).abs(),
                        balance_slope: prev.balance_slope,
                        balance_offset_pa: prev.balance_offset_pa,
                    });
                }
                return Err(ModelError::NoEquilibrium {
                    min_rad: min,
                    max_rad: max,
                    low_nm: f,
                    high_nm: f0,
                });
            }
            (a, fa, sa) = (next, f, (b, r));
            step *= 2.0;
        }
        // Illinois on [a, c] (either order).
        let mut side = 0i8;
        for i in 0..100 {
            if (c - a).abs() < 1e-12 || fc == 0.0 {
                break;
            }
            // Illinois, with a bisection every third step (kinks stall false position).
            let falsi = (a * fc - c * fa) / (fc - fa);
            let inside = (falsi - a) * (falsi - c) < 0.0;
            let mid = if i % 3 != 2 && inside {
                falsi
            } else {
                0.5 * (a + c)
            };
            let (f, b, r) = eval(mid)?;
            if (f > 0.0) == (fa > 0.0) {
                (a, fa, sa) = (mid, f, (b, r));
                if side == -1 {
                    fc *= 0.5;
                }
                side = -1;
            } else {
                (c, fc, sc) = (mid, f, (b, r));
                if side == 1 {
                    fa *= 0.5;
                }
                side = 1;
            }
        }
        if (c - a).abs() >= 1e-12 && fc != 0.0 {
            return Err(ModelError::NotConverged {
                solver: "moment balance",
                iterations: 100,
            });
        }
        let (theta, (b, r)) = if fa.abs() <= fc.abs() {
            (a, sa)
        } else {
            (c, sc)
        };
        let moved = (theta - prev.theta_rad).abs();
        Ok(MechanicsState {
            theta_rad: theta,
            wire_b: b,
            wire_r: r,
            last_step_rad: moved,
            balance_slope: prev.balance_slope,
            balance_offset_pa: prev.balance_offset_pa,
        })
    }
}
