//! The validated configuration of one joint: the wire, the controller's
//! parameters and every constant derived from them once (Φ, Γ, the law's
//! gains, the thermal estimator, the arbiter's limits, sample counts).

use crate::arbiter::ArbiterLimits;
use crate::cooling::relax_per_sample;
use crate::discretize::zoh;
use crate::dismc::DismcConfig;
use crate::error::{check, ConfigError};
use crate::pid::PidConfig;
use crate::plant::LinearizedPlant;
use crate::thermal::{ThermalBound, ThermalModel};
use crate::tuning::{ControlLaw, ControllerParams};
use crate::wire::WireParams;
use nalgebra::{RealField, SMatrix};

/// Validated configuration of one joint with every derived constant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointConfig<T> {
    pub(crate) wire: WireParams<T>,
    pub(crate) params: ControllerParams<T>,
    pub(crate) plant: LinearizedPlant<T>,
    pub(crate) dismc: DismcConfig<T, 1, 1>,
    pub(crate) pid: Option<PidConfig<T>>,
    pub(crate) thermal: ThermalModel<T>,
    pub(crate) thermal_bound: Option<ThermalBound<T>>,
    pub(crate) limits: ArbiterLimits<T>,
    pub(crate) stall_samples: u32,
    pub(crate) unreachable_samples: Option<u32>,
    /// The feed-forward's horizon, samples, and e^{−τ/τ_th} over it.
    pub(crate) feed_forward: Option<(u32, T)>,
    /// With `latent_stroke_rad`: ΔH/c_p per rad of stroke (°C/rad) and ΔH/c_p (°C).
    pub(crate) latent: Option<(T, T)>,
    /// With `cooling_tracking`: the factor's excess kept per sample without
    /// evidence (1 without).
    pub(crate) cooling_relax_per_sample: T,
}

impl<T: RealField + Copy> JointConfig<T> {
    /// Validates both parameter sets and derives Φ, Γ, the law and the estimator.
    pub fn try_new(wire: WireParams<T>, params: ControllerParams<T>) -> Result<Self, ConfigError> {
        wire.validate()?;
        params.validate(&wire)?;
        let plant = LinearizedPlant::from_valid_wire(&wire, params.gain_form)?
            .with_latent_heat(&wire, params.latent_heat_j_kg);
        check::normal(
            plant.input_gain_rad_s_a2,
            "input gain B, rad/(s·A²)",
            "latent_heat_j_kg and the [wire] fields",
        )?;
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
        )?
        .with_dob_weight(params.dob_weight)?;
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
        let unreachable_samples = match params.unreachable_time_s {
            Some(t) => {
                let n = (t / params.sample_period_s).ceil();
                check::within(
                    n,
                    T::one(),
                    crate::c(1e6),
                    false,
                    "unreachable_time_s",
                    "1 to 1e6 samples",
                )?;
                Some(nalgebra::try_convert::<T, f64>(n).unwrap_or(1.0) as u32)
            }
            None => None,
        };
        let thermal = ThermalModel::from_valid_wire(&wire, params.sample_period_s)?;
        let feed_forward = params.feed_forward_s.map(|h| {
            // Validated: one sample period to 20 s, so 1 to 4e5 samples.
            let n = (h / params.sample_period_s).round().max(T::one());
            let samples = nalgebra::try_convert::<T, f64>(n).unwrap_or(1.0) as u32;
            (samples, (-thermal.e_folds_per_sample * n).exp())
        });
        let latent = params
            .latent_stroke_rad
            .filter(|_| params.latent_heat_j_kg > T::zero())
            .map(|stroke| {
                let whole_c = params.latent_heat_j_kg / wire.specific_heat_j_kg_c;
                (whole_c / stroke, whole_c)
            });
        let cooling_relax_per_sample = params
            .cooling_tracking
            .map_or(T::one(), |t| relax_per_sample(&t, params.sample_period_s));
        let thermal_bound = params
            .thermal_uncertainty
            .map(|u| ThermalBound::try_new(&wire, params.sample_period_s, &u))
            .transpose()?;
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
            thermal_bound,
            limits: ArbiterLimits {
                max_current_a: params.max_current_a,
                deadband_a2: params.deadband_a2,
                switch_threshold_a2: params.switch_threshold_a2,
                interlock_threshold_c: params.interlock_threshold_c,
                max_temperature_c: params.max_temperature_c,
            },
            stall_samples,
            unreachable_samples,
            feed_forward,
            latent,
            cooling_relax_per_sample,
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
    /// The upper-bound estimator the T_max cap acts on (`thermal_uncertainty`).
    pub fn thermal_bound(&self) -> Option<&ThermalBound<T>> {
        self.thermal_bound.as_ref()
    }
    /// The sample period τ the whole configuration is discretized for, s.
    pub fn sample_period_s(&self) -> T {
        self.params.sample_period_s
    }
    /// The nominal model's input gain Γ = B τ, rad per A² held one sample
    /// (θ⁺ = θ + Γ u).
    pub fn gamma_rad_per_a2(&self) -> T {
        self.dismc.plant().gamma.x
    }
    /// Stall window in samples.
    pub fn stall_samples(&self) -> u32 {
        self.stall_samples
    }
}
