//! Physical parameters of one SMA wire (thesis Table 1) and the controller's tuning.
//!
//! Both structs are plain data; [`WireParams::validate`] and
//! [`ControllerParams::validate`] reject bad values with the field's name.
//! Derived constants live in [`crate::JointConfig`], built once.

use crate::error::{check, ConfigError};
use crate::pid::PidGains;
use crate::plant::GainForm;
use crate::{c, AntiWindup};
use nalgebra::RealField;

/// Physical properties of one nitinol wire, SI units (temperatures in °C).
///
/// The controller's model uses these for the linearized plant (SPEC §3.1)
/// and for the Joule-heating temperature estimator (SPEC §3.6).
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
    /// 0.15 °C/MPa slope of A_f versus stress).
    pub stress_influence_pa_c: T,
}

impl<T: RealField + Copy> WireParams<T> {
    /// Thesis Table 1 (bending wire SMA_B), with the resolutions of SPEC §2:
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

/// Tuning of the joint controller. Every limit has its unit in its name.
///
/// [`ControllerParams::for_wire`] gives the documented defaults; change
/// fields with struct-update syntax and let [`crate::JointConfig::try_new`]
/// validate the result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerParams<T> {
    /// Which law computes the request: the thesis' DISMC (default) or the PID baseline.
    pub law: ControlLaw<T>,
    /// Sampling period τ, s (thesis: 50 ms).
    pub sample_period_s: T,
    /// Integral gain G of the sliding surface, in (0, 2); the error pole is 1 − G.
    ///
    /// With the observer on, the linear loop stays stable only while the true
    /// input gain over the model's lies in about (0.9 G, 1.3): a small G
    /// tolerates a model that over-estimates the gain (the thesis' Eq. 12
    /// form is 0.105 of the truth, so it needs G ≲ 0.1).
    pub integral_gain: T,
    /// Which linearization gain the model uses (SPEC §3.1).
    pub gain_form: GainForm,
    /// Disturbance observer on (thesis Eq. 23) or off (thesis Fig. 10, "without DOB").
    pub dob_enabled: bool,
    /// First-order low-pass on d̂: d̂ ← β d̂ + (1 − β) d̂_raw, β in [0, 1).
    /// 0 (default) is the thesis' observer; larger β trades a slower
    /// disturbance estimate for less amplified sensor noise (d̂ differences two
    /// samples, so noise grows as σ/τ).
    pub dob_filter: T,
    /// What the sliding state does while the applied input differs from the request.
    pub anti_windup: AntiWindup,
    /// Current saturation I_max per wire, A.
    pub max_current_a: T,
    /// Cap on each wire's estimated temperature, °C; `None` disables the cap
    /// (thesis-literal law). Default A_f + 25 °C.
    pub max_temperature_c: Option<T>,
    /// Interlock threshold, °C: a wire is energized only while its
    /// antagonist's estimate is at or below it. `None` disables the interlock.
    pub interlock_threshold_c: Option<T>,
    /// Requests with |u| at or below this are idle (both wires off), A².
    pub deadband_a2: T,
    /// The idle wire is selected only when the request for it exceeds this, A²
    /// (switch hysteresis; at least the deadband).
    pub switch_threshold_a2: T,
    /// Stall detection on (the thesis has none; thesis §4.5 motivates it).
    pub stall_detection: bool,
    /// A wire held at a hard limit (I_max² or T_max) with the angle not moving
    /// for this long is a stall fault, s.
    pub stall_time_s: T,
    /// "Not moving" means the angle stays within this band, rad.
    pub stall_angle_rad: T,
    /// More consecutive missing samples than this is a sensor-timeout fault.
    pub max_missing_samples: u32,
    /// A measurement with |θ| above this is out of range (a fault), rad.
    pub angle_limit_rad: T,
}

impl<T: RealField + Copy> ControllerParams<T> {
    /// Defaults for a wire: τ = 50 ms, G = 0.1, exact gain, DOB on, no
    /// filter, back-calculation anti-windup, T_max = A_f + 25 °C, I_max = 1.25×
    /// the current that holds T_max against convection (thesis §4.4.1: the
    /// current that finishes the transformation, with headroom to get there;
    /// 1.10 A for Table 1), interlock at 26 °C, deadband 0.005 A², switch
    /// threshold 0.3 A² (above the request noise of one 0.6° encoder step,
    /// 0.0105 rad / Γ ≈ 0.07 A²), stall after 4 s within 0.02 rad, fault after
    /// 5 missing samples, |θ| ≤ π rad.
    pub fn for_wire(wire: &WireParams<T>) -> Self {
        let t_max = wire.austenite_finish_c + c(25.0);
        let hold_t_max_a2 =
            wire.convection_w_m2_c * wire.surface_area_m2 * (t_max - wire.ambient_c)
                / wire.resistance_ohm;
        Self {
            law: ControlLaw::Dismc,
            sample_period_s: c(0.05),
            integral_gain: c(0.1),
            gain_form: GainForm::Exact,
            dob_enabled: true,
            dob_filter: T::zero(),
            anti_windup: AntiWindup::BackCalculation,
            max_current_a: hold_t_max_a2.sqrt() * c(1.25),
            max_temperature_c: Some(t_max),
            interlock_threshold_c: Some(c(26.0)),
            deadband_a2: c(0.005),
            switch_threshold_a2: c(0.3),
            stall_detection: true,
            stall_time_s: c(4.0),
            stall_angle_rad: c(0.02),
            max_missing_samples: 5,
            angle_limit_rad: T::pi(),
        }
    }

    /// The thesis' law exactly: fixed saturation, no anti-windup, no T_max
    /// cap, no deadband or switch hysteresis, no stall detection (interlock
    /// left as given; the sensor faults stay, they only ever switch off).
    pub fn thesis_literal(self) -> Self {
        Self {
            anti_windup: AntiWindup::None,
            max_temperature_c: None,
            deadband_a2: T::zero(),
            switch_threshold_a2: T::zero(),
            stall_detection: false,
            ..self
        }
    }

    /// The PID baseline with feed-forward on the same arbiter and limits.
    pub fn pid(self, gains: PidGains<T>) -> Self {
        Self {
            law: ControlLaw::Pid(gains),
            ..self
        }
    }

    /// Checks every field against `wire`; the error names the first bad one.
    pub fn validate(&self, wire: &WireParams<T>) -> Result<(), ConfigError> {
        // First: the other time fields are judged in samples of τ.
        check::within(
            self.sample_period_s,
            c(1e-5),
            c(10.0),
            false,
            "sample_period_s",
            "1e-5 to 10 s",
        )?;
        if let ControlLaw::Pid(gains) = &self.law {
            gains.validate()?;
        }
        check::within(
            self.integral_gain,
            T::zero(),
            c(2.0),
            true,
            "integral_gain",
            "0 < G < 2",
        )?;
        check::finite(self.dob_filter, "dob_filter")?;
        if !(self.dob_filter >= T::zero() && self.dob_filter < T::one()) {
            return Err(ConfigError::OutOfRange {
                field: "dob_filter",
                expected: "0 <= β < 1",
            });
        }
        crate::ArbiterLimits {
            max_current_a: self.max_current_a,
            deadband_a2: self.deadband_a2,
            switch_threshold_a2: self.switch_threshold_a2,
            interlock_threshold_c: self.interlock_threshold_c,
            max_temperature_c: self.max_temperature_c,
        }
        .validate()?;
        if let Some(t_max) = self.max_temperature_c {
            check::order(wire.ambient_c, t_max, "ambient_c", "max_temperature_c")?;
        }
        if let Some(threshold) = self.interlock_threshold_c {
            // At or below ambient a cooled wire would never release its antagonist.
            check::order(
                wire.ambient_c,
                threshold,
                "ambient_c",
                "interlock_threshold_c",
            )?;
        }
        check::positive(self.stall_time_s, "stall_time_s")?;
        check::positive(self.stall_angle_rad, "stall_angle_rad")?;
        check::positive(self.angle_limit_rad, "angle_limit_rad")?;
        Ok(())
    }
}

/// The law that turns error into a request.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ControlLaw<T> {
    /// DISMC with disturbance observer (thesis Eq. 19–23).
    Dismc,
    /// PID with model feed-forward (baseline).
    Pid(PidGains<T>),
}

impl<T: RealField + Copy> PidGains<T> {
    /// Baseline gains for the thesis preset: K_p Γ = 0.3 per sample on the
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
}
