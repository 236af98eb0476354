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
use crate::wire::{Wire, WireState};
use serde::{Deserialize, Serialize};

/// Mechanical parameters of the joint (the ones the thesis does not give are
/// calibrated: see the crate docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointParams {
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
    /// `false` for the single-wire rig of thesis §3.5 (SMA_B alone).
    pub resetting_wire: bool,
}

impl JointParams {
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
        Ok(())
    }
}

/// Search range of the balance, rad: a joint bent past these is broken.
pub const ANGLE_RANGE_RAD: (f64, f64) = (-1.5, 3.0);

/// Both wires and the angle after a balance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointState {
    /// Joint angle θ, rad.
    pub theta_rad: f64,
    /// SMA_B.
    pub wire_b: WireState,
    /// SMA_R (unused when the rig has no resetting wire).
    pub wire_r: WireState,
    /// |Δθ| of the last balance, rad (warm start of the next one).
    pub last_step_rad: f64,
}

/// The joint mechanics: one wire model for both wires, and the joint's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Joint {
    /// The wire model (both wires share the material, thesis §2.4.1).
    pub wire: Wire,
    /// Mechanics.
    pub params: JointParams,
    strain_per_rad: f64,
    section_modulus_m3: f64,
}

impl Joint {
    /// Validates the parameters.
    pub fn new(wire: Wire, params: JointParams) -> Result<Self, ModelError> {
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
    pub fn rest_state(&self) -> JointState {
        JointState {
            theta_rad: 0.0,
            wire_b: self
                .wire
                .cold_state(self.params.trained_bend_rad * self.strain_per_rad),
            wire_r: self.wire.cold_state(0.0),
            last_step_rad: 0.0,
        }
    }

    /// Net moment at θ given both wires' temperatures, from the committed state.
    fn net_moment(
        &self,
        prev: &JointState,
        theta: f64,
        temp_b: f64,
        temp_r: f64,
    ) -> Result<(f64, WireState, WireState), ModelError> {
        let k = self.strain_per_rad;
        let b = self.wire.solve(
            &prev.wire_b,
            (self.params.trained_bend_rad - theta) * k,
            temp_b,
        )?;
        let r = if self.params.resetting_wire {
            self.wire.solve(&prev.wire_r, theta * k, temp_r)?
        } else {
            WireState {
                temp_c: temp_r,
                ..prev.wire_r
            }
        };
        let moment = self.section_modulus_m3 * (b.stress_pa - r.stress_pa)
            - self.params.backbone_stiffness_nm_rad * theta
            - self.params.external_moment_nm;
        Ok((moment, b, r))
    }

    /// Solves the moment balance for the wires at `temp_b`, `temp_r` (°C).
    /// Bounded bracketing solver warm-started at the previous angle; a hard
    /// stop clamps the angle when the net moment pushes past it.
    pub fn balance(
        &self,
        prev: &JointState,
        temp_b: f64,
        temp_r: f64,
    ) -> Result<JointState, ModelError> {
        let (min, max) = ANGLE_RANGE_RAD;
        let upper = self.params.hard_stop_rad.map_or(max, |s| s.min(max));
        let eval = |theta: f64| self.net_moment(prev, theta, temp_b, temp_r);
        let start = prev.theta_rad.clamp(min, upper);
        let (f0, b0, r0) = eval(start)?;
        if f0 == 0.0 {
            return Ok(JointState {
                theta_rad: start,
                wire_b: b0,
                wire_r: r0,
                last_step_rad: 0.0,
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
                (a - step).max(min)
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
                    return Ok(JointState {
                        theta_rad: upper,
                        wire_b: b,
                        wire_r: r,
                        last_step_rad: moved,
                    });
                }
                return Err(ModelError::NoEquilibrium {
                    min_rad: min,
                    max_rad: max,
                    low_nm: f0,
                    high_nm: f,
                });
            }
            if next == min && f0 < 0.0 {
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
            if (c - a).abs() < 1e-9 || fc == 0.0 {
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
        if (c - a).abs() >= 1e-9 && fc != 0.0 {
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
        Ok(JointState {
            theta_rad: theta,
            wire_b: b,
            wire_r: r,
            last_step_rad: moved,
        })
    }
}
