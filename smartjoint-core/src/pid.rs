//! A PID with model feed-forward: the baseline the DISMC is compared with,
//! on the same arbiter, estimator and faults: the baseline the thesis
//! experiments compare the DISMC with.
//!
//! u = u_hold(r_{k+1}) + (r_{k+1} − r_k)/Γ + K_p e + K_i Σ e τ + K_d (e_k − e_{k−1})/τ,
//! with u_hold(r) = h A_c (T(r) − T_a)/R the input that holds the angle r on
//! the controller's model (T(r) inverts Eq. 11). Conditional integration
//! against windup: the integral does not grow while a hard limit cuts the request.

use crate::c;
use crate::error::{check, ConfigError};
use crate::plant::LinearizedPlant;
use crate::wire::WireParams;
use nalgebra::RealField;

/// PID gains (signed input u in A², error in rad).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct PidGains<T> {
    /// Proportional gain, A²/rad.
    pub kp_a2_per_rad: T,
    /// Integral gain, A²/(rad·s).
    pub ki_a2_per_rad_s: T,
    /// Derivative gain, A²·s/rad.
    pub kd_a2_s_per_rad: T,
    /// Add the model feed-forward (hold input and reference rate).
    pub feed_forward: bool,
}

impl<T: RealField + Copy> PidGains<T> {
    /// Checks the gains (finite, ≥ 0).
    pub fn validate(&self) -> Result<(), ConfigError> {
        check::non_negative(self.kp_a2_per_rad, "kp_a2_per_rad")?;
        check::non_negative(self.ki_a2_per_rad_s, "ki_a2_per_rad_s")?;
        check::non_negative(self.kd_a2_s_per_rad, "kd_a2_s_per_rad")?;
        Ok(())
    }
}

/// Validated PID constants with the model quantities of the feed-forward.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidConfig<T> {
    gains: PidGains<T>,
    period_s: T,
    gamma_rad_per_a2: T,
    stroke_rad: T,
    a_a_per_c: T,
    austenite_start_c: T,
    ambient_c: T,
    /// h A_c / R, A²/°C.
    hold_a2_per_c: T,
}

impl<T: RealField + Copy> PidConfig<T> {
    /// From validated wire parameters, the linearized plant and the period
    /// (built by [`crate::JointConfig::try_new`], which validates them).
    pub(crate) fn new(
        gains: PidGains<T>,
        wire: &WireParams<T>,
        plant: &LinearizedPlant<T>,
        period_s: T,
    ) -> Self {
        Self {
            gains,
            period_s,
            gamma_rad_per_a2: plant.input_gain_rad_s_a2 * period_s,
            stroke_rad: plant.stroke_rad,
            a_a_per_c: plant.a_a_per_c,
            austenite_start_c: wire.austenite_start_c,
            ambient_c: wire.ambient_c,
            hold_a2_per_c: wire.convection_w_m2_c * wire.surface_area_m2 / wire.resistance_ohm,
        }
    }

    /// The input that holds `angle_rad` on the controller's model, A² (0 at or below 0 rad).
    pub fn hold_input_a2(&self, angle_rad: T) -> T {
        if angle_rad <= T::zero() {
            return T::zero();
        }
        let c = (T::one() - angle_rad / self.stroke_rad)
            .max(-T::one())
            .min(T::one());
        let temp = self.austenite_start_c + c.acos() / self.a_a_per_c;
        ((temp - self.ambient_c) * self.hold_a2_per_c).max(T::zero())
    }
}

/// The PID's own state (integral, last error, last request), stepped
/// against a [`PidConfig`] it does not own.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidState<T> {
    integral: T,
    last_increment: T,
    e_prev: Option<T>,
    requested: T,
}

/// A PID configuration and its state in one value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pid<T> {
    cfg: PidConfig<T>,
    state: PidState<T>,
}

impl<T: RealField + Copy> Default for PidState<T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: RealField + Copy> PidState<T> {
    /// An empty integral.
    pub fn new() -> Self {
        Self {
            integral: T::zero(),
            last_increment: T::zero(),
            e_prev: None,
            requested: T::zero(),
        }
    }

    /// Requested input for the measured angle θ_k and references r_k, r_{k+1}
    /// (all finite: the joint controller checks them) under `cfg`, A².
    pub fn step(&mut self, cfg: &PidConfig<T>, theta_rad: T, r_now: T, r_next: T) -> Option<T> {
        let g = &cfg.gains;
        let e = r_now - theta_rad;
        self.last_increment = e * cfg.period_s;
        self.integral += self.last_increment;
        let derivative = match self.e_prev {
            Some(p) => (e - p) / cfg.period_s,
            None => T::zero(),
        };
        self.e_prev = Some(e);
        let mut u = g.kp_a2_per_rad * e
            + g.ki_a2_per_rad_s * self.integral
            + g.kd_a2_s_per_rad * derivative;
        if g.feed_forward {
            u += cfg.hold_input_a2(r_next) + (r_next - r_now) / cfg.gamma_rad_per_a2;
        }
        if !(u.is_finite() && self.integral.is_finite()) {
            self.integral -= self.last_increment;
            return None;
        }
        self.requested = u;
        Some(u)
    }

    /// What became of the request: conditional integration undoes the last
    /// increment when a hard limit cut it (and the error pushed further into it).
    pub fn applied(&mut self, limited: T) {
        if limited != self.requested && self.last_increment * (self.requested - limited) > T::zero()
        {
            self.integral -= self.last_increment;
        }
    }

    /// A missing sample: the derivative restarts at the next one.
    pub fn hold(&mut self) {
        self.e_prev = None;
    }

    /// The integral Σ e τ, rad·s.
    pub fn integral(&self) -> T {
        self.integral
    }
}

impl<T: RealField + Copy> Pid<T> {
    /// A PID with empty integral.
    pub fn new(cfg: PidConfig<T>) -> Self {
        Self {
            cfg,
            state: PidState::new(),
        }
    }

    /// [`PidState::step`] on this configuration.
    pub fn step(&mut self, theta_rad: T, r_now: T, r_next: T) -> Option<T> {
        self.state.step(&self.cfg, theta_rad, r_now, r_next)
    }

    /// [`PidState::applied`].
    pub fn applied(&mut self, limited: T) {
        self.state.applied(limited);
    }

    /// [`PidState::hold`].
    pub fn hold(&mut self) {
        self.state.hold();
    }

    /// Forgets all history.
    pub fn reset(&mut self) {
        self.state = PidState::new();
    }

    /// The integral Σ e τ, rad·s.
    pub fn integral(&self) -> T {
        self.state.integral()
    }
}

/// How far above the preview's default preheat ((A_s + A_f)/2) the tuned
/// PID with preview pre-heats, °C: `smartjoint tune` found 67.42 °C on the
/// Table 1 wire, whose default is 50 °C.
pub const PID_PREVIEW_PREHEAT_ABOVE_DEFAULT_C: f64 = 17.416942;

impl<T: RealField + Copy> PidGains<T> {
    /// The untuned baseline gains for the thesis preset: K_p Γ = 0.3 per sample on the
    /// nominal model (K_p = 1.9 A²/rad), integral time 2 s, a light
    /// derivative, feed-forward on.
    pub fn baseline() -> Self {
        Self {
            kp_a2_per_rad: c(1.9),
            ki_a2_per_rad_s: c(0.95),
            kd_a2_s_per_rad: c(0.05),
            feed_forward: true,
        }
    }

    /// The gains `smartjoint tune --controller pid-preview` found for the
    /// thesis preset with the preview on (CMA-ES, 200 evaluations, seed 1,
    /// trained on sine-0.04, sine-0.08 and continuous-interlock only; its
    /// preheat is [`PID_PREVIEW_PREHEAT_ABOVE_DEFAULT_C`] above the
    /// default): K_p 134.17 A²/rad, K_i 48.16 A²/(rad·s), K_d 0.0352 A²·s/rad.
    pub fn tuned_with_preview() -> Self {
        Self {
            kp_a2_per_rad: c(134.170356),
            ki_a2_per_rad_s: c(48.161924),
            kd_a2_s_per_rad: c(0.035182),
            feed_forward: true,
        }
    }

    /// The gains `smartjoint tune --controller pid` found without the
    /// preview (the same training set, budget and seed): K_p 942.48 A²/rad,
    /// K_i 11.18 A²/(rad·s), K_d 0.124 A²·s/rad. K_p sits near the search
    /// space's bound and stalls on slow small references it was not trained
    /// on; it is the tuner's answer, shipped as found.
    pub fn tuned_without_preview() -> Self {
        Self {
            kp_a2_per_rad: c(942.480330),
            ki_a2_per_rad_s: c(11.177286),
            kd_a2_s_per_rad: c(0.124090),
            feed_forward: true,
        }
    }
}
