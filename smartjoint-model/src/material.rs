//! Full-model material parameters the thesis does not give (defaults from the
//! Liang-Rogers and Brinson literature), on top of the core's [`WireParams`].

use crate::error::{check, ModelError};
use serde::{Deserialize, Serialize};
use smartjoint_core::WireParams;

/// The transformation kinetics (thesis §2.2.1 compares both).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum Kinetics {
    /// Liang-Rogers cosine kinetics (thesis Eq. 2); the default.
    Cosine,
    /// Tanaka's exponential kinetics (thesis Eq. 1), with the constants set
    /// so that 99 % of each transformation is done at its finish temperature.
    Tanaka,
}

/// Latent heat of transformation of Flexinol NiTi, J/kg (Dynalloy, *Technical
/// Characteristics of Flexinol*, F1140: 5.78 cal/g).
pub const FLEXINOL_LATENT_HEAT_J_KG: f64 = 24.2e3;

/// Liang-Rogers / Brinson constants of one nitinol wire. SI units, °C.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Transformation kinetics.
    pub kinetics: Kinetics,
    /// Young's modulus of austenite E_A, Pa.
    pub young_austenite_pa: f64,
    /// Young's modulus of martensite E_M, Pa.
    pub young_martensite_pa: f64,
    /// Martensite start temperature M_s, °C.
    pub martensite_start_c: f64,
    /// Martensite finish temperature M_f, °C.
    pub martensite_finish_c: f64,
    /// Stress influence on the forward transformation C_M, Pa/°C.
    pub stress_influence_m_pa_c: f64,
    /// Stress at which twinned martensite starts to reorient (Brinson σ_s^cr), Pa.
    pub reorientation_start_pa: f64,
    /// Stress at which reorientation is complete (Brinson σ_f^cr), Pa.
    pub reorientation_finish_pa: f64,
    /// Resistance in martensite, Ω (equal to the austenite value: constant R).
    pub resistance_martensite_ohm: f64,
    /// Resistance in austenite, Ω.
    pub resistance_austenite_ohm: f64,
    /// Latent heat of the transformation ΔH, J/kg: absorbed by M→A, released
    /// by A→M (Dynalloy, *Technical Characteristics of Flexinol*: 5.78 cal/g
    /// = 24.2 J/g). ΔH/c_p ≈ 29 °C for NiTi: across A_s–A_f about as much
    /// heat as the sensible heat. 0 leaves it out (classic Liang-Rogers).
    pub latent_heat_j_kg: f64,
}

impl Material {
    /// Literature defaults: E_A = 67 GPa, E_M = 26.3 GPa, M_s = 30 °C, M_f = 20 °C,
    /// C_M = 8 MPa/°C, Brinson's reorientation band 100–170 MPa; resistance
    /// 0.8 Ω (M) to 1.0 Ω (A): the Flexinol resistivity ratio 80:100 around the
    /// thesis' 0.9 Ω average (thesis Fig. 4); latent heat 24.2 J/g (Flexinol).
    pub fn spec_default() -> Self {
        Self {
            kinetics: Kinetics::Cosine,
            young_austenite_pa: 67e9,
            young_martensite_pa: 26.3e9,
            martensite_start_c: 30.0,
            martensite_finish_c: 20.0,
            stress_influence_m_pa_c: 8e6,
            reorientation_start_pa: 100e6,
            reorientation_finish_pa: 170e6,
            resistance_martensite_ohm: 0.8,
            resistance_austenite_ohm: 1.0,
            latent_heat_j_kg: FLEXINOL_LATENT_HEAT_J_KG,
        }
    }

    /// Checks every field, and the order of the transformation temperatures
    /// against the wire's A_s.
    pub fn validate(&self, wire: &WireParams<f64>) -> Result<(), ModelError> {
        check(self.young_austenite_pa, "young_austenite_pa", true)?;
        check(self.young_martensite_pa, "young_martensite_pa", true)?;
        check(self.martensite_start_c, "martensite_start_c", false)?;
        check(self.martensite_finish_c, "martensite_finish_c", false)?;
        if self.martensite_finish_c >= self.martensite_start_c {
            return Err(ModelError::Parameter {
                field: "martensite_finish_c",
                reason: "must be below martensite_start_c",
            });
        }
        if self.martensite_start_c > wire.austenite_start_c {
            return Err(ModelError::Parameter {
                field: "martensite_start_c",
                reason: "must not exceed austenite_start_c",
            });
        }
        check(
            self.stress_influence_m_pa_c,
            "stress_influence_m_pa_c",
            true,
        )?;
        check(self.reorientation_start_pa, "reorientation_start_pa", true)?;
        check(
            self.reorientation_finish_pa,
            "reorientation_finish_pa",
            true,
        )?;
        if self.reorientation_finish_pa <= self.reorientation_start_pa {
            return Err(ModelError::Parameter {
                field: "reorientation_finish_pa",
                reason: "must exceed reorientation_start_pa",
            });
        }
        check(
            self.resistance_martensite_ohm,
            "resistance_martensite_ohm",
            true,
        )?;
        check(
            self.resistance_austenite_ohm,
            "resistance_austenite_ohm",
            true,
        )?;
        check(self.latent_heat_j_kg, "latent_heat_j_kg", false)?;
        // NiTi and Cu-based alloys: 5–30 J/g; 1 MJ/kg is no SMA.
        if !(0.0..=1e6).contains(&self.latent_heat_j_kg) {
            return Err(ModelError::Parameter {
                field: "latent_heat_j_kg",
                reason: "must be 0 to 1e6 J/kg",
            });
        }
        Ok(())
    }
}
