//! The simulated rig: the joint's two wires, their heat balance and the
//! mechanics, integrated with a fixed internal step under a zero-order hold
//! of the controller's currents.

use crate::error::{check, ModelError};
use crate::joint::{JointMechanics, MechanicsParams, MechanicsState};
use crate::material::Material;
use crate::sensors::SensorParams;
use crate::wire::{SmaWire, SmaWireState};
use serde::{Deserialize, Serialize};
use smartjoint_core::WireParams;

/// Permanent loss of memory (thesis Fig. 18, Eq. 24): heating a wire well
/// above its stress-shifted A_f while its stress exceeds a critical value
/// reduces its recoverable strain ε_L.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DamageParams {
    /// Off by default: the thesis' scenarios run on undamaged wires.
    pub enabled: bool,
    /// "Well above": this many °C beyond A_f + |σ|/C_A.
    pub margin_above_af_c: f64,
    /// Stress above which overheating damages, Pa.
    pub critical_stress_pa: f64,
    /// Fraction of ε_L lost per second in that state, 1/s.
    pub loss_rate_per_s: f64,
}

impl DamageParams {
    /// Disabled, with 20 °C margin, 200 MPa and 2 %/s when enabled.
    pub fn off() -> Self {
        Self {
            enabled: false,
            margin_above_af_c: 20.0,
            critical_stress_pa: 200e6,
            loss_rate_per_s: 0.02,
        }
    }

    fn validate(&self) -> Result<(), ModelError> {
        check(self.margin_above_af_c, "margin_above_af_c", false)?;
        check(self.critical_stress_pa, "critical_stress_pa", true)?;
        check(self.loss_rate_per_s, "loss_rate_per_s", false)?;
        if self.loss_rate_per_s < 0.0 {
            return Err(ModelError::Parameter {
                field: "loss_rate_per_s",
                reason: "must be >= 0",
            });
        }
        Ok(())
    }
}

/// Everything that defines the simulated plant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantParams {
    /// Thesis Table 1 (both wires, thesis §2.4.1).
    pub wire: WireParams<f64>,
    /// Full-model material constants.
    pub material: Material,
    /// Joint mechanics.
    pub joint: MechanicsParams,
    /// Sensors.
    pub sensors: SensorParams,
    /// Optional damage.
    pub damage: DamageParams,
    /// Internal integration step, s.
    pub internal_step_s: f64,
}

impl PlantParams {
    /// The calibrated joint of the thesis (see the crate docs for the
    /// calibration); frozen: never changed to improve a controller result.
    pub fn thesis_joint() -> Self {
        Self {
            wire: WireParams::thesis_table1(),
            material: Material {
                reorientation_start_pa: CALIBRATED_REORIENTATION_START_PA,
                reorientation_finish_pa: CALIBRATED_REORIENTATION_FINISH_PA,
                ..Material::spec_default()
            },
            joint: MechanicsParams {
                trained_bend_rad: 60f64.to_radians(),
                backbone_stiffness_nm_rad: CALIBRATED_BACKBONE_NM_RAD,
                heat_exchange_w_c: CALIBRATED_HEAT_EXCHANGE_W_C,
                external_moment_nm: 0.0,
                hard_stop_rad: None,
                reset_trained_bend_rad: CALIBRATED_RESET_TRAINED_BEND_RAD,
                lower_stop_rad: Some(0.0),
                resetting_wire: true,
            },
            sensors: SensorParams::thesis(),
            damage: DamageParams::off(),
            internal_step_s: 1e-3,
        }
    }

    /// The single-wire bench of thesis §3.5: SMA_B alone against the
    /// setup's small mechanical resistance.
    pub fn thesis_single_wire() -> Self {
        Self::thesis_joint().single_wire_bench()
    }

    /// The same wires on the single-wire bench of thesis §3.5: SMA_B alone
    /// against the setup's resistance (no SMA_R, no exchange, no stops).
    pub fn single_wire_bench(mut self) -> Self {
        self.joint.resetting_wire = false;
        self.joint.reset_trained_bend_rad = 0.0;
        self.joint.lower_stop_rad = None;
        self.joint.hard_stop_rad = None;
        self.joint.backbone_stiffness_nm_rad = CALIBRATED_SETUP_NM_RAD;
        self.joint.heat_exchange_w_c = 0.0;
        self
    }

    /// Checks every part; the error names the field.
    pub fn validate(&self) -> Result<(), ModelError> {
        self.wire.validate()?;
        self.material.validate(&self.wire)?;
        self.joint.validate()?;
        self.sensors.validate()?;
        self.damage.validate()?;
        check(self.internal_step_s, "internal_step_s", true)?;
        // Below 0.1 ms a thesis run takes hours; above 10 ms the kinetics step over the transformation.
        if !(1e-4..=0.01).contains(&self.internal_step_s) {
            return Err(ModelError::Parameter {
                field: "internal_step_s",
                reason: "must be 1e-4 to 0.01 s",
            });
        }
        Ok(())
    }
}

/// Reorientation start stress σ_s^cr, Pa (calibrated to thesis Fig. 11: the
/// bend holds while SMA_B cools, and SMA_R straightens the joint).
pub const CALIBRATED_REORIENTATION_START_PA: f64 = 50e6;
/// Reorientation finish stress σ_f^cr, Pa (Brinson's 70 MPa band above σ_s^cr).
pub const CALIBRATED_REORIENTATION_FINISH_PA: f64 = 120e6;
/// Backbone spring of the joint, N·m/rad (calibrated to thesis Fig. 11).
pub const CALIBRATED_BACKBONE_NM_RAD: f64 = 1.0e-3;
/// Setup resistance of the single-wire bench, N·m/rad (calibrated to thesis Fig. 7).
pub const CALIBRATED_SETUP_NM_RAD: f64 = 1.0e-3;
/// Conductance between the two wires, W/°C (thesis Fig. 14; bounded by
/// conduction through the air between them, see
/// [`crate::calibration::air_conductance_w_c`]).
pub const CALIBRATED_HEAT_EXCHANGE_W_C: f64 = 1.0e-3;
/// SMA_R's trained shape θ_R*, rad: 2° past straight, i.e. SMA_R mounted with
/// a 0.11 % pre-strain (ε_R0 of the antagonistic kinematics,
/// ε_R = ε_R0 + θ d/(2 l_c)), against the straight stop of the links; fitted
/// to thesis Fig. 11/13 (the reset reaches straight).
pub const CALIBRATED_RESET_TRAINED_BEND_RAD: f64 = -2.0 * std::f64::consts::PI / 180.0;

/// The simulated rig of one joint.
#[derive(Debug, Clone)]
pub struct Rig {
    params: PlantParams,
    joint: JointMechanics,
    state: MechanicsState,
    time_s: f64,
    energy_j: f64,
}

/// Everything of a [`Rig`] that [`Rig::step`] changes: a rig restored to it
/// continues exactly (bit for bit) as the rig it was taken from (the
/// experiments' reuse of recorded steps takes one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigSnapshot {
    state: MechanicsState,
    time_s: f64,
    energy_j: f64,
}

impl RigSnapshot {
    /// The same state with the joint angle moved by `delta_rad`: a fault
    /// injected into a recording, to prove a replay follows it.
    pub fn with_angle_moved_rad(mut self, delta_rad: f64) -> Self {
        self.state.theta_rad += delta_rad;
        self
    }
}

impl Rig {
    /// A rig at rest (θ = 0, both wires at ambient).
    pub fn new(params: PlantParams) -> Result<Self, ModelError> {
        params.validate()?;
        let joint = JointMechanics::new(SmaWire::new(params.wire, params.material)?, params.joint)?;
        Ok(Self {
            state: joint.rest_state(),
            params,
            joint,
            time_s: 0.0,
            energy_j: 0.0,
        })
    }

    /// The room changes under the running rig: each wire's convection
    /// coefficient h becomes `convection_w_m2_c` (W/(m²·°C); a fan switched
    /// on or off) and the ambient `ambient_c` (°C). The wires, the joint and
    /// the time are kept as they are; from here on they exchange heat with
    /// the new room. The parameters are validated as at [`Rig::new`].
    pub fn set_environment(
        &mut self,
        convection_w_m2_c: f64,
        ambient_c: f64,
    ) -> Result<(), ModelError> {
        let mut params = self.params;
        params.wire.convection_w_m2_c = convection_w_m2_c;
        params.wire.ambient_c = ambient_c;
        params.validate()?;
        self.joint =
            JointMechanics::new(SmaWire::new(params.wire, params.material)?, params.joint)?;
        self.params = params;
        Ok(())
    }

    /// Holds the currents (A) for `duration_s`, integrating with the internal
    /// step. On the single-wire bench the SMA_R output is open: whatever is
    /// asked of it, no current flows (SMA_R neither heats nor counts in the energy).
    pub fn step(
        &mut self,
        current_b_a: f64,
        current_r_a: f64,
        duration_s: f64,
    ) -> Result<(), ModelError> {
        for (i, name) in [
            (current_b_a, "SMA_B current"),
            (current_r_a, "SMA_R current"),
        ] {
            if !i.is_finite() || i < 0.0 {
                return Err(ModelError::NonFinite(name));
            }
        }
        let current_r_a = self.delivered_r_a(current_r_a);
        let dt = self.params.internal_step_s;
        let steps = (duration_s / dt).round().max(1.0) as u64;
        // Borrowed, not copied: the wire model is a few hundred bytes and this
        // runs once per controller sample.
        let joint = &self.joint;
        let wire = &joint.wire;
        let exchange = if self.params.joint.resetting_wire {
            self.params.joint.heat_exchange_w_c
        } else {
            0.0
        };
        let decay = wire.heat_decay(dt, exchange);
        for _ in 0..steps {
            let s = &self.state;
            let t_b =
                wire.heat_with_decay(&s.wire_b, current_b_a, decay, exchange, s.wire_r.temp_c);
            let t_r =
                wire.heat_with_decay(&s.wire_r, current_r_a, decay, exchange, s.wire_b.temp_c);
            self.energy_j += dt
                * (current_b_a * current_b_a * wire.resistance_ohm(s.wire_b.xi)
                    + current_r_a * current_r_a * wire.resistance_ohm(s.wire_r.xi));
            // Latent heat: the balance's kinetics run at the temperature the
            // step's transformation leaves (predicted at the committed stress),
            // and the committed temperature pays exactly for the Δξ found.
            let (xi_b, xi_r) = (s.wire_b.xi, s.wire_r.xi);
            let (lat_b, lat_r) = (
                wire.latent_temperature_c(&s.wire_b, t_b),
                wire.latent_temperature_c(&s.wire_r, t_r),
            );
            self.state = joint.balance(&self.state, lat_b, lat_r)?;
            let st = &mut self.state;
            st.wire_b.temp_c = t_b + wire.latent_rise_c(xi_b, st.wire_b.xi);
            st.wire_r.temp_c = t_r + wire.latent_rise_c(xi_r, st.wire_r.xi);
            if self.params.damage.enabled {
                damage(&self.params, &mut self.state, dt);
            }
            self.time_s += dt;
        }
        Ok(())
    }

    /// The part of the rig a step changes.
    pub fn snapshot(&self) -> RigSnapshot {
        RigSnapshot {
            state: self.state,
            time_s: self.time_s,
            energy_j: self.energy_j,
        }
    }

    /// Puts the rig where `snapshot` was taken (a rig of the same parameters).
    pub fn restore(&mut self, snapshot: &RigSnapshot) {
        self.state = snapshot.state;
        self.time_s = snapshot.time_s;
        self.energy_j = snapshot.energy_j;
    }

    /// The true joint angle, rad.
    pub fn angle_rad(&self) -> f64 {
        self.state.theta_rad
    }
    /// Both wires' true temperatures (SMA_B, SMA_R), °C.
    pub fn temperatures_c(&self) -> (f64, f64) {
        (self.state.wire_b.temp_c, self.state.wire_r.temp_c)
    }
    /// Both wires' electrical resistance now (SMA_B, SMA_R), Ω: R(ξ), linear
    /// from the martensite to the austenite value (0.8–1.0 Ω for the preset,
    /// thesis Fig. 4). What a resistance measurement on the bench would see; the
    /// virtual supply reports I·R(ξ) as its voltage readback.
    pub fn resistances_ohm(&self) -> (f64, f64) {
        let w = &self.joint.wire;
        (
            w.resistance_ohm(self.state.wire_b.xi),
            w.resistance_ohm(self.state.wire_r.xi),
        )
    }
    /// The electrical power each output would put into its wire now at
    /// these currents (SMA_B, SMA_R), W: I² R(ξ), and 0 through the open
    /// SMA_R output of the single-wire bench (as [`Rig::step`] treats it).
    /// What the supply's V·I readback gives right after the currents are set.
    pub fn output_power_w(&self, current_b_a: f64, current_r_a: f64) -> (f64, f64) {
        let (r_b, r_r) = self.resistances_ohm();
        let (current_b_a, current_r_a) = self.delivered_currents_a(current_b_a, current_r_a);
        (
            current_b_a * current_b_a * r_b,
            current_r_a * current_r_a * r_r,
        )
    }
    /// The currents that flow when these are asked of the outputs (SMA_B,
    /// SMA_R), A: as asked, but none through the open SMA_R output of the
    /// single-wire bench.
    pub fn delivered_currents_a(&self, current_b_a: f64, current_r_a: f64) -> (f64, f64) {
        (current_b_a, self.delivered_r_a(current_r_a))
    }
    /// The current that flows through the SMA_R output when `asked_a` is
    /// asked of it, A: none on the single-wire bench (an open output).
    fn delivered_r_a(&self, asked_a: f64) -> f64 {
        if self.params.joint.resetting_wire {
            asked_a
        } else {
            0.0
        }
    }
    /// The full mechanical and thermal state.
    pub fn state(&self) -> &MechanicsState {
        &self.state
    }
    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }
    /// Electrical energy delivered to both wires so far, J.
    pub fn energy_j(&self) -> f64 {
        self.energy_j
    }
    /// The parameters.
    pub fn params(&self) -> &PlantParams {
        &self.params
    }
    /// The joint mechanics.
    pub fn joint(&self) -> &JointMechanics {
        &self.joint
    }
}

/// The heat damage of one internal step of `dt` s: hot and loaded wires lose
/// recoverable strain (`params.damage`).
fn damage(params: &PlantParams, state: &mut MechanicsState, dt: f64) {
    let d = params.damage;
    let w = &params.wire;
    let hurt = |s: &mut SmaWireState| {
        let shifted_af = w.austenite_finish_c + s.stress_pa.abs() / w.stress_influence_pa_c;
        if s.temp_c > shifted_af + d.margin_above_af_c && s.stress_pa.abs() > d.critical_stress_pa {
            s.eps_l *= (1.0 - d.loss_rate_per_s * dt).max(0.0);
            let bound = s.eps_l * s.xi;
            s.eps_tr = s.eps_tr.clamp(-bound, bound);
        }
    };
    hurt(&mut state.wire_b);
    hurt(&mut state.wire_r);
}
