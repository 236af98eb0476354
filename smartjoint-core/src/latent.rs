//! Latent heat booked from the motion a heated wire produces.
//!
//! Across its transformation a NiTi wire absorbs its latent heat ΔH
//! (≈ 24 kJ/kg, about 29 °C of Table 1's sensible heat), which the Joule
//! estimate of [`crate::thermal`] does not see: after a full stroke it runs
//! that much hot, and a T_max cap acting on it stops the wire short of the
//! temperature it is allowed. The angle shows how much of its stroke the
//! heated wire has produced; booking ΔH/c_p per stroke moved gives the
//! deficit of the real wire below the estimate, which then relaxes with the
//! wire's own thermal time constant (both follow the same linear heat balance).
//!
//! Only motion in the heated wire's direction beyond the farthest point of
//! its present heating counts (sensor noise and dither are not booked
//! twice), and the book closes whenever the wire is switched off: heat the
//! wire gives back when it transforms again is not observable from the
//! angle, so nothing carries over to its next heating. A blocked joint books
//! nothing. The stroke is the joint's angle over a whole transformation; a
//! wire that moves the joint less per transformation (an antagonist
//! resisting) is booked less than it absorbed, so the estimate less the
//! deficit stays above the real wire.

use nalgebra::RealField;

/// One wire's latent-heat deficit over its present heating.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LatentDeficit<T> {
    /// How far the real wire is below the Joule estimate, °C (≥ 0).
    deficit_c: T,
    /// The farthest angle of the present heating in the wire's direction, rad.
    mark_rad: Option<T>,
}

impl<T: RealField + Copy> LatentDeficit<T> {
    /// Nothing booked.
    pub(crate) fn new() -> Self {
        Self {
            deficit_c: T::zero(),
            mark_rad: None,
        }
    }

    /// The deficit, °C.
    pub(crate) fn deficit_c(&self) -> T {
        self.deficit_c
    }

    /// Books the motion of one sample: `theta` (rad, finite) measured after a
    /// sample in which the wire was `heated` or not; `toward` is +1 for a wire
    /// that increases θ (SMA_B), −1 for one that decreases it; `c_per_rad` is
    /// ΔH/c_p over the stroke, °C/rad, and `max_c` the whole ΔH/c_p.
    pub(crate) fn observe(&mut self, theta: T, heated: bool, toward: T, c_per_rad: T, max_c: T) {
        if !heated {
            return;
        }
        let along = theta * toward;
        match self.mark_rad {
            Some(mark) if along > mark => {
                self.deficit_c = (self.deficit_c + c_per_rad * (along - mark)).min(max_c);
                self.mark_rad = Some(along);
            }
            Some(_) => {}
            None => self.mark_rad = Some(along),
        }
    }

    /// Carries the deficit over one sample (`decay` = e^{−τ/τ_th}) into a
    /// sample in which the wire is `heated`; switched off, the book closes.
    pub(crate) fn advance(&mut self, heated: bool, decay: T) {
        // Below a micro-degree the deficit is nothing: dropping it keeps the
        // geometric decay out of subnormal numbers, which are slow on x86.
        if heated {
            if self.deficit_c > T::zero() {
                let d = self.deficit_c * decay;
                self.deficit_c = if d > crate::c(1e-6) { d } else { T::zero() };
            }
        } else if self.mark_rad.is_some() {
            *self = Self::new();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const C_PER_RAD: f64 = 28.9 / 1.047;

    #[test]
    fn books_only_new_ground_in_the_wires_direction() {
        let mut d = LatentDeficit::<f64>::new();
        d.observe(0.1, true, 1.0, C_PER_RAD, 28.9);
        assert_eq!(d.deficit_c(), 0.0, "the first sample only marks");
        d.observe(0.2, true, 1.0, C_PER_RAD, 28.9);
        let after = d.deficit_c();
        assert!((after - 0.1 * C_PER_RAD).abs() < 1e-12);
        // Back and forth below the mark (dither, noise): nothing more.
        d.observe(0.15, true, 1.0, C_PER_RAD, 28.9);
        d.observe(0.2, true, 1.0, C_PER_RAD, 28.9);
        assert_eq!(d.deficit_c(), after);
        // The resetting wire books motion toward smaller angles.
        let mut r = LatentDeficit::<f64>::new();
        r.observe(0.5, true, -1.0, C_PER_RAD, 28.9);
        r.observe(0.6, true, -1.0, C_PER_RAD, 28.9);
        assert_eq!(
            r.deficit_c(),
            0.0,
            "motion away from the wire is not its own"
        );
        r.observe(0.3, true, -1.0, C_PER_RAD, 28.9);
        assert!(
            (r.deficit_c() - 0.2 * C_PER_RAD).abs() < 1e-12,
            "from the mark at 0.5"
        );
    }

    #[test]
    fn relaxes_while_heated_closes_when_off_and_never_exceeds_the_latent_heat() {
        let mut d = LatentDeficit::<f64>::new();
        d.observe(0.0, true, 1.0, C_PER_RAD, 28.9);
        d.observe(3.0, true, 1.0, C_PER_RAD, 28.9);
        assert_eq!(d.deficit_c(), 28.9, "at most the whole ΔH/c_p");
        d.advance(true, 0.5);
        assert_eq!(d.deficit_c(), 14.45);
        // Unheated samples book nothing; switching off closes the book.
        d.observe(4.0, false, 1.0, C_PER_RAD, 28.9);
        assert_eq!(d.deficit_c(), 14.45);
        d.advance(false, 0.5);
        assert_eq!(d, LatentDeficit::new());
    }

    #[test]
    fn a_relaxed_deficit_ends_at_zero_never_subnormal() {
        let mut d = LatentDeficit::<f64>::new();
        d.observe(0.0, true, 1.0, C_PER_RAD, 28.9);
        d.observe(0.1, true, 1.0, C_PER_RAD, 28.9);
        // e^(−50 ms / 3.49 s) per sample, the Table 1 wire.
        for _ in 0..60_000 {
            d.advance(true, 0.985_776);
            let v = d.deficit_c();
            assert!(v == 0.0 || v >= 1e-6, "{v:e}");
        }
        assert_eq!(d.deficit_c(), 0.0);
    }
}
