//! The law inside a joint: the DISMC or the PID baseline, flat dispatch (no trait).

use crate::dismc::DismcState;
use crate::joint_config::JointConfig;
use crate::pid::PidState;
use nalgebra::{RealField, Vector1};

/// The law's own state; its configuration is the joint's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum LawState<T> {
    Dismc(DismcState<T, 1, 1>),
    Pid(PidState<T>),
}

impl<T: RealField + Copy> LawState<T> {
    /// A fresh state for the law `cfg` configures.
    pub(super) fn new(cfg: &JointConfig<T>) -> Self {
        match cfg.pid {
            None => Self::Dismc(DismcState::new()),
            Some(_) => Self::Pid(PidState::new()),
        }
    }

    /// The request (A²) for θ (rad) and the references now and next (rad);
    /// `None` when the law overflowed. A state of the other law than `cfg`'s
    /// restarts as `cfg`'s.
    #[inline]
    pub(super) fn step(
        &mut self,
        cfg: &JointConfig<T>,
        theta: T,
        r_now: T,
        r_next: T,
    ) -> Option<T> {
        match (&mut *self, &cfg.pid) {
            (Self::Dismc(l), None) => l
                .step(
                    &cfg.dismc,
                    &Vector1::new(theta),
                    &Vector1::new(r_now),
                    &Vector1::new(r_next),
                )
                .ok()
                .map(|s| s.u.x),
            (Self::Pid(l), Some(pid)) => l.step(pid, theta, r_now, r_next),
            _ => self.restart(cfg, theta, r_now, r_next),
        }
    }

    /// A state of the other law than `cfg`'s: fresh as `cfg`'s, then its step
    /// (which now matches, so this runs once).
    #[cold]
    fn restart(&mut self, cfg: &JointConfig<T>, theta: T, r_now: T, r_next: T) -> Option<T> {
        *self = Self::new(cfg);
        self.step(cfg, theta, r_now, r_next)
    }

    /// What became of the request: applied to the plant and after the hard limits (A²).
    #[inline]
    pub(super) fn applied(&mut self, cfg: &JointConfig<T>, applied: T, limited: T) {
        match self {
            Self::Dismc(l) => l.applied(&cfg.dismc, &Vector1::new(applied), &Vector1::new(limited)),
            Self::Pid(l) => l.applied(limited),
        }
    }

    /// A sample without measurement.
    pub(super) fn hold(&mut self) {
        match self {
            Self::Dismc(l) => l.hold(),
            Self::Pid(l) => l.hold(),
        }
    }

    /// Forgets all history.
    pub(super) fn reset(&mut self) {
        match self {
            Self::Dismc(l) => *l = DismcState::new(),
            Self::Pid(l) => *l = PidState::new(),
        }
    }

    /// η for the DISMC, 0 for the PID, rad.
    pub(super) fn eta(&self) -> T {
        match self {
            Self::Dismc(l) => l.eta().x,
            Self::Pid(_) => T::zero(),
        }
    }

    /// d̂ for the DISMC, 0 for the PID, rad per sample.
    pub(super) fn d_hat(&self, cfg: &JointConfig<T>) -> T {
        match self {
            Self::Dismc(l) => l.d_hat(&cfg.dismc).x,
            Self::Pid(_) => T::zero(),
        }
    }
}
