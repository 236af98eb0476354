//! Joule-heating temperature estimator of one wire (thesis Eq. 3, §4.6).
//!
//! m c_p dT/dt = I² R − h A_c (T − T_a), discretized exactly with the current
//! held over the sample:
//! T⁺ = T_a + (T − T_a) e^{−τ/τ_th} + (I² R / (h A_c)) (1 − e^{−τ/τ_th}),
//! τ_th = m c_p / (h A_c).

use crate::error::{check, ConfigError};
use crate::wire::WireParams;
use nalgebra::RealField;

/// Precomputed constants of the exact one-sample thermal update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThermalModel<T> {
    /// Ambient temperature T_a, °C.
    pub ambient_c: T,
    /// e^{−τ/τ_th} (dimensionless).
    pub decay: T,
    /// τ/τ_th = −ln(decay): the e-folds of one sample (precomputed for the
    /// preview's cooling and heating times).
    pub e_folds_per_sample: T,
    /// Temperature rise per A² held for one sample: R/(h A_c) (1 − e^{−τ/τ_th}), °C/A².
    pub rise_c_per_a2: T,
    /// The resistance R the rise per A² is computed with, Ω.
    pub resistance_ohm: T,
}

impl<T: RealField + Copy> ThermalModel<T> {
    /// Validates the wire and the period (1e-5 to 10 s) and derives the
    /// constants; the rise per A² must be a finite, normal number and the
    /// decay lie in (0, 1) (not rounded to 1 by a period negligible against τ_th).
    pub fn try_new(wire: &WireParams<T>, sample_period_s: T) -> Result<Self, ConfigError> {
        wire.validate()?;
        Self::from_valid_wire(wire, sample_period_s)
    }

    /// [`Self::try_new`] for a wire already validated (period and derived checks only).
    pub(crate) fn from_valid_wire(
        wire: &WireParams<T>,
        sample_period_s: T,
    ) -> Result<Self, ConfigError> {
        check::within(
            sample_period_s,
            crate::c(1e-5),
            crate::c(10.0),
            false,
            "sample_period_s",
            "1e-5 to 10 s",
        )?;
        let model = Self::new(wire, sample_period_s);
        let wire_fields = "the [wire] fields";
        check::normal(
            model.rise_c_per_a2,
            "thermal rise per A², °C/A²",
            wire_fields,
        )?;
        let decay = check::normal(model.decay, "thermal decay e^(−τ/τ_th)", wire_fields)?;
        if decay >= T::one() {
            return Err(ConfigError::Derived {
                quantity: "thermal decay e^(−τ/τ_th)",
                from: "sample_period_s and the [wire] fields: τ is negligible against τ_th",
            });
        }
        Ok(model)
    }

    /// Constants for a wire and period already validated.
    pub(crate) fn new(wire: &WireParams<T>, sample_period_s: T) -> Self {
        let decay = (-sample_period_s / wire.thermal_time_constant_s()).exp();
        Self {
            ambient_c: wire.ambient_c,
            decay,
            e_folds_per_sample: sample_period_s / wire.thermal_time_constant_s(),
            rise_c_per_a2: wire.resistance_ohm / (wire.convection_w_m2_c * wire.surface_area_m2)
                * (T::one() - decay),
            resistance_ohm: wire.resistance_ohm,
        }
    }

    /// The same model for a wire of resistance `resistance_ohm` (Ω, > 0 and
    /// finite; anything else leaves the model as it is).
    pub fn with_resistance(self, resistance_ohm: T) -> Self {
        if !(resistance_ohm.is_finite() && resistance_ohm > T::zero()) {
            return self;
        }
        Self {
            rise_c_per_a2: self.rise_c_per_a2 * (resistance_ohm / self.resistance_ohm),
            resistance_ohm,
            ..self
        }
    }

    /// Temperature after one sample with `power_w` of electrical power
    /// (W, held over the sample) from `temp_c`, °C.
    pub fn next_with_power_c(&self, temp_c: T, power_w: T) -> T {
        self.ambient_c
            + (temp_c - self.ambient_c) * self.decay
            + power_w * (self.rise_c_per_a2 / self.resistance_ohm)
    }

    /// Temperature after one sample at `current_a` from `temp_c`, °C.
    pub fn next_c(&self, temp_c: T, current_a: T) -> T {
        self.ambient_c
            + (temp_c - self.ambient_c) * self.decay
            + current_a * current_a * self.rise_c_per_a2
    }

    /// The largest I² (A²) that keeps the next temperature at or below
    /// `max_c`; zero when even no current overshoots it. A margin of
    /// 1 ppm of |max_c| + 1 °C keeps rounding from crossing the cap.
    pub fn max_current_sq_a2(&self, temp_c: T, max_c: T) -> T {
        let margin = (max_c.abs() + T::one()) * crate::c(1e-6);
        let free = self.ambient_c + (temp_c - self.ambient_c) * self.decay;
        ((max_c - margin - free) / self.rise_c_per_a2).max(T::zero())
    }
}
