//! One joint: DISMC + observer + thermal estimators + arbiter, one `step` per sample.
//!
//! The SISO specialization of [`crate::Dismc`] with x = y = θ (rad) and
//! u = signed I² (A²), on the plant of [`crate::LinearizedPlant`]. Faults
//! (bad measurement, sensor timeout, stall, bad reference) latch with a
//! reason until [`JointController::reset`]; while faulted both outputs are 0.

use crate::arbiter::{Arbiter, ArbiterLimits, Decision, Selection, Wire};
use crate::discretize::zoh;
use crate::dismc::{Dismc, DismcConfig};
use crate::error::{check, ConfigError};
use crate::pid::{Pid, PidConfig};
use crate::plant::LinearizedPlant;
use crate::reference::Setpoint;
use crate::thermal::ThermalModel;
use crate::tuning::{ControlLaw, ControllerParams};
use crate::wire::WireParams;
use nalgebra::{RealField, SMatrix, Vector1};

/// Validated configuration of one joint with every derived constant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointConfig<T> {
    wire: WireParams<T>,
    params: ControllerParams<T>,
    plant: LinearizedPlant<T>,
    dismc: DismcConfig<T, 1, 1>,
    pid: Option<PidConfig<T>>,
    thermal: ThermalModel<T>,
    limits: ArbiterLimits<T>,
    stall_samples: u32,
}

impl<T: RealField + Copy> JointConfig<T> {
    /// Validates both parameter sets and derives Φ, Γ, the law and the estimator.
    pub fn try_new(wire: WireParams<T>, params: ControllerParams<T>) -> Result<Self, ConfigError> {
        wire.validate()?;
        params.validate(&wire)?;
        let plant = LinearizedPlant::from_valid_wire(&wire, params.gain_form)?;
        // Thesis §3.3: A = 0, B = K R/(m c_p), C = 1.
        let discrete = zoh(
            &SMatrix::<T, 1, 1>::zeros(),
            &SMatrix::<T, 1, 1>::new(plant.input_gain_rad_s_a2),
            params.sample_period_s,
        )?;
        let dismc = DismcConfig::try_new(
            discrete,
            SMatrix::identity(),
            SMatrix::<T, 1, 1>::new(params.integral_gain),
            params.dob_enabled,
            params.dob_filter,
            params.anti_windup,
        )?;
        let samples = (params.stall_time_s / params.sample_period_s).ceil();
        check::within(
            samples,
            T::one(),
            crate::c(1e6),
            false,
            "stall_time_s",
            "1 to 1e6 samples",
        )?;
        // In 1..=1e6 by the check above, so the cast is exact.
        let stall_samples = nalgebra::try_convert::<T, f64>(samples).unwrap_or(1.0) as u32;
        let thermal = ThermalModel::from_valid_wire(&wire, params.sample_period_s)?;
        let pid = match params.law {
            ControlLaw::Dismc => None,
            ControlLaw::Pid(gains) => {
                Some(PidConfig::new(gains, &wire, &plant, params.sample_period_s))
            }
        };
        Ok(Self {
            wire,
            params,
            plant,
            dismc,
            pid,
            thermal,
            limits: ArbiterLimits {
                max_current_a: params.max_current_a,
                deadband_a2: params.deadband_a2,
                switch_threshold_a2: params.switch_threshold_a2,
                interlock_threshold_c: params.interlock_threshold_c,
                max_temperature_c: params.max_temperature_c,
            },
            stall_samples,
        })
    }

    /// Thesis Table 1 with the default controller parameters.
    pub fn thesis_default() -> Result<Self, ConfigError> {
        let wire = WireParams::thesis_table1();
        Self::try_new(wire, ControllerParams::for_wire(&wire))
    }

    /// The wire parameters.
    pub fn wire(&self) -> &WireParams<T> {
        &self.wire
    }
    /// The controller parameters.
    pub fn params(&self) -> &ControllerParams<T> {
        &self.params
    }
    /// The linearized plant.
    pub fn plant(&self) -> &LinearizedPlant<T> {
        &self.plant
    }
    /// The SISO law's constants (Φ = 1, Γ = B τ); also the discrete model
    /// when the PID baseline runs.
    pub fn dismc(&self) -> &DismcConfig<T, 1, 1> {
        &self.dismc
    }
    /// The thermal estimator's constants.
    pub fn thermal(&self) -> &ThermalModel<T> {
        &self.thermal
    }
    /// Stall window in samples.
    pub fn stall_samples(&self) -> u32 {
        self.stall_samples
    }
}

/// Why the controller latched off.
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum FaultReason {
    /// The measured angle was NaN or ±∞.
    NonFiniteMeasurement,
    /// |measured angle| exceeded `angle_limit_rad`.
    MeasurementOutOfRange,
    /// More than `max_missing_samples` samples in a row without a measurement.
    SensorTimeout,
    /// The energized wire stayed at a hard limit (I_max² or the T_max cap)
    /// for `stall_time_s` with the angle within `stall_angle_rad`: an
    /// obstacle (thesis §4.5).
    Stall,
    /// A reference was NaN, ±∞ or beyond `angle_limit_rad`.
    InvalidReference,
    /// The law overflowed on finite inputs.
    ControlOverflow,
}

/// What the joint is doing this sample.
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Mode {
    /// Both wires off: the request is in the deadband or below the switch threshold.
    Idle,
    /// SMA_B energized.
    Bending,
    /// SMA_R energized.
    Resetting,
    /// The named wire is wanted but its antagonist is above the interlock threshold.
    Waiting(Wire),
    /// This sample had no measurement: both outputs held at 0.
    MissingSample,
    /// Latched off until reset.
    Fault(FaultReason),
}

impl FaultReason {
    /// The reason's name in every CSV, report and message (`stall`, `sensor-timeout`, …).
    pub const fn as_str(self) -> &'static str {
        match self {
            Self::NonFiniteMeasurement => "non-finite-measurement",
            Self::MeasurementOutOfRange => "measurement-out-of-range",
            Self::SensorTimeout => "sensor-timeout",
            Self::Stall => "stall",
            Self::InvalidReference => "invalid-reference",
            Self::ControlOverflow => "control-overflow",
        }
    }
}

impl core::fmt::Display for FaultReason {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl Mode {
    /// The mode's name in every CSV and report (`bending`, `waiting-resetting`, `fault-stall`, …).
    pub const fn as_str(self) -> &'static str {
        match self {
            Self::Idle => "idle",
            Self::Bending => "bending",
            Self::Resetting => "resetting",
            Self::Waiting(Wire::Bending) => "waiting-bending",
            Self::Waiting(Wire::Resetting) => "waiting-resetting",
            Self::MissingSample => "missing-sample",
            Self::Fault(FaultReason::NonFiniteMeasurement) => "fault-non-finite-measurement",
            Self::Fault(FaultReason::MeasurementOutOfRange) => "fault-measurement-out-of-range",
            Self::Fault(FaultReason::SensorTimeout) => "fault-sensor-timeout",
            Self::Fault(FaultReason::Stall) => "fault-stall",
            Self::Fault(FaultReason::InvalidReference) => "fault-invalid-reference",
            Self::Fault(FaultReason::ControlOverflow) => "fault-control-overflow",
        }
    }
}

impl core::fmt::Display for Mode {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Everything one sample produced. Currents are what to drive; the rest is telemetry.
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointOutput<T> {
    /// Current for SMA_B, A (0 ≤ I ≤ I_max).
    pub current_b_a: T,
    /// Current for SMA_R, A (0 ≤ I ≤ I_max).
    pub current_r_a: T,
    /// Signed input the law asked for, A² (0 when it could not run).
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

/// Controller of one antagonistic joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointController<T> {
    cfg: JointConfig<T>,
    law: Law<T>,
    arbiter: Arbiter<T>,
    temp_b_c: T,
    temp_r_c: T,
    fault: Option<FaultReason>,
    missing: u32,
    stall_count: u32,
    stall_anchor_rad: T,
}

impl<T: RealField + Copy> JointController<T> {
    /// A controller with both wires at ambient temperature.
    pub fn new(cfg: JointConfig<T>) -> Self {
        let ambient = cfg.wire.ambient_c;
        Self {
            law: match cfg.pid {
                None => Law::Dismc(Dismc::new(cfg.dismc)),
                Some(pid) => Law::Pid(Pid::new(pid)),
            },
            arbiter: Arbiter::from_valid(cfg.limits),
            temp_b_c: ambient,
            temp_r_c: ambient,
            fault: None,
            missing: 0,
            stall_count: 0,
            stall_anchor_rad: T::zero(),
            cfg,
        }
    }

    /// A controller whose estimators start at the given temperatures (°C),
    /// e.g. when a wire is known to be warm. Each must be finite, at least
    /// ambient and at most T_max (when the cap is on).
    pub fn with_temperatures(
        cfg: JointConfig<T>,
        temp_b_c: T,
        temp_r_c: T,
    ) -> Result<Self, ConfigError> {
        for (temp, field) in [(temp_b_c, "temp_b_c"), (temp_r_c, "temp_r_c")] {
            check::finite(temp, field)?;
            let hi = cfg.params.max_temperature_c.unwrap_or(crate::c(1000.0));
            if temp < cfg.wire.ambient_c || temp > hi {
                return Err(ConfigError::OutOfRange {
                    field,
                    expected: "ambient_c ..= max_temperature_c",
                });
            }
        }
        let mut c = Self::new(cfg);
        c.temp_b_c = temp_b_c;
        c.temp_r_c = temp_r_c;
        Ok(c)
    }

    /// The configuration.
    pub fn config(&self) -> &JointConfig<T> {
        &self.cfg
    }

    /// The latched fault, if any.
    pub fn fault(&self) -> Option<FaultReason> {
        self.fault
    }

    /// Both estimated temperatures (SMA_B, SMA_R), °C.
    pub fn temperatures_c(&self) -> (T, T) {
        (self.temp_b_c, self.temp_r_c)
    }

    /// Clears a latched fault and restarts the law (temperatures are kept:
    /// the wires do not cool because the fault was cleared).
    pub fn reset(&mut self) {
        self.fault = None;
        self.missing = 0;
        self.stall_count = 0;
        self.law.reset();
        self.arbiter.reset();
    }

    /// One sample: the reference now and one sample ahead (rad) and the
    /// measured angle (rad, `None` when the sensor gave nothing).
    pub fn step(&mut self, setpoint: Setpoint<T>, measured_rad: Option<T>) -> JointOutput<T> {
        let (decision, u_requested, mode) = match self.decide(setpoint, measured_rad) {
            Ok((d, u)) => {
                let mode = match d.selection {
                    Selection::Idle => Mode::Idle,
                    Selection::Energized(Wire::Bending) => Mode::Bending,
                    Selection::Energized(Wire::Resetting) => Mode::Resetting,
                    Selection::Waiting(wire) => Mode::Waiting(wire),
                };
                (d, u, mode)
            }
            Err(mode) => (Decision::off(Selection::Idle), T::zero(), mode),
        };
        // The estimators always run, so cooling is tracked through faults too.
        self.temp_b_c = self.cfg.thermal.next_c(self.temp_b_c, decision.current_b_a);
        self.temp_r_c = self.cfg.thermal.next_c(self.temp_r_c, decision.current_r_a);
        JointOutput {
            current_b_a: decision.current_b_a,
            current_r_a: decision.current_r_a,
            u_requested_a2: u_requested,
            u_applied_a2: decision.u_applied_a2,
            mode,
            temp_b_c: self.temp_b_c,
            temp_r_c: self.temp_r_c,
            eta_rad: self.law.eta(),
            d_hat_rad: self.law.d_hat(),
        }
    }

    /// The arbiter's decision and the request, or the mode that keeps both off.
    fn decide(
        &mut self,
        sp: Setpoint<T>,
        measured_rad: Option<T>,
    ) -> Result<(Decision<T>, T), Mode> {
        if let Some(reason) = self.fault {
            return Err(Mode::Fault(reason));
        }
        let p = &self.cfg.params;
        let limit = p.angle_limit_rad;
        let in_range = |v: T| v.is_finite() && v.abs() <= limit;
        if !(in_range(sp.now_rad) && in_range(sp.next_rad)) {
            return Err(self.latch(FaultReason::InvalidReference));
        }
        let Some(theta) = measured_rad else {
            self.missing = self.missing.saturating_add(1);
            self.stall_count = 0;
            self.law.hold();
            if self.missing > p.max_missing_samples {
                return Err(self.latch(FaultReason::SensorTimeout));
            }
            return Err(Mode::MissingSample);
        };
        if !theta.is_finite() {
            return Err(self.latch(FaultReason::NonFiniteMeasurement));
        }
        if theta.abs() > limit {
            return Err(self.latch(FaultReason::MeasurementOutOfRange));
        }
        self.missing = 0;
        let stall_angle = p.stall_angle_rad;
        let stall_detection = p.stall_detection;
        let Some(u_requested) = self.law.step(theta, sp.now_rad, sp.next_rad) else {
            return Err(self.latch(FaultReason::ControlOverflow));
        };
        let decision =
            self.arbiter
                .decide(u_requested, self.temp_b_c, self.temp_r_c, &self.cfg.thermal);
        self.law
            .applied(decision.u_applied_a2, decision.u_limited_a2);
        // Stall: samples at a hard limit while energized with the angle in the
        // band. A sample energized below the limit holds the count (the
        // observer re-settles for a few samples when the T_max cap engages);
        // switching off or moving out of the band restarts it.
        let energized = matches!(decision.selection, Selection::Energized(_));
        if !energized {
            self.stall_count = 0;
        } else if self.stall_count == 0 || (theta - self.stall_anchor_rad).abs() > stall_angle {
            self.stall_anchor_rad = theta;
            self.stall_count = u32::from(decision.limited);
        } else if decision.limited {
            self.stall_count += 1;
        }
        if stall_detection && self.stall_count >= self.cfg.stall_samples {
            return Err(self.latch(FaultReason::Stall));
        }
        Ok((decision, u_requested))
    }

    fn latch(&mut self, reason: FaultReason) -> Mode {
        self.fault = Some(reason);
        Mode::Fault(reason)
    }
}

/// N independent joint controllers stepped together (thesis §4.7: joints in series).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointArray<T, const J: usize> {
    joints: [JointController<T>; J],
}

impl<T: RealField + Copy, const J: usize> JointArray<T, J> {
    /// One controller per joint, each with its own configuration.
    pub fn new(joints: [JointController<T>; J]) -> Self {
        Self { joints }
    }

    /// The controllers.
    pub fn joints(&self) -> &[JointController<T>; J] {
        &self.joints
    }

    /// Mutable access, e.g. to reset one joint.
    pub fn joints_mut(&mut self) -> &mut [JointController<T>; J] {
        &mut self.joints
    }

    /// Steps every joint with its own setpoint and measurement.
    pub fn step(
        &mut self,
        setpoints: &[Setpoint<T>; J],
        measured_rad: &[Option<T>; J],
    ) -> [JointOutput<T>; J] {
        let mut out = [JointOutput::off(); J];
        for ((o, joint), (sp, m)) in out
            .iter_mut()
            .zip(self.joints.iter_mut())
            .zip(setpoints.iter().zip(measured_rad.iter()))
        {
            *o = joint.step(*sp, *m);
        }
        out
    }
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

/// The law inside a joint controller (flat dispatch, no trait).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Law<T> {
    Dismc(Dismc<T, 1, 1>),
    Pid(Pid<T>),
}

impl<T: RealField + Copy> Law<T> {
    fn step(&mut self, theta: T, r_now: T, r_next: T) -> Option<T> {
        match self {
            Self::Dismc(l) => l
                .step(
                    &Vector1::new(theta),
                    &Vector1::new(r_now),
                    &Vector1::new(r_next),
                )
                .ok()
                .map(|s| s.u.x),
            Self::Pid(l) => l.step(theta, r_now, r_next),
        }
    }
    fn applied(&mut self, applied: T, limited: T) {
        match self {
            Self::Dismc(l) => l.applied(&Vector1::new(applied), &Vector1::new(limited)),
            Self::Pid(l) => l.applied(limited),
        }
    }
    fn hold(&mut self) {
        match self {
            Self::Dismc(l) => l.hold(),
            Self::Pid(l) => l.hold(),
        }
    }
    fn reset(&mut self) {
        match self {
            Self::Dismc(l) => l.reset(),
            Self::Pid(l) => l.reset(),
        }
    }
    /// η for the DISMC, 0 for the PID.
    fn eta(&self) -> T {
        match self {
            Self::Dismc(l) => l.eta().x,
            Self::Pid(_) => T::zero(),
        }
    }
    /// d̂ for the DISMC, 0 for the PID.
    fn d_hat(&self) -> T {
        match self {
            Self::Dismc(l) => l.d_hat().x,
            Self::Pid(_) => T::zero(),
        }
    }
}
