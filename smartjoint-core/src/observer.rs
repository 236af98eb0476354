//! The disturbance observer (thesis §3.4.2): d̂_k = x_k − Φ x_{k−1} − Γ u_{k−1}.
//!
//! u_{k−1} is the input actually applied (after saturation and arbitration),
//! so d̂ is the one-sample-delayed true lumped disturbance on the nominal
//! plant. An optional first-order low-pass d̂ ← β d̂ + (1 − β) d̂_raw trades
//! a slower estimate for less noise: d̂ differences two noisy samples.

use crate::discretize::Discrete;
use nalgebra::{RealField, SVector};

/// State of the one-step-delayed disturbance estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DisturbanceObserver<T, const N: usize, const M: usize> {
    x_prev: SVector<T, N>,
    u_prev: SVector<T, M>,
    d_hat: SVector<T, N>,
    primed: bool,
}

impl<T: RealField + Copy, const N: usize, const M: usize> Default for DisturbanceObserver<T, N, M> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: RealField + Copy, const N: usize, const M: usize> DisturbanceObserver<T, N, M> {
    /// No history yet: d̂ = 0 until two samples have been seen.
    pub fn new() -> Self {
        Self {
            x_prev: SVector::zeros(),
            u_prev: SVector::zeros(),
            d_hat: SVector::zeros(),
            primed: false,
        }
    }

    /// Takes the state x_k and returns d̂_k. `filter` is β in [0, 1).
    pub fn update(
        &mut self,
        plant: &Discrete<T, N, M>,
        filter: T,
        x: &SVector<T, N>,
    ) -> SVector<T, N> {
        if self.primed {
            let raw = x - plant.phi * self.x_prev - plant.gamma * self.u_prev;
            self.d_hat = self.d_hat * filter + raw * (T::one() - filter);
        }
        self.x_prev = *x;
        self.u_prev = SVector::zeros();
        self.primed = true;
        self.d_hat
    }

    /// Records the input applied after the last `update`.
    pub fn record_applied(&mut self, u: &SVector<T, M>) {
        self.u_prev = *u;
    }

    /// A sample was lost: the next update only re-primes and d̂ is held.
    pub fn gap(&mut self) {
        self.primed = false;
    }

    /// The current estimate d̂, in the state's unit per sample.
    pub fn estimate(&self) -> SVector<T, N> {
        self.d_hat
    }
}
