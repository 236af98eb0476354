//! One joint: DISMC + observer + thermal estimators + arbiter, one `step` per sample.
//!
//! The SISO specialization of [`crate::Dismc`] with x = y = θ (rad) and
//! u = signed I² (A²), on the plant of [`crate::LinearizedPlant`]. Faults
//! (bad measurement, sensor timeout, stall, bad reference) latch with a
//! reason until [`JointState::reset`]; while faulted both outputs are 0.
//!
//! Configuration and state are apart: a [`JointConfig`] (validated once,
//! shareable by `&`) and a small [`JointState`] per joint, stepped as
//! `state.step(&config, …)`. [`JointController`] holds one of each for
//! those who want a single value. The sample's parts live in files of their
//! own under `joint/`:
//! - `step.rs` the sample in order (checks, law, planner, arbiter, estimates),
//! - `checks.rs` the reference and measurement checks, stall and the
//!   unreachable direction (the faults),
//! - `estimates.rs` the temperature book (estimates, bounds, latent heat,
//!   measured power) and the T_max cap on it,
//! - `planner.rs` the preview's pre-heating and hold aim and the feed-forward,
//! - `law.rs` the DISMC or the PID baseline behind one dispatch.

mod checks;
mod estimates;
mod law;
mod planner;
mod step;

use crate::arbiter::Wire;
use crate::cooling::CoolingTracker;
use crate::error::ConfigError;
use crate::joint_config::JointConfig;
use crate::latent::LatentDeficit;
use crate::mode::{FaultReason, Mode};
use crate::reference::Setpoint;
use crate::thermal::ThermalModel;
use estimates::UpperBound;
use law::LawState;
use nalgebra::RealField;

/// Everything one sample produced. Currents are what to drive; the rest is telemetry.
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointOutput<T> {
    /// Current for SMA_B, A (0 ≤ I ≤ I_max).
    pub current_b_a: T,
    /// Current for SMA_R, A (0 ≤ I ≤ I_max).
    pub current_r_a: T,
    /// Signed input the law asked for, A², with the feed-forward when on (0
    /// when it could not run).
    pub u_requested_a2: T,
    /// Signed input applied, A² (+ SMA_B, − SMA_R).
    pub u_applied_a2: T,
    /// Mode, with the fault reason when faulted.
    pub mode: Mode,
    /// SMA_B estimated temperature at the end of this sample, °C.
    pub temp_b_c: T,
    /// SMA_R estimated temperature at the end of this sample, °C.
    pub temp_r_c: T,
    /// Sliding variable η, rad (0 for the PID baseline).
    pub eta_rad: T,
    /// Disturbance estimate d̂, rad per sample (0 for the PID baseline).
    pub d_hat_rad: T,
}

impl<T: RealField + Copy> JointOutput<T> {
    /// Both outputs off, every signal zero, mode idle.
    pub fn off() -> Self {
        Self {
            current_b_a: T::zero(),
            current_r_a: T::zero(),
            u_requested_a2: T::zero(),
            u_applied_a2: T::zero(),
            mode: Mode::Idle,
            temp_b_c: T::zero(),
            temp_r_c: T::zero(),
            eta_rad: T::zero(),
            d_hat_rad: T::zero(),
        }
    }
}

/// The state of one joint's controller: the law's memory, the wire the
/// arbiter last drove, both temperature estimates (and bounds, latent
/// heat, measured resistances), the latched fault and the sample counters.
///
/// It is stepped against the [`JointConfig`] it was made for
/// ([`Self::new`]); many joints may share one configuration. Stepped with a
/// configuration of the other law (DISMC ↔ PID), the law restarts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointState<T> {
    law: LawState<T>,
    /// The wire the arbiter selected last (the switch threshold's memory).
    last_wire: Option<Wire>,
    temp_b_c: T,
    temp_r_c: T,
    fault: Option<FaultReason>,
    missing: u32,
    stall_count: u32,
    stall_anchor_rad: T,
    /// Each wire's thermal model at its resistance as last measured (nominal until then).
    thermal_b: ThermalModel<T>,
    thermal_r: ThermalModel<T>,
    /// The direction given up on and the angle reached there
    /// (`unreachable_time_s`), until the reference comes back within reach.
    unreachable: Option<(Wire, T)>,
    /// Estimates at the start of the last sample and its currents, for
    /// [`Self::record_power`] to redo that sample's update with the power.
    before_b_c: T,
    before_r_c: T,
    last_current_b_a: T,
    last_current_r_a: T,
    /// Each wire's upper bound of temperature, with `thermal_uncertainty`.
    bound_b: Option<UpperBound<T>>,
    bound_r: Option<UpperBound<T>>,
    /// Each wire's latent heat booked over its present heating (`latent_stroke_rad`).
    latent_b: LatentDeficit<T>,
    latent_r: LatentDeficit<T>,
    /// The factor on h from the run's own history (`cooling_tracking`),
    /// and whether it changed in this sample: the models follow it after
    /// the sample's update, which the cap was computed for.
    cooling: CoolingTracker<T>,
    cooling_changed: bool,
}

impl<T: RealField + Copy> JointState<T> {
    /// The state of a joint with both wires at ambient temperature.
    pub fn new(cfg: &JointConfig<T>) -> Self {
        let ambient = cfg.wire.ambient_c;
        Self {
            law: LawState::new(cfg),
            last_wire: None,
            temp_b_c: ambient,
            temp_r_c: ambient,
            fault: None,
            missing: 0,
            stall_count: 0,
            stall_anchor_rad: T::zero(),
            unreachable: None,
            thermal_b: cfg.thermal,
            thermal_r: cfg.thermal,
            before_b_c: ambient,
            before_r_c: ambient,
            last_current_b_a: T::zero(),
            last_current_r_a: T::zero(),
            bound_b: cfg.thermal_bound.map(|m| UpperBound::new(m, ambient)),
            bound_r: cfg.thermal_bound.map(|m| UpperBound::new(m, ambient)),
            latent_b: LatentDeficit::new(),
            latent_r: LatentDeficit::new(),
            cooling: CoolingTracker::new(),
            cooling_changed: false,
        }
    }

    /// A state whose estimators start at the given temperatures (°C), e.g.
    /// when a wire is known to be warm. Each must be finite, at least
    /// ambient and at most T_max (when the cap is on).
    pub fn with_temperatures(
        cfg: &JointConfig<T>,
        temp_b_c: T,
        temp_r_c: T,
    ) -> Result<Self, ConfigError> {
        for (temp, field) in [(temp_b_c, "temp_b_c"), (temp_r_c, "temp_r_c")] {
            crate::error::check::finite(temp, field)?;
            let hi = cfg.params.max_temperature_c.unwrap_or(crate::c(1000.0));
            if temp < cfg.wire.ambient_c || temp > hi {
                return Err(ConfigError::OutOfRange {
                    field,
                    expected: "ambient_c ..= max_temperature_c",
                });
            }
        }
        let mut s = Self::new(cfg);
        s.temp_b_c = temp_b_c;
        s.temp_r_c = temp_r_c;
        s.before_b_c = temp_b_c;
        s.before_r_c = temp_r_c;
        s.bound_b = cfg.thermal_bound.map(|m| UpperBound::new(m, temp_b_c));
        s.bound_r = cfg.thermal_bound.map(|m| UpperBound::new(m, temp_r_c));
        Ok(s)
    }

    /// The latched fault, if any.
    pub fn fault(&self) -> Option<FaultReason> {
        self.fault
    }

    /// Both estimated temperatures (SMA_B, SMA_R), °C.
    pub fn temperatures_c(&self) -> (T, T) {
        (self.temp_b_c, self.temp_r_c)
    }

    /// The direction given up on and the angle reached there (rad), while a
    /// moving reference is out of reach (`unreachable_time_s`).
    pub fn unreachable(&self) -> Option<(Wire, T)> {
        self.unreachable
    }

    /// Clears a latched fault and restarts the law (temperatures are kept:
    /// the wires do not cool because the fault was cleared).
    pub fn reset(&mut self) {
        self.fault = None;
        self.missing = 0;
        self.stall_count = 0;
        self.unreachable = None;
        self.law.reset();
        self.last_wire = None;
    }
}

/// Controller of one antagonistic joint: a [`JointConfig`] and its
/// [`JointState`] in one value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointController<T> {
    cfg: JointConfig<T>,
    state: JointState<T>,
}

impl<T: RealField + Copy> JointController<T> {
    /// A controller with both wires at ambient temperature.
    pub fn new(cfg: JointConfig<T>) -> Self {
        Self {
            state: JointState::new(&cfg),
            cfg,
        }
    }

    /// A controller whose estimators start at the given temperatures (°C)
    /// ([`JointState::with_temperatures`]).
    pub fn with_temperatures(
        cfg: JointConfig<T>,
        temp_b_c: T,
        temp_r_c: T,
    ) -> Result<Self, ConfigError> {
        Ok(Self {
            state: JointState::with_temperatures(&cfg, temp_b_c, temp_r_c)?,
            cfg,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &JointConfig<T> {
        &self.cfg
    }

    /// The state.
    pub fn state(&self) -> &JointState<T> {
        &self.state
    }

    /// The latched fault, if any.
    pub fn fault(&self) -> Option<FaultReason> {
        self.state.fault()
    }

    /// Both estimated temperatures (SMA_B, SMA_R), °C.
    pub fn temperatures_c(&self) -> (T, T) {
        self.state.temperatures_c()
    }

    /// [`JointState::temperature_bounds_c`].
    pub fn temperature_bounds_c(&self) -> Option<(T, T)> {
        self.state.temperature_bounds_c()
    }

    /// [`JointState::unreachable`].
    pub fn unreachable(&self) -> Option<(Wire, T)> {
        self.state.unreachable()
    }

    /// [`JointState::latent_deficits_c`].
    pub fn latent_deficits_c(&self) -> (T, T) {
        self.state.latent_deficits_c()
    }

    /// [`JointState::cooling_factor`].
    pub fn cooling_factor(&self) -> T {
        self.state.cooling_factor()
    }

    /// [`JointState::resistances_ohm`].
    pub fn resistances_ohm(&self) -> (T, T) {
        self.state.resistances_ohm()
    }

    /// [`JointState::record_power`] (W per wire, after [`Self::step`]).
    pub fn record_power(&mut self, power_b_w: Option<T>, power_r_w: Option<T>) {
        self.state.record_power(&self.cfg, power_b_w, power_r_w);
    }

    /// [`JointState::reset`].
    pub fn reset(&mut self) {
        self.state.reset();
    }

    /// [`JointState::step`]: one sample, the reference now and one ahead
    /// (rad) and the measured angle (rad, `None` when the sensor gave nothing).
    pub fn step(&mut self, setpoint: Setpoint<T>, measured_rad: Option<T>) -> JointOutput<T> {
        self.state.step(&self.cfg, setpoint, measured_rad)
    }

    /// [`JointState::step_preview`]: one sample with a window of the reference ahead (rad).
    pub fn step_preview(
        &mut self,
        now_rad: T,
        ahead: &[T],
        measured_rad: Option<T>,
    ) -> JointOutput<T> {
        self.state
            .step_preview(&self.cfg, now_rad, ahead, measured_rad)
    }
}
