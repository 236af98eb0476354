//! Physical parameters of one SMA wire (thesis Table 1, SI units): the
//! controller's model of its plant. [`WireParams::validate`] rejects bad
//! values with the field's name; derived constants live in
//! [`crate::JointConfig`], built once.

use crate::c;
use crate::error::{check, ConfigError};
use nalgebra::RealField;

/// Physical properties of one nitinol wire, SI units (temperatures in °C).
///
/// The controller's model uses these for the linearized plant ([`crate::plant`])
/// and for the Joule-heating temperature estimator ([`crate::thermal`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct WireParams<T> {
    /// Density ρ, kg/m³.
    pub density_kg_m3: T,
    /// Specific heat c_p, J/(kg·°C).
    pub specific_heat_j_kg_c: T,
    /// Wire diameter d, m.
    pub diameter_m: T,
    /// Total wire length L, m.
    pub length_m: T,
    /// Length of the curved (bending) part l_c, m.
    pub curved_length_m: T,
    /// Mass m, kg.
    pub mass_kg: T,
    /// Convective surface area A_c, m².
    pub surface_area_m2: T,
    /// Convection coefficient h, W/(m²·°C).
    pub convection_w_m2_c: T,
    /// Electrical resistance R, Ω (average over the transformation).
    pub resistance_ohm: T,
    /// Ambient temperature T_a, °C.
    pub ambient_c: T,
    /// Austenite start temperature A_s, °C.
    pub austenite_start_c: T,
    /// Austenite finish temperature A_f, °C.
    pub austenite_finish_c: T,
    /// Maximum recoverable strain ε_L (dimensionless).
    pub max_recoverable_strain: T,
    /// Initial martensite fraction ζ_o, in (0, 1].
    pub initial_martensite_fraction: T,
    /// Stress influence coefficient C_A, Pa/°C (the inverse of the thesis'
    /// 0.15 °C/MPa slope of A_f versus stress). Validated and kept for the
    /// plant models that load the wire (the simulated rig's kinetics); the
    /// controller's own model has no stress, so nothing in the law uses it.
    pub stress_influence_pa_c: T,
}

impl<T: RealField + Copy> WireParams<T> {
    /// Thesis Table 1 (bending wire SMA_B), with three misprints resolved:
    /// A_c from the geometry (π d L = 4.02e-5 m², not the printed 4e-3 m²),
    /// c_p = 0.2 cal/(g·°C) = 837.2 J/(kg·°C), C_A = 1/0.15 °C/MPa = 6.7 MPa/°C,
    /// A_s = 35 °C, A_f = 65 °C.
    pub fn thesis_table1() -> Self {
        let d = 0.64e-3;
        let l = 20e-3;
        Self {
            density_kg_m3: c(6500.0),
            specific_heat_j_kg_c: c(837.2),
            diameter_m: c(d),
            length_m: c(l),
            curved_length_m: c(10e-3),
            mass_kg: c(4.186e-5),
            surface_area_m2: c(core::f64::consts::PI * d * l),
            convection_w_m2_c: c(250.0),
            resistance_ohm: c(0.9),
            ambient_c: c(20.0),
            austenite_start_c: c(35.0),
            austenite_finish_c: c(65.0),
            max_recoverable_strain: c(0.0768),
            initial_martensite_fraction: c(1.0),
            stress_influence_pa_c: c(6.7e6),
        }
    }

    /// Table 1 with the DSC finish temperature of thesis §2.4.1: A_f = 45 °C.
    pub fn thesis_dsc_af45() -> Self {
        Self {
            austenite_finish_c: c(45.0),
            ..Self::thesis_table1()
        }
    }

    /// Thermal time constant m c_p / (h A_c), s (≈ 3.5 s for Table 1).
    pub fn thermal_time_constant_s(&self) -> T {
        self.mass_kg * self.specific_heat_j_kg_c / (self.convection_w_m2_c * self.surface_area_m2)
    }

    /// Checks every field; the error names the first bad one. Besides sign
    /// and order, each physical quantity must lie in a generous physical range
    /// (stated in the error), so that every derived constant stays a finite,
    /// normal number in f32 as in f64.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let range = |v: T, lo: f64, hi: f64, field, expected| {
            check::positive(v, field)?;
            check::within(v, c(lo), c(hi), false, field, expected)
        };
        range(
            self.density_kg_m3,
            100.0,
            1e5,
            "density_kg_m3",
            "100 to 1e5 kg/m³",
        )?;
        range(
            self.specific_heat_j_kg_c,
            1.0,
            1e5,
            "specific_heat_j_kg_c",
            "1 to 1e5 J/(kg·°C)",
        )?;
        range(self.diameter_m, 1e-6, 0.1, "diameter_m", "1e-6 to 0.1 m")?;
        range(self.length_m, 1e-4, 10.0, "length_m", "1e-4 to 10 m")?;
        range(
            self.curved_length_m,
            1e-5,
            10.0,
            "curved_length_m",
            "1e-5 to 10 m",
        )?;
        if self.curved_length_m > self.length_m {
            return Err(ConfigError::OutOfRange {
                field: "curved_length_m",
                expected: "at most length_m",
            });
        }
        range(self.mass_kg, 1e-12, 10.0, "mass_kg", "1e-12 to 10 kg")?;
        range(
            self.surface_area_m2,
            1e-12,
            10.0,
            "surface_area_m2",
            "1e-12 to 10 m²",
        )?;
        range(
            self.convection_w_m2_c,
            1e-3,
            1e6,
            "convection_w_m2_c",
            "1e-3 to 1e6 W/(m²·°C)",
        )?;
        range(
            self.resistance_ohm,
            1e-4,
            1e6,
            "resistance_ohm",
            "1e-4 to 1e6 Ω",
        )?;
        check::within(
            self.ambient_c,
            c(-100.0),
            c(200.0),
            false,
            "ambient_c",
            "-100..=200 °C",
        )?;
        check::order(
            self.austenite_start_c,
            self.austenite_finish_c,
            "austenite_start_c",
            "austenite_finish_c",
        )?;
        check::within(
            self.max_recoverable_strain,
            T::zero(),
            c(0.2),
            true,
            "max_recoverable_strain",
            "0 < ε_L < 0.2",
        )?;
        let zeta = check::finite(
            self.initial_martensite_fraction,
            "initial_martensite_fraction",
        )?;
        if !(zeta > T::zero() && zeta <= T::one()) {
            return Err(ConfigError::OutOfRange {
                field: "initial_martensite_fraction",
                expected: "0 < ζ_o <= 1",
            });
        }
        range(
            self.stress_influence_pa_c,
            1e3,
            1e9,
            "stress_influence_pa_c",
            "1e3 to 1e9 Pa/°C",
        )?;
        range(
            self.austenite_finish_c - self.austenite_start_c,
            0.1,
            500.0,
            "austenite_finish_c",
            "0.1 to 500 °C above austenite_start_c",
        )?;
        Ok(())
    }
}
