//! # smartjoint-core
//!
//! The robust position controller of an antagonistic shape-memory-alloy
//! (SMA) joint: a discrete-time integral sliding mode controller (DISMC)
//! with a disturbance observer (DOB), a Joule-heating temperature estimator
//! per wire, and an arbiter that drives one wire at a time with an interlock
//! on the antagonist's temperature. `#![no_std]`, no allocation, no panics,
//! generic over `f32`/`f64` (`T: RealField + Copy`).
//!
//! ## One sample
//! 1. [`JointState::step`] checks the reference and the measured angle
//!    (a fault latches on NaN/±∞, out of range, too many missing samples).
//! 2. The observer forms d̂_k = θ_k − θ_{k−1} − Γ u_{k−1} from the input
//!    actually applied ([`observer`]).
//! 3. The integral sliding surface η_k = e_k − e_0 + ε_k advances ([`sliding`]).
//! 4. The law u_k = (CΓ)⁻¹ (λ_k − κ C d̂_k) gives the signed request in A²
//!    ([`dismc`]; κ = `dob_weight`, 0.85 by default, 1 in the thesis), plus the
//!    opt-in nonlinear feed-forward for SMA_B (`feed_forward_s`).
//! 5. The arbiter picks a wire, waits on the interlock, saturates at I_max²
//!    and caps at T_max ([`arbiter`]) — on the estimate less the latent heat
//!    the wire's measured motion shows it absorbed ([`latent`]); the law
//!    learns what was applied and re-anchors η against windup.
//! 6. Both temperature estimates advance with the applied currents
//!    ([`thermal`]); with `thermal_uncertainty` so do their upper bounds
//!    ([`ThermalBound`]), which the T_max cap then acts on.
//!
//! Configuration is validated once ([`JointConfig::try_new`], errors name the
//! field) and holds every derived constant; stepping never re-validates. It
//! is kept apart from the state: a [`JointState`] per joint (320 B in `f32`;
//! `cargo run -p smartjoint-core --example sizes`) is stepped as
//! `state.step(&config, …)`, so joints of the same wire share one
//! configuration ([`JointArray`]); [`JointController`] holds one of each.
//!
//! ## Example
//! ```
//! use smartjoint_core::{JointConfig, JointState, Mode, Profile, ReferenceGenerator};
//!
//! let cfg = JointConfig::<f32>::thesis_default()?;
//! let mut state = JointState::new(&cfg);
//! // 0 → 20° step at t = 1 s, sampled every 50 ms with one-step look-ahead.
//! let profile = Profile::step(0.0, 20f32.to_radians(), 1.0)?;
//! let mut reference = ReferenceGenerator::new(profile, cfg.sample_period_s())?;
//!
//! // A stand-in plant: the controller's own nominal model θ⁺ = θ + Γ u.
//! let gamma = cfg.gamma_rad_per_a2();
//! let mut angle_rad = 0.0f32;
//! for _ in 0..200 {
//!     let out = state.step(&cfg, reference.next_setpoint(), Some(angle_rad));
//!     assert!(out.current_b_a == 0.0 || out.current_r_a == 0.0);
//!     assert!(!matches!(out.mode, Mode::Fault(_)));
//!     angle_rad += gamma * out.u_applied_a2;
//! }
//! assert!((angle_rad - 20f32.to_radians()).abs() < 1e-3);
//! # Ok::<(), smartjoint_core::ConfigError>(())
//! ```
#![cfg_attr(not(test), no_std)]
#![deny(missing_docs)]
#![deny(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

pub mod arbiter;
pub mod cooling;
pub mod direction;
pub mod discretize;
pub mod dismc;
pub mod error;
pub mod joint;
pub mod joint_array;
pub mod joint_config;
pub mod latent;
pub mod mode;
pub mod observer;
pub mod pid;
pub mod plant;
pub mod preview;
pub mod reference;
pub mod sliding;
pub mod thermal;
pub mod tuning;
pub mod wire;

pub use arbiter::{Arbiter, ArbiterLimits, Decision, Selection, Wire};
pub use cooling::{CoolingTracking, COOLING_BINS};
pub use discretize::{zoh, Discrete};
pub use dismc::{AntiWindup, Dismc, DismcConfig, DismcState, DismcStep, StepError};
pub use error::ConfigError;
pub use joint::{JointController, JointOutput, JointState};
pub use joint_array::JointArray;
pub use joint_config::JointConfig;
pub use mode::{FaultReason, Mode};
pub use observer::DisturbanceObserver;
pub use pid::{Pid, PidConfig, PidGains, PidState, PID_PREVIEW_PREHEAT_ABOVE_DEFAULT_C};
pub use plant::{simplified_angle_rad, GainForm, LinearizedPlant};
pub use preview::{PreviewParams, MAX_PREVIEW_SAMPLES};
pub use reference::{Profile, ReferenceGenerator, Setpoint, MAX_LEVELS};
pub use sliding::IntegralSurface;
pub use thermal::{ThermalBound, ThermalModel, ThermalUncertainty};
pub use tuning::{
    ControlLaw, ControllerParams, FLEXINOL_LATENT_HEAT_J_KG, INTERLOCK_ABOVE_AMBIENT_C,
};
pub use wire::WireParams;

pub use nalgebra;

/// A limit that may be switched off, in parameter files: a number, or the
/// word `"off"` for `None`. The field stays required (a missing limit is an
/// error, never a silent "off").
#[cfg(feature = "serde")]
pub(crate) mod off_or_value {
    use core::fmt;
    use core::marker::PhantomData;
    use nalgebra::RealField;
    use serde::de::{self, Visitor};
    use serde::{Deserializer, Serialize, Serializer};

    pub fn serialize<T: Serialize, S: Serializer>(v: &Option<T>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            Some(v) => v.serialize(s),
            None => s.serialize_str("off"),
        }
    }

    pub fn deserialize<'de, T: RealField + Copy, D: Deserializer<'de>>(
        d: D,
    ) -> Result<Option<T>, D::Error> {
        struct OffOrNumber<T>(PhantomData<T>);
        impl<T: RealField + Copy> Visitor<'_> for OffOrNumber<T> {
            type Value = Option<T>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number or \"off\"")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Self::Value, E> {
                Ok(Some(crate::c(v)))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Self::Value, E> {
                Ok(Some(crate::c(v as f64)))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Self::Value, E> {
                Ok(Some(crate::c(v as f64)))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
                if v == "off" {
                    Ok(None)
                } else {
                    Err(E::invalid_value(de::Unexpected::Str(v), &self))
                }
            }
        }
        d.deserialize_any(OffOrNumber(PhantomData))
    }
}

/// serde's default for a switch that is on unless a file says otherwise.
#[cfg(feature = "serde")]
pub(crate) fn yes() -> bool {
    true
}

/// `f64` constant to the scalar type.
#[inline]
pub(crate) fn c<T: nalgebra::RealField + Copy>(x: f64) -> T {
    nalgebra::convert(x)
}

/// The README's example, compiled and run as a doctest so that it stays true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
