//! Exact zero-order-hold discretization of a continuous LTI plant (thesis §3.3).
//!
//! x_{k+1} = Φ x_k + Γ u_k with Φ = e^{Aτ} and Γ = (∫₀^τ e^{As} ds) B.
//! Computed by scaling and squaring on the pair (Φ, Ψ = ∫ e^{As} ds):
//! a Taylor series at h = τ/2^s with ‖A h‖ ≤ 1/2, then s doublings
//! Ψ_{2h} = (I + Φ_h) Ψ_h, Φ_{2h} = Φ_h². For A = 0 this gives Φ = I and
//! Γ = B τ exactly. No allocation: everything is a stack `SMatrix`.

use crate::c;
use crate::error::{check, ConfigError};
use nalgebra::{RealField, SMatrix};

/// A discrete-time plant x_{k+1} = Φ x_k + Γ u_k.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Discrete<T, const N: usize, const M: usize> {
    /// State transition Φ = e^{Aτ}.
    pub phi: SMatrix<T, N, N>,
    /// Input matrix Γ = ∫₀^τ e^{As} ds B.
    pub gamma: SMatrix<T, N, M>,
}

/// Taylor terms at ‖A h‖ ≤ 1/2: the remainder 0.5^21/21! is far below f64 epsilon.
const TAYLOR_TERMS: u32 = 20;
/// More halvings than this means ‖A τ‖ > 2^60: not a plant anyone samples.
const MAX_HALVINGS: u32 = 60;

/// Discretizes (A, B) with a zero-order hold over `tau_s` seconds.
///
/// Errors name `a`, `b` or `tau_s` when they are not finite, `tau_s` when it
/// is not positive, `a` when ‖A τ‖ is absurdly large, and `a` or `b` when
/// Φ or Γ would overflow.
pub fn zoh<T: RealField + Copy, const N: usize, const M: usize>(
    a: &SMatrix<T, N, N>,
    b: &SMatrix<T, N, M>,
    tau_s: T,
) -> Result<Discrete<T, N, M>, ConfigError> {
    check::positive(tau_s, "tau_s")?;
    check::all_finite(a.iter(), "a")?;
    check::all_finite(b.iter(), "b")?;
    // Max absolute row sum (∞-norm) bounds the spectral radius.
    let norm = a
        .row_iter()
        .map(|r| r.iter().fold(T::zero(), |s, v| s + v.abs()))
        .fold(T::zero(), |m, v| m.max(v));
    let half: T = c(0.5);
    let mut h = tau_s;
    let mut halvings = 0;
    while norm * h > half {
        if halvings == MAX_HALVINGS {
            return Err(ConfigError::OutOfRange {
                field: "a",
                expected: "‖A‖·τ below 2^60",
            });
        }
        h *= half;
        halvings += 1;
    }
    let ah = a * h;
    let identity = SMatrix::<T, N, N>::identity();
    let mut term = identity; // (A h)^j / j!
    let mut phi = identity;
    let mut psi_series = identity; // Σ (A h)^j / (j+1)!
    for j in 1..=TAYLOR_TERMS {
        let jt: T = c(f64::from(j));
        term = term * ah / jt;
        phi += term;
        psi_series += term / (jt + T::one());
    }
    let mut psi = psi_series * h;
    for _ in 0..halvings {
        psi += phi * psi;
        phi = phi * phi;
    }
    let gamma = psi * b;
    // Finite inputs can still overflow (huge B, τ): never hand out a non-finite model.
    check::all_finite(phi.iter(), "a")?;
    check::all_finite(gamma.iter(), "b")?;
    Ok(Discrete { phi, gamma })
}
