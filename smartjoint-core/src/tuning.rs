//! The controller's tuning: the law, its gains and every limit.
//! [`ControllerParams::validate`] rejects bad values with the field's name.
//!
//! With the `serde` feature the struct is a parameter file as it stands:
//! every field is required, an `Option` limit is a number or `"off"`.

use crate::cooling::CoolingTracking;
use crate::error::{check, ConfigError};
use crate::pid::PidGains;
use crate::plant::GainForm;
use crate::preview::PreviewParams;
use crate::thermal::ThermalUncertainty;
use crate::wire::WireParams;
use crate::{c, AntiWindup};
use nalgebra::RealField;

/// Tuning of the joint controller. Every limit has its unit in its name.
///
/// [`ControllerParams::for_wire`] gives the documented defaults; change
/// fields with struct-update syntax and let [`crate::JointConfig::try_new`]
/// validate the result.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "T: serde::Serialize",
        deserialize = "T: RealField + Copy + serde::Deserialize<'de>"
    ))
)]
pub struct ControllerParams<T> {
    /// Which law computes the request: the thesis' DISMC (default) or the PID baseline.
    pub law: ControlLaw<T>,
    /// Sampling period τ, s (thesis: 50 ms).
    pub sample_period_s: T,
    /// Integral gain G of the sliding surface, in (0, 2); the error pole is 1 − G.
    ///
    /// With the observer on in full (`dob_weight` 1), the linear loop stays
    /// stable only while the true input gain over the model's lies in about
    /// (0.9 G, 1.3): a small G
    /// tolerates a model that over-estimates the gain (the thesis' Eq. 12
    /// form is 0.105 of the truth, so it needs G ≲ 0.1).
    pub integral_gain: T,
    /// Which linearization gain the model uses: the exact slope of θ(T) at T_o, or
    /// the thesis' printed Eq. 12 form (without the factor a_A; ≈ 9.5× larger).
    pub gain_form: GainForm,
    /// Latent heat of the transformation the model's input gain includes,
    /// J/kg ([`crate::LinearizedPlant::with_latent_heat`]; 0 to 1e6). 0 is
    /// the thesis' model; the default is NiTi's published 24,200 J/kg
    /// (Dynalloy, *Technical Characteristics of Flexinol*: 5.78 cal/g), which
    /// makes the gain across the band ≈ 0.4× the sensible-heat one for
    /// Table 1. The thermal estimator is unchanged by it.
    #[cfg_attr(
        feature = "serde",
        serde(default = "crate::tuning::flexinol_latent_heat")
    )]
    pub latent_heat_j_kg: T,
    /// Disturbance observer on (thesis Eq. 23) or off (thesis Fig. 10, "without DOB").
    pub dob_enabled: bool,
    /// First-order low-pass on d̂: d̂ ← β d̂ + (1 − β) d̂_raw, β in [0, 1).
    /// 0 (default) is the thesis' observer; larger β trades a slower
    /// disturbance estimate for less amplified sensor noise (d̂ differences two
    /// samples, so noise grows as σ/τ).
    pub dob_filter: T,
    /// Share κ of the disturbance estimate the law compensates, in [0, 1]:
    /// u = (C Γ)⁻¹ (λ − κ C d̂). 1 is the thesis' law. d̂ differences two
    /// samples, so a quantized encoder (0.6° here) puts a step of one code
    /// into it at every code change, and the law answers each with a kick
    /// of the input; a smaller κ keeps the rejection of slow disturbances
    /// partly and the kicks small. Default 0.85 (chosen on the simulated
    /// rig from 0.25–1: slow sines about 1.6× better, the fastest ≈ 15 %
    /// worse; BENCHMARKS-HISTORY.md has the sweep). A file without it gets 1, the
    /// law such a file was written for.
    #[cfg_attr(feature = "serde", serde(default = "crate::tuning::one"))]
    pub dob_weight: T,
    /// What the sliding state does while the applied input differs from the request.
    pub anti_windup: AntiWindup,
    /// Current saturation I_max per wire, A.
    pub max_current_a: T,
    /// Cap on each wire's estimated temperature, °C (on its upper bound
    /// with `thermal_uncertainty`); `None` disables the cap (thesis-literal
    /// law). Default A_f + 25 °C.
    #[cfg_attr(feature = "serde", serde(with = "crate::off_or_value"))]
    pub max_temperature_c: Option<T>,
    /// Interlock threshold, °C: a wire is energized only while its
    /// antagonist's estimate is at or below it. `None` disables the interlock.
    /// Default [`INTERLOCK_ABOVE_AMBIENT_C`] above the wire's ambient (the
    /// thesis' 26 °C in Table 1's 20 °C room).
    #[cfg_attr(feature = "serde", serde(with = "crate::off_or_value"))]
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
    /// Give up on a reference the joint cannot follow: the energized wire
    /// at its T_max cap this long with the angle within `stall_angle_rad`
    /// marks the reference unreachable in that direction; the law then
    /// tracks it clamped at the angle reached (no more heat poured in, the
    /// antagonist starts cold) until it comes back within reach, s. This
    /// applies to a moving reference, and to a held one at most
    /// `unreachable_margin_rad` away (the end of the stroke); a held
    /// reference farther away is an obstacle (the stall fault). `None`
    /// (`"off"`) disables it; default 1 s.
    #[cfg_attr(
        feature = "serde",
        serde(default = "crate::tuning::one_second", with = "crate::off_or_value")
    )]
    pub unreachable_time_s: Option<T>,
    /// A held reference out of reach by at most this is the end of the
    /// stroke (given up, see `unreachable_time_s`), by more an obstacle, rad
    /// (default 0.1 rad ≈ 5.7°).
    #[cfg_attr(feature = "serde", serde(default = "crate::tuning::tenth"))]
    pub unreachable_margin_rad: T,
    /// References are clamped to [min, max] rad before the law sees them
    /// (what the joint is known to reach); `None` (the default) clamps nothing.
    #[cfg_attr(feature = "serde", serde(default))]
    pub reachable_range_rad: Option<[T; 2]>,
    /// Reference preview: pre-cool the active wire and pre-heat the next
    /// one before a reversal ([`crate::preview`]); `None` (and a parameter
    /// file without a `[preview]` table) is off. Its window is in samples of
    /// `sample_period_s`: change both together.
    #[cfg_attr(feature = "serde", serde(default))]
    pub preview: Option<PreviewParams<T>>,
    /// Use the electrical power the supply reports
    /// ([`crate::JointController::record_power`]) in the thermal estimate and
    /// the wire's measured resistance in the T_max cap (default on; without
    /// readings the estimator runs on the nominal resistance either way).
    #[cfg_attr(feature = "serde", serde(default = "crate::yes"))]
    pub power_feedback: bool,
    /// Whether an SMA_R is wired (default on). Without one (the single-wire
    /// bench of thesis §3.5) a request to reset is a request to idle — the
    /// wire cools on its own, the law is told nothing was applied — and the
    /// missing wire is never heated or pre-heated (its estimate only cools).
    #[cfg_attr(feature = "serde", serde(default = "crate::yes"))]
    pub resetting_wire: bool,
    /// The T_max cap on an upper bound of the temperature over this
    /// uncertainty of the thermal model ([`crate::thermal::ThermalBound`]),
    /// so it bounds the real wire's temperature when its h, c_p and ambient
    /// are within it; `None` (no `[thermal_uncertainty]` table): the cap acts
    /// on the nominal estimate.
    #[cfg_attr(feature = "serde", serde(default))]
    pub thermal_uncertainty: Option<ThermalUncertainty<T>>,
    /// Nonlinear feed-forward for the bending wire over this horizon, s:
    /// the reference that far ahead (within the window given) is turned into
    /// a temperature by inverting Eq. 11, and into the I² that brings SMA_B's
    /// estimate there in that time on the thermal model; the law adds its
    /// own request to it and its observer sees only its own share. `None`
    /// (`"off"`, and a file without it) is off.
    #[cfg_attr(
        feature = "serde",
        serde(default = "crate::tuning::off", with = "crate::off_or_value")
    )]
    pub feed_forward_s: Option<T>,
    /// The angle the latent heat of one whole transformation is booked over,
    /// rad. With it the T_max cap acts on the estimate less the latent heat
    /// the heated wire has absorbed, booked from the motion it produced:
    /// ΔH/c_p (`latent_heat_j_kg`; ≈ 28.9 °C for Table 1) per stroke moved
    /// ([`crate::latent`]). The joint's stroke is about 60° (SMA_B alone,
    /// thesis Fig. 11), which books all of it; the default, 120°, books half:
    /// the Joule estimate's other errors (the neighbour's heat, the heat a
    /// wire gives back when it transforms again) can offset part of its
    /// excess, and booking all of it let a true wire of the suite reach
    /// 94.9 °C under the 90 °C cap (no-DOB DISMC, large steps). The estimate itself (interlock, preview, the
    /// outputs' temperatures) stays the Joule one; with `thermal_uncertainty`
    /// the bound's cap is unchanged. `None` (`"off"`, and a file without it) is off.
    #[cfg_attr(
        feature = "serde",
        serde(default = "crate::tuning::off", with = "crate::off_or_value")
    )]
    pub latent_stroke_rad: Option<T>,
    /// Track cooling that improves during the run (a fan switched on) from
    /// SMA_B's own history: the factor on h rises while the wire sits at its
    /// T_max cap short of an angle it passed earlier at a clearly cooler
    /// estimate ([`crate::cooling`]). `None` (and a file without a
    /// `[cooling_tracking]` table) is off.
    #[cfg_attr(feature = "serde", serde(default))]
    pub cooling_tracking: Option<CoolingTracking<T>>,
}

/// The default interlock threshold's height above the wire's ambient, °C:
/// the thesis' 26 °C in its 20 °C room (§4.6). Relative, so that a wire
/// commissioned in a warmer room is not made to wait for a temperature its
/// room barely lets it reach (at 26 °C fixed, a 25 °C room's wires waited
/// most of the run, and one at or above 26 °C could not be configured).
pub const INTERLOCK_ABOVE_AMBIENT_C: f64 = 6.0;

/// NiTi's latent heat of transformation, J/kg (Dynalloy: 5.78 cal/g).
pub const FLEXINOL_LATENT_HEAT_J_KG: f64 = 24_200.0;

/// serde's default for `latent_heat_j_kg`.
#[cfg(feature = "serde")]
pub(crate) fn flexinol_latent_heat<T: RealField + Copy>() -> T {
    c(FLEXINOL_LATENT_HEAT_J_KG)
}

/// serde's default for `unreachable_margin_rad`.
#[cfg(feature = "serde")]
pub(crate) fn tenth<T: RealField + Copy>() -> T {
    c(0.1)
}

/// serde's default for settings that are off unless a file says otherwise.
#[cfg(feature = "serde")]
pub(crate) fn off<T>() -> Option<T> {
    None
}

/// serde's default for `unreachable_time_s`.
#[cfg(feature = "serde")]
pub(crate) fn one_second<T: RealField + Copy>() -> Option<T> {
    Some(c(1.0))
}

/// serde's default for `dob_weight`: the thesis' full compensation.
#[cfg(feature = "serde")]
pub(crate) fn one<T: RealField + Copy>() -> T {
    T::one()
}

impl<T: RealField + Copy> ControllerParams<T> {
    /// Defaults for a wire: τ = 50 ms, G = 0.1, exact gain, DOB on, no
    /// filter, back-calculation anti-windup, T_max = A_f + 25 °C, I_max = 1.25×
    /// the current that holds T_max against convection (thesis §4.4.1: the
    /// current that finishes the transformation, with headroom to get there;
    /// 1.10 A for Table 1), interlock 6 °C above the ambient (26 °C), deadband 0.005 A², switch
    /// threshold 0.3 A² (above the request noise of one 0.6° encoder step,
    /// 0.0105 rad / Γ ≈ 0.07 A²), stall after 4 s within 0.02 rad, fault after
    /// 5 missing samples, |θ| ≤ π rad, the preview of
    /// [`PreviewParams::for_wire`] (a 15 s window: it acts only when the
    /// caller gives that window, [`crate::JointController::step_preview`]).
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
            latent_heat_j_kg: c(FLEXINOL_LATENT_HEAT_J_KG),
            dob_enabled: true,
            dob_filter: T::zero(),
            dob_weight: c(0.85),
            anti_windup: AntiWindup::BackCalculation,
            max_current_a: hold_t_max_a2.sqrt() * c(1.25),
            max_temperature_c: Some(t_max),
            interlock_threshold_c: Some(wire.ambient_c + c(INTERLOCK_ABOVE_AMBIENT_C)),
            deadband_a2: c(0.005),
            switch_threshold_a2: c(0.3),
            stall_detection: true,
            stall_time_s: c(4.0),
            stall_angle_rad: c(0.02),
            max_missing_samples: 5,
            angle_limit_rad: T::pi(),
            unreachable_time_s: Some(c(1.0)),
            unreachable_margin_rad: c(0.1),
            reachable_range_rad: None,
            preview: Some(PreviewParams::for_wire(wire, c(0.05))),
            power_feedback: true,
            resetting_wire: true,
            thermal_uncertainty: None,
            feed_forward_s: None,
            latent_stroke_rad: Some(c(120f64.to_radians())),
            cooling_tracking: Some(CoolingTracking::defaults()),
        }
    }

    /// The thesis' law exactly: fixed saturation, no anti-windup, no T_max
    /// cap, no deadband or switch hysteresis, no stall detection, no preview,
    /// no power feedback, no giving up on unreachable references, no latent
    /// heat in the model (interlock
    /// left as given; the sensor faults stay, they only ever switch off).
    pub fn thesis_literal(self) -> Self {
        Self {
            dob_weight: T::one(),
            anti_windup: AntiWindup::None,
            max_temperature_c: None,
            deadband_a2: T::zero(),
            switch_threshold_a2: T::zero(),
            stall_detection: false,
            latent_heat_j_kg: T::zero(),
            unreachable_time_s: None,
            reachable_range_rad: None,
            preview: None,
            power_feedback: false,
            thermal_uncertainty: None,
            feed_forward_s: None,
            latent_stroke_rad: None,
            cooling_tracking: None,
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
        check::within(
            self.latent_heat_j_kg,
            T::zero(),
            c(1e6),
            false,
            "latent_heat_j_kg",
            "0 to 1e6 J/kg",
        )?;
        if let Some(stroke) = self.latent_stroke_rad {
            check::within(
                stroke,
                T::zero(),
                T::two_pi(),
                true,
                "latent_stroke_rad",
                "0 < stroke < 2π rad",
            )?;
        }
        // The law's own checks, so a bad file names the same fields.
        crate::dismc::check_dob_filter(self.dob_filter)?;
        crate::dismc::check_dob_weight(self.dob_weight)?;
        if let Some(h) = self.feed_forward_s {
            check::within(
                h,
                self.sample_period_s,
                c(20.0),
                false,
                "feed_forward_s",
                "one sample period to 20 s",
            )?;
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
        if let Some(t) = self.unreachable_time_s {
            check::positive(t, "unreachable_time_s")?;
        }
        check::non_negative(self.unreachable_margin_rad, "unreachable_margin_rad")?;
        if let Some([lo, hi]) = self.reachable_range_rad {
            check::finite(lo, "reachable_range_rad")?;
            check::finite(hi, "reachable_range_rad")?;
            if lo >= hi {
                return Err(ConfigError::OutOfRange {
                    field: "reachable_range_rad",
                    expected: "[min, max] with min < max",
                });
            }
        }
        if let Some(preview) = &self.preview {
            preview.validate()?;
        }
        if let Some(u) = &self.thermal_uncertainty {
            u.validate()?;
            if let Some(t_max) = self.max_temperature_c {
                // A wire at rest may be this warm: the cap must leave room above it.
                if wire.ambient_c + u.ambient_margin_c >= t_max {
                    return Err(ConfigError::OutOfRange {
                        field: "thermal_uncertainty.ambient_margin_c",
                        expected: "ambient_c + margin below max_temperature_c",
                    });
                }
            }
        }
        if let Some(t) = &self.cooling_tracking {
            t.validate()?;
        }
        Ok(())
    }
}

/// The law that turns error into a request.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
#[non_exhaustive]
pub enum ControlLaw<T> {
    /// DISMC with disturbance observer (thesis Eq. 19–23).
    Dismc,
    /// PID with model feed-forward (baseline).
    Pid(PidGains<T>),
}
