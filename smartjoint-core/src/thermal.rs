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

    /// The same model for a wire cooled `factor` times as well (h × factor,
    /// positive and finite; anything else, and 1, leave the model as it is):
    /// τ_th shrinks by the factor and so does the rise per A² at equilibrium.
    pub fn with_convection_factor(self, factor: T) -> Self {
        if !(factor.is_finite() && factor > T::zero()) || factor == T::one() {
            return self;
        }
        let e_folds_per_sample = self.e_folds_per_sample * factor;
        let decay = (-e_folds_per_sample).exp();
        Self {
            decay,
            e_folds_per_sample,
            rise_c_per_a2: self.rise_c_per_a2 / (T::one() - self.decay) / factor
                * (T::one() - decay),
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

/// How far the real wire's thermal parameters may lie from the model's:
/// the T_max cap then acts on an upper bound of the temperature instead of
/// the nominal estimate ([`ThermalBound`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct ThermalUncertainty<T> {
    /// Relative uncertainty u of the convection coefficient h and the
    /// specific heat c_p: each within (1 ± u) × nominal, 0 ≤ u < 1.
    pub relative: T,
    /// How much warmer than the model's T_a the ambient may be, °C (≥ 0).
    pub ambient_margin_c: T,
}

impl<T: RealField + Copy> ThermalUncertainty<T> {
    /// Checks both fields; the error names the bad one.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check::finite(self.relative, "thermal_uncertainty.relative")?;
        if !(self.relative >= T::zero() && self.relative < T::one()) {
            return Err(ConfigError::OutOfRange {
                field: "thermal_uncertainty.relative",
                expected: "0 <= u < 1",
            });
        }
        check::within(
            self.ambient_margin_c,
            T::zero(),
            crate::c(100.0),
            false,
            "thermal_uncertainty.ambient_margin_c",
            "0 to 100 °C",
        )?;
        Ok(())
    }
}

/// An upper bound of the temperature of every wire whose h and c_p lie
/// within [`ThermalUncertainty`] of the model (and whose ambient is at most
/// the margin warmer), for the same electrical power.
///
/// m c_p dT/dt = P − h A_c (T − T_a) is largest at the lowest h and the
/// highest T_a, and at the lowest c_p while it heats (right side > 0), the
/// highest while it cools. Integrating that worst case (the comparison
/// principle) gives T_hi ≥ T for every such wire started no warmer (the
/// bound never falls below the warmest ambient, where the numerator's sign
/// in h would flip). Left out: the latent heat (absorbed on heating it only
/// cools the wire; released on cooling, far below the cap, it warms it) and
/// heat from the neighbouring wire.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThermalBound<T> {
    /// Lowest h, lowest c_p, warmest ambient: the worst case while heating.
    pub heating: ThermalModel<T>,
    /// Lowest h, highest c_p, warmest ambient: the worst case while cooling.
    pub cooling: ThermalModel<T>,
}

impl<T: RealField + Copy> ThermalBound<T> {
    /// The bound for `wire` (validated) and the sample period; the derived
    /// constants are checked as in [`ThermalModel::try_new`].
    pub fn try_new(
        wire: &WireParams<T>,
        sample_period_s: T,
        uncertainty: &ThermalUncertainty<T>,
    ) -> Result<Self, ConfigError> {
        wire.validate()?;
        uncertainty.validate()?;
        let worst = |cp_factor: T| WireParams {
            convection_w_m2_c: wire.convection_w_m2_c * (T::one() - uncertainty.relative),
            specific_heat_j_kg_c: wire.specific_heat_j_kg_c * cp_factor,
            ambient_c: wire.ambient_c + uncertainty.ambient_margin_c,
            ..*wire
        };
        Ok(Self {
            heating: ThermalModel::from_valid_wire(
                &worst(T::one() - uncertainty.relative),
                sample_period_s,
            )?,
            cooling: ThermalModel::from_valid_wire(
                &worst(T::one() + uncertainty.relative),
                sample_period_s,
            )?,
        })
    }

    /// Both models at the wire's measured resistance (Ω; see
    /// [`ThermalModel::with_resistance`]).
    pub fn with_resistance(self, resistance_ohm: T) -> Self {
        Self {
            heating: self.heating.with_resistance(resistance_ohm),
            cooling: self.cooling.with_resistance(resistance_ohm),
        }
    }

    /// The bound after one sample with `power_w` (W) from `bound_c`, °C:
    /// the heating case while the power would lift the wire above it, else
    /// the cooling case (the side does not change within the sample).
    pub fn next_with_power_c(&self, bound_c: T, power_w: T) -> T {
        let h = &self.heating;
        let equilibrium_c =
            h.ambient_c + power_w * (h.rise_c_per_a2 / h.resistance_ohm) / (T::one() - h.decay);
        if bound_c <= equilibrium_c {
            h.next_with_power_c(bound_c, power_w)
        } else {
            self.cooling.next_with_power_c(bound_c, power_w)
        }
    }

    /// [`Self::next_with_power_c`] at `current_a` through the model's resistance.
    pub fn next_c(&self, bound_c: T, current_a: T) -> T {
        self.next_with_power_c(bound_c, current_a * current_a * self.heating.resistance_ohm)
    }

    /// The largest I² (A²) that keeps the next bound at or below `max_c`.
    pub fn max_current_sq_a2(&self, bound_c: T, max_c: T) -> T {
        self.heating
            .max_current_sq_a2(bound_c, max_c)
            .min(self.cooling.max_current_sq_a2(bound_c, max_c))
    }
}
