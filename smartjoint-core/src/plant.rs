//! The controller's simplified, linearized model of one SMA wire (thesis §2.3.2, §3.2).
//!
//! θ(T) = k (1 − cos(a_A (T − A_s))) on [A_s, A_f] (Eq. 11), k = l_c ε_L ζ_o / d,
//! a_A = π / (A_f − A_s). Linearized at T_o = (A_s + A_f)/2 as θ ≈ K T + H
//! (Eq. 12) and combined with dT/dt = I² R / (m c_p) (Eq. 7, no convection)
//! into dθ/dt = B u + d with B = K R / (m c_p) and u = I² (Eq. 15).

use crate::error::{check, ConfigError};
use crate::wire::WireParams;
use nalgebra::RealField;

/// Which slope K the linearization uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
#[non_exhaustive]
pub enum GainForm {
    /// The derivative dθ/dT at T_o: K = k a_A sin(a_A (T_o − A_s)).
    Exact,
    /// Thesis Eq. 12 as printed: K = k sin(a_A (T_o − A_s)), which drops the
    /// factor a_A (≈ 0.105 for Table 1, so K is ≈ 9.5× too large). Kept to
    /// show that the disturbance observer tolerates that gain error.
    ThesisEq12,
}

/// The first-order plant dθ/dt = B u + d seen by the controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearizedPlant<T> {
    /// Stroke constant k = l_c ε_L ζ_o / d, rad.
    pub stroke_rad: T,
    /// a_A = π / (A_f − A_s), 1/°C.
    pub a_a_per_c: T,
    /// Linearization temperature T_o = (A_s + A_f)/2, °C.
    pub linearization_temp_c: T,
    /// Slope K of θ ≈ K T + H, rad/°C.
    pub slope_rad_per_c: T,
    /// Offset H of θ ≈ K T + H, rad.
    pub offset_rad: T,
    /// Input gain B = K R / (m c_p), rad/(s·A²).
    pub input_gain_rad_s_a2: T,
}

impl<T: RealField + Copy> LinearizedPlant<T> {
    /// Validates the wire and linearizes it at T_o with the chosen gain form;
    /// the input gain B must come out a finite, normal number.
    pub fn try_new(wire: &WireParams<T>, form: GainForm) -> Result<Self, ConfigError> {
        wire.validate()?;
        Self::from_valid_wire(wire, form)
    }

    /// [`Self::try_new`] for a wire already validated (the derived check only).
    pub(crate) fn from_valid_wire(
        wire: &WireParams<T>,
        form: GainForm,
    ) -> Result<Self, ConfigError> {
        let plant = Self::new(wire, form);
        check::normal(
            plant.input_gain_rad_s_a2,
            "input gain B, rad/(s·A²)",
            "the [wire] fields",
        )?;
        Ok(plant)
    }

    /// The same plant with the latent heat of the transformation (J/kg, ≥ 0)
    /// in the heat capacity of the input gain: across the band the wire
    /// absorbs ΔH dξ/dT per °C besides its sensible heat, so at T_o
    /// B = K R / (m (c_p + ΔH dξ/dT)), with ξ(T) = (1 − cos a_A (T − A_s))/2
    /// the phase fraction of Eq. 11 (dξ/dT = a_A/2 at T_o). 0 is the thesis'
    /// model. The offset and slope of θ(T) are unchanged.
    pub fn with_latent_heat(self, wire: &WireParams<T>, latent_heat_j_kg: T) -> Self {
        let two = T::one() + T::one();
        let phase = self.a_a_per_c * (self.linearization_temp_c - wire.austenite_start_c);
        let dxi_dt = self.a_a_per_c / two * phase.sin();
        let sensible = wire.specific_heat_j_kg_c;
        Self {
            input_gain_rad_s_a2: self.input_gain_rad_s_a2 * sensible
                / (sensible + latent_heat_j_kg * dxi_dt),
            ..self
        }
    }

    /// Linearizes a wire already validated (finite, A_s < A_f).
    pub(crate) fn new(wire: &WireParams<T>, form: GainForm) -> Self {
        let two = T::one() + T::one();
        let (stroke, a_a) = stroke_and_rate(wire);
        let t_o = (wire.austenite_start_c + wire.austenite_finish_c) / two;
        let phase = a_a * (t_o - wire.austenite_start_c);
        let slope = match form {
            GainForm::Exact => stroke * a_a * phase.sin(),
            GainForm::ThesisEq12 => stroke * phase.sin(),
        };
        // H = k − T_o K − k cos(a_A (T_o − A_s)) for both forms (Eq. 12).
        let offset = stroke - t_o * slope - stroke * phase.cos();
        Self {
            stroke_rad: stroke,
            a_a_per_c: a_a,
            linearization_temp_c: t_o,
            slope_rad_per_c: slope,
            offset_rad: offset,
            input_gain_rad_s_a2: slope * wire.resistance_ohm
                / (wire.mass_kg * wire.specific_heat_j_kg_c),
        }
    }
}

/// The simplified nonlinear angle of Eq. 11, rad, with T clamped to [A_s, A_f].
pub fn simplified_angle_rad<T: RealField + Copy>(wire: &WireParams<T>, temp_c: T) -> T {
    let t = temp_c
        .max(wire.austenite_start_c)
        .min(wire.austenite_finish_c);
    let (stroke, a_a) = stroke_and_rate(wire);
    stroke * (T::one() - (a_a * (t - wire.austenite_start_c)).cos())
}

/// (k, a_A) of Eq. 11: stroke constant in rad and cosine rate in 1/°C.
fn stroke_and_rate<T: RealField + Copy>(wire: &WireParams<T>) -> (T, T) {
    let stroke =
        wire.curved_length_m * wire.max_recoverable_strain * wire.initial_martensite_fraction
            / wire.diameter_m;
    let a_a = T::pi() / (wire.austenite_finish_c - wire.austenite_start_c);
    (stroke, a_a)
}
