//! The discrete-time integral sliding mode control law (thesis Eq. 21–23),
//! general state-feedback form: N states, M inputs, M tracked outputs.
//!
//! λ_k = r_{k+1} − (I − G) e_k − C Φ x_k + η_k,
//! u_k = (C Γ)⁻¹ (λ_k − κ C d̂_k),
//! which with κ = 1 (the thesis) sets η_{k+1} = C (d̂_k − d_k) ≈ 0 on the
//! nominal plant. κ in [0, 1] ([`DismcConfig::with_dob_weight`]) compensates
//! part of the estimate: d̂ differences two samples, so with a quantized
//! sensor it carries a step of the quantum at every code change.

use crate::discretize::Discrete;
use crate::error::{check, ConfigError};
use crate::observer::DisturbanceObserver;
use crate::sliding::IntegralSurface;
use nalgebra::{RealField, SMatrix, SVector};

/// What the sliding state does while the applied input differs from the request.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
#[non_exhaustive]
pub enum AntiWindup {
    /// The thesis' law: η keeps integrating the unapplied input, so a long
    /// saturation or interlock wait winds it up.
    None,
    /// Back-calculation: after each sample ε is moved so that the law would
    /// have requested exactly the applied input (η re-anchored to it). The
    /// law then restarts from the present error when the input is released.
    BackCalculation,
}

/// Validated, immutable DISMC constants (the plant, C, G and what derives from them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DismcConfig<T, const N: usize, const M: usize> {
    plant: Discrete<T, N, M>,
    c: SMatrix<T, M, N>,
    g: SMatrix<T, M, M>,
    i_minus_g: SMatrix<T, M, M>,
    c_phi: SMatrix<T, M, N>,
    c_gamma: SMatrix<T, M, M>,
    c_gamma_inv: SMatrix<T, M, M>,
    dob_enabled: bool,
    dob_filter: T,
    dob_weight: T,
    anti_windup: AntiWindup,
}

impl<T: RealField + Copy, const N: usize, const M: usize> DismcConfig<T, N, M> {
    /// Builds the law for `plant` with output matrix `c` and integral gain `g`.
    ///
    /// Rejects non-finite matrices, `dob_filter` outside [0, 1) and a
    /// singular C Γ (the law inverts it).
    pub fn try_new(
        plant: Discrete<T, N, M>,
        c: SMatrix<T, M, N>,
        g: SMatrix<T, M, M>,
        dob_enabled: bool,
        dob_filter: T,
        anti_windup: AntiWindup,
    ) -> Result<Self, ConfigError> {
        check::all_finite(plant.phi.iter(), "phi")?;
        check::all_finite(plant.gamma.iter(), "gamma")?;
        check::all_finite(c.iter(), "c")?;
        check::all_finite(g.iter(), "g")?;
        check_dob_filter(dob_filter)?;
        let c_gamma = c * plant.gamma;
        let c_gamma_inv = c_gamma
            .try_inverse()
            .filter(finite)
            .ok_or(ConfigError::Singular("gamma"))?;
        Ok(Self {
            plant,
            c,
            g,
            i_minus_g: SMatrix::identity() - g,
            c_phi: c * plant.phi,
            c_gamma,
            c_gamma_inv,
            dob_enabled,
            dob_filter,
            dob_weight: T::one(),
            anti_windup,
        })
    }

    /// The same law compensating κ d̂ instead of d̂ (κ in [0, 1]; 1 is the
    /// thesis' law, 0 ignores the estimate as if the observer were off).
    pub fn with_dob_weight(self, dob_weight: T) -> Result<Self, ConfigError> {
        check_dob_weight(dob_weight)?;
        Ok(Self { dob_weight, ..self })
    }

    /// The discrete plant the law was designed on.
    pub fn plant(&self) -> &Discrete<T, N, M> {
        &self.plant
    }
}

/// The observer's low-pass β: finite, in [0, 1) (the field `dob_filter`).
pub(crate) fn check_dob_filter<T: RealField + Copy>(dob_filter: T) -> Result<T, ConfigError> {
    check::finite(dob_filter, "dob_filter")?;
    if dob_filter >= T::zero() && dob_filter < T::one() {
        Ok(dob_filter)
    } else {
        Err(ConfigError::OutOfRange {
            field: "dob_filter",
            expected: "0 <= β < 1",
        })
    }
}

/// The compensated share κ of d̂: in [0, 1] (the field `dob_weight`).
pub(crate) fn check_dob_weight<T: RealField + Copy>(dob_weight: T) -> Result<T, ConfigError> {
    check::within(
        dob_weight,
        T::zero(),
        T::one(),
        false,
        "dob_weight",
        "0 to 1",
    )
}

/// A step's result: the requested input and the internal signals behind it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DismcStep<T, const N: usize, const M: usize> {
    /// Requested input u_k (before any saturation).
    pub u: SVector<T, M>,
    /// Sliding variable η_k.
    pub eta: SVector<T, M>,
    /// Disturbance estimate d̂_k (zero when the observer is off).
    pub d_hat: SVector<T, N>,
}

/// Why a step produced no input (the controller state is left unchanged).
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum StepError {
    /// A state or reference entry is NaN or ±∞.
    NonFiniteInput,
    /// The inputs were finite but the law overflowed.
    NonFiniteOutput,
}

/// The DISMC's own state (the surface, the observer and the last request),
/// stepped against a [`DismcConfig`] it does not own: many states may share
/// one configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DismcState<T, const N: usize, const M: usize> {
    surface: IntegralSurface<T, M>,
    observer: DisturbanceObserver<T, N, M>,
    /// λ_k − η_k − C d̂_k of the last step, kept for back-calculation.
    lambda_rest: SVector<T, M>,
    requested: SVector<T, M>,
}

/// DISMC with disturbance observer: a configuration and its state in one
/// value, for those who want one ([`DismcState`] alone to share the configuration).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dismc<T, const N: usize, const M: usize> {
    cfg: DismcConfig<T, N, M>,
    state: DismcState<T, N, M>,
}

/// Whether every entry of `m` (a vector or a matrix) is finite.
fn finite<T: RealField + Copy, const R: usize, const C: usize>(m: &SMatrix<T, R, C>) -> bool {
    m.iter().all(|x| x.is_finite())
}

impl<T: RealField + Copy, const N: usize, const M: usize> Default for DismcState<T, N, M> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: RealField + Copy, const N: usize, const M: usize> DismcState<T, N, M> {
    /// A state that anchors its surface at the first step.
    pub fn new() -> Self {
        Self {
            surface: IntegralSurface::new(),
            observer: DisturbanceObserver::new(),
            lambda_rest: SVector::zeros(),
            requested: SVector::zeros(),
        }
    }

    /// Requested input for state `x` (x_k), reference `r_now` (r_k) and the
    /// next reference `r_next` (r_{k+1}) under the law `cfg`. Until
    /// [`Self::applied`] says otherwise, the request is taken as the applied input.
    #[inline]
    pub fn step(
        &mut self,
        cfg: &DismcConfig<T, N, M>,
        x: &SVector<T, N>,
        r_now: &SVector<T, M>,
        r_next: &SVector<T, M>,
    ) -> Result<DismcStep<T, N, M>, StepError> {
        // One test per vector: a chained iterator is not inlined here (measured).
        if !(finite(x) && finite(r_now) && finite(r_next)) {
            return Err(StepError::NonFiniteInput);
        }
        // Work on copies: a step that overflows must leave no trace.
        let mut surface = self.surface;
        let mut observer = self.observer;
        let e = r_now - cfg.c * x;
        let d_hat = if cfg.dob_enabled {
            observer.update(&cfg.plant, cfg.dob_filter, x)
        } else {
            SVector::zeros()
        };
        let eta = surface.advance(&cfg.g, &e);
        let lambda_rest =
            r_next - cfg.i_minus_g * e - cfg.c_phi * x - cfg.c * d_hat * cfg.dob_weight;
        let u = cfg.c_gamma_inv * (lambda_rest + eta);
        if !(finite(&u) && finite(&eta)) {
            return Err(StepError::NonFiniteOutput);
        }
        observer.record_applied(&u);
        self.surface = surface;
        self.observer = observer;
        self.lambda_rest = lambda_rest;
        self.requested = u;
        Ok(DismcStep { u, eta, d_hat })
    }

    /// Reports what became of the last request. `applied` is the input that
    /// reached the plant: the observer uses it for d̂. `limited` is the
    /// request after the plant's hard limits (saturation, a wait): with
    /// back-calculation the surface is re-anchored to it. Pass the same
    /// vector twice when there is no distinction. A non-finite entry is
    /// taken as 0 (the safe assumption: outputs off).
    #[inline]
    pub fn applied(
        &mut self,
        cfg: &DismcConfig<T, N, M>,
        applied: &SVector<T, M>,
        limited: &SVector<T, M>,
    ) {
        let finite_or_zero = |u: &SVector<T, M>| {
            if finite(u) {
                *u
            } else {
                SVector::zeros()
            }
        };
        self.observer.record_applied(&finite_or_zero(applied));
        let limited = finite_or_zero(limited);
        if cfg.anti_windup == AntiWindup::BackCalculation && limited != self.requested {
            // The η for which the law would have asked for u: C Γ u − (λ − η − C d̂).
            let eta = cfg.c_gamma * limited - self.lambda_rest;
            if finite(&eta) {
                self.surface.reanchor(&eta);
            }
        }
    }

    /// A sample without measurement: nothing was applied, the observer holds
    /// d̂ (it needs two consecutive samples again) and the surface pauses its
    /// integral, so the law resumes where it was (no bump from a re-anchor
    /// that would drop η while d̂ stays).
    pub fn hold(&mut self) {
        self.observer.record_applied(&SVector::zeros());
        self.observer.gap();
        self.surface.pause();
    }

    /// The current sliding variable η.
    pub fn eta(&self) -> SVector<T, M> {
        self.surface.eta()
    }

    /// The current disturbance estimate d̂ under `cfg` (zero when its observer is off).
    pub fn d_hat(&self, cfg: &DismcConfig<T, N, M>) -> SVector<T, N> {
        if cfg.dob_enabled {
            self.observer.estimate()
        } else {
            SVector::zeros()
        }
    }
}

impl<T: RealField + Copy, const N: usize, const M: usize> Dismc<T, N, M> {
    /// A controller that anchors its surface at the first step.
    pub fn new(cfg: DismcConfig<T, N, M>) -> Self {
        Self {
            cfg,
            state: DismcState::new(),
        }
    }

    /// The configuration.
    pub fn config(&self) -> &DismcConfig<T, N, M> {
        &self.cfg
    }

    /// The state.
    pub fn state(&self) -> &DismcState<T, N, M> {
        &self.state
    }

    /// [`DismcState::step`] on this configuration.
    #[inline]
    pub fn step(
        &mut self,
        x: &SVector<T, N>,
        r_now: &SVector<T, M>,
        r_next: &SVector<T, M>,
    ) -> Result<DismcStep<T, N, M>, StepError> {
        self.state.step(&self.cfg, x, r_now, r_next)
    }

    /// [`DismcState::applied`] on this configuration.
    #[inline]
    pub fn applied(&mut self, applied: &SVector<T, M>, limited: &SVector<T, M>) {
        self.state.applied(&self.cfg, applied, limited);
    }

    /// [`DismcState::hold`].
    pub fn hold(&mut self) {
        self.state.hold();
    }

    /// Forgets all history (as new).
    pub fn reset(&mut self) {
        self.state = DismcState::new();
    }

    /// The current sliding variable η.
    pub fn eta(&self) -> SVector<T, M> {
        self.state.eta()
    }

    /// The current disturbance estimate d̂ (zero when the observer is off).
    pub fn d_hat(&self) -> SVector<T, N> {
        self.state.d_hat(&self.cfg)
    }
}
