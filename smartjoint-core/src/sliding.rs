//! The integral sliding surface (thesis Eq. 19–20, after Abidi, Xu & Yu 2007).
//!
//! η_k = e_k − e_0 + ε_k, ε_k = ε_{k−1} + G e_{k−1}, with e_0 the error at the
//! first sample so that η_0 = 0: there is no reaching phase. Keeping
//! η_{k+1} = 0 gives the error dynamics e_{k+1} = (I − G) e_k.

use nalgebra::{RealField, SMatrix, SVector};

/// State of the integral sliding surface for M tracked outputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntegralSurface<T, const M: usize> {
    e0: SVector<T, M>,
    integral: SVector<T, M>,
    e_prev: SVector<T, M>,
    eta: SVector<T, M>,
    started: bool,
    paused: bool,
}

impl<T: RealField + Copy, const M: usize> Default for IntegralSurface<T, M> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: RealField + Copy, const M: usize> IntegralSurface<T, M> {
    /// A surface that anchors itself at the next sample.
    pub fn new() -> Self {
        Self {
            e0: SVector::zeros(),
            integral: SVector::zeros(),
            e_prev: SVector::zeros(),
            eta: SVector::zeros(),
            started: false,
            paused: false,
        }
    }

    /// Advances to the sample with tracking error `e` (r − y) and returns η.
    pub fn advance(&mut self, g: &SMatrix<T, M, M>, e: &SVector<T, M>) -> SVector<T, M> {
        if self.started {
            if !self.paused {
                self.integral += g * self.e_prev;
            }
        } else {
            self.e0 = *e;
            self.integral = SVector::zeros();
            self.started = true;
        }
        self.paused = false;
        self.e_prev = *e;
        self.eta = e - self.e0 + self.integral;
        self.eta
    }

    /// Back-calculation: moves ε_k so that the current η becomes `eta`.
    pub fn reanchor(&mut self, eta: &SVector<T, M>) {
        self.integral += eta - self.eta;
        self.eta = *eta;
    }

    /// A sample without an error: the next sample does not integrate the
    /// stale e_{k−1}; ε and e_0 are kept, so the surface continues where it was.
    pub fn pause(&mut self) {
        self.paused = true;
    }

    /// The current η, in the output's unit (rad for the joint).
    pub fn eta(&self) -> SVector<T, M> {
        self.eta
    }
}
