//! Joint angles from 5-DOF EMT sensors, in 3-D.
//!
//! A 5-DOF coil reports a unit quaternion q (scalar first) whose roll about
//! the coil is arbitrary; only its axis d = R(q)·ẑ is measured. A joint bends
//! about an axis a fixed to its base link, so a tip coil's axis turns about a,
//! and its component along a never changes, however the coil is mounted. The
//! bend is therefore the angle between the base and tip axes *projected on
//! the bending plane* (⟂ a): θ = atan2((p_b × p_t)·a, p_b·p_t) − θ₀, with θ₀
//! the angle the projections make when the joint is straight. No planar
//! assumption: the setup may sit at any orientation in the tracker's volume
//! and the coils may be tilted out of the plane. [`fit_joint_axis`] finds a
//! and θ₀ from a sweep (a bend and a reset).

/// A 3-vector.
pub type Vec3 = [f64; 3];
/// A rotation as a unit quaternion, scalar first (w, x, y, z), as the Aurora reports it.
pub type Quat = [f64; 4];

fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn norm(a: Vec3) -> f64 {
    dot(a, a).sqrt()
}

fn unit(a: Vec3) -> Option<Vec3> {
    let n = norm(a);
    (n.is_finite() && n > 1e-9).then(|| a.map(|v| v / n))
}

/// The coil axis R(q)·ẑ of a scalar-first quaternion (normalized first).
pub fn axis(q: Quat) -> Option<Vec3> {
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    if !(n.is_finite() && n > 1e-9) {
        return None;
    }
    let [w, x, y, z] = q.map(|c| c / n);
    Some([
        2.0 * (x * z + w * y),
        2.0 * (y * z - w * x),
        1.0 - 2.0 * (x * x + y * y),
    ])
}

/// The angle between two vectors, rad: atan2(|a × b|, a·b), accurate near 0
/// where acos is not.
pub fn angle_between(a: Vec3, b: Vec3) -> f64 {
    norm(cross(a, b)).atan2(dot(a, b))
}

/// The product a ⊗ b (b first, then a).
pub fn quat_mul(a: Quat, b: Quat) -> Quat {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}

/// The rotation by `angle` (rad) about the unit vector `k`.
pub fn quat_about(k: Vec3, angle: f64) -> Quat {
    let (s, c) = (0.5 * angle).sin_cos();
    [c, k[0] * s, k[1] * s, k[2] * s]
}

/// `v` rotated by the unit quaternion `q`.
pub fn rotate_by(q: Quat, v: Vec3) -> Vec3 {
    let u = [q[1], q[2], q[3]];
    let t = cross(u, v).map(|c| 2.0 * c);
    let ut = cross(u, t);
    [0, 1, 2].map(|i| v[i] + q[0] * t[i] + ut[i])
}

/// The joint axis from a base and tip axis at a known positive bend, both in
/// the bending plane (the one-sample calibration; see [`fit_joint_axis`]).
pub fn calibrate_joint_axis(base: Vec3, tip: Vec3) -> Option<Vec3> {
    let c = cross(base, tip);
    let n = norm(c);
    (n > 1e-6).then(|| c.map(|v| v / n))
}

/// Signed angle from `base` to `tip` about `joint_axis` (unit), rad, both
/// projected on the plane ⟂ `joint_axis` first. `None` when either
/// projection vanishes: a coil along the joint axis cannot see the bend.
pub fn bend_angle(base: Vec3, tip: Vec3, joint_axis: Vec3) -> Option<f64> {
    let project = |d: Vec3| {
        let along = dot(d, joint_axis);
        [0, 1, 2].map(|i| d[i] - along * joint_axis[i])
    };
    let (p_b, p_t) = (project(base), project(tip));
    // sin 1° of a unit axis: below that the direction in the plane is noise.
    if norm(p_b) < 0.017 || norm(p_t) < 0.017 {
        return None;
    }
    Some(dot(cross(p_b, p_t), joint_axis).atan2(dot(p_b, p_t)))
}

/// `d` rotated by `angle` about the unit vector `k` (Rodrigues).
pub fn rotate(d: Vec3, k: Vec3, angle: f64) -> Vec3 {
    let (s, c) = angle.sin_cos();
    let kxd = cross(k, d);
    let kd = dot(k, d);
    [0, 1, 2].map(|i| d[i] * c + kxd[i] * s + k[i] * kd * (1.0 - c))
}

/// The "zero-roll" quaternion that turns ẑ into `d` (the emulator's choice, not NDI's).
pub fn quaternion_for_axis(d: Vec3) -> Quat {
    let n = norm(d);
    let d = d.map(|v| v / n);
    let z = [0.0, 0.0, 1.0];
    let c = cross(z, d);
    let s = norm(c);
    let cos = dot(z, d);
    if s < 1e-12 {
        return if cos > 0.0 {
            [1.0, 0.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0, 0.0]
        };
    }
    let angle = s.atan2(cos);
    let (sh, ch) = (0.5 * angle).sin_cos();
    [ch, c[0] / s * sh, c[1] / s * sh, c[2] / s * sh]
}

/// The joint axis and straight-joint offset fitted to a sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisFit {
    /// The joint axis in tracker coordinates (unit; a positive bend turns the tip about it).
    pub axis: Vec3,
    /// The bend the projections show with the joint straight (the median of
    /// the leading samples before the tip moves, three to five; the first
    /// sample's if fewer), rad.
    pub zero_rad: f64,
    /// RMS distance of the tip's axis from the fitted circle's plane, as an angle, °.
    pub plane_rms_deg: f64,
    /// Largest bend of the sweep, °.
    pub max_bend_deg: f64,
    /// Largest motion of the base coil during the sweep (means of ten
    /// consecutive samples, so coil noise does not count as motion), °.
    pub base_motion_deg: f64,
    /// Samples used.
    pub samples: usize,
}

/// Why a sweep does not give an axis.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum AxisFitError {
    /// Fewer than 10 samples in which both coils were seen.
    #[error("{0} usable samples (both coils seen); at least 10 are needed")]
    TooFewSamples(usize),
    /// The tip did not turn far enough for its circle to have a plane.
    #[error("the joint bent only {0:.1}° during the sweep; at least 10° is needed")]
    TooLittleBend(f64),
    /// The base coil moved: the axis is fixed to the base link, which must stay still.
    #[error("the base coil moved {0:.1}° during the sweep; clamp the base link (at most 1°)")]
    BaseMoved(f64),
    /// The tip turned about (almost) its own coil axis, which a 5-DOF coil cannot see.
    #[error("the tip coil lies along the joint axis; mount it across the bending plane")]
    CoilAlongAxis,
}

/// Samples averaged when looking for motion of the base coil.
const SMOOTH: usize = 10;

/// The most leading samples whose median bend is the straight joint's (the
/// joint does not move before its wire reaches A_s: ≥ 0.25 s, 5 samples of
/// 50 ms, after switch-on at the sweep's largest current, 1.5 A).
const ZERO_SAMPLES: usize = 5;

/// A leading sample whose tip axis is farther than this from the first
/// sample's has moved: ≈ 3.5σ of the difference of two samples with an
/// Aurora's 0.3° coil noise, rad.
const STILL: f64 = 1.5 * std::f64::consts::PI / 180.0;

/// Fits the joint axis to `(base, tip)` coil axes sampled while the joint
/// bends from straight (the first sample) in the positive direction and
/// back. The tip's axis turns about the joint axis, so it traces a circle
/// whose plane is ⟂ the axis: the axis is the direction of least spread of
/// the tip's axes (smallest eigenvector of their covariance, Jacobi), its
/// sign the one that makes the sweep's bend positive.
pub fn fit_joint_axis(samples: &[(Vec3, Vec3)]) -> Result<AxisFit, AxisFitError> {
    let usable: Vec<(Vec3, Vec3)> = samples
        .iter()
        .filter_map(|&(b, t)| Some((unit(b)?, unit(t)?)))
        .collect();
    if usable.len() < 10 {
        return Err(AxisFitError::TooFewSamples(usable.len()));
    }
    let (b0, t0) = usable[0];
    // Coil noise (≈ 0.3° per sample on an Aurora) is not motion: compare
    // means of SMOOTH consecutive samples, which a real slip still moves.
    let window_mean = |w: &[(Vec3, Vec3)]| {
        unit([0, 1, 2].map(|i| w.iter().map(|s| s.0[i]).sum::<f64>())).unwrap_or(b0)
    };
    let mut windows = usable.windows(SMOOTH).map(window_mean);
    let first_window = windows.next().unwrap_or(b0);
    let base_motion = windows
        .map(|b| angle_between(first_window, b))
        .fold(0.0, f64::max);
    if base_motion > 1f64.to_radians() {
        return Err(AxisFitError::BaseMoved(base_motion.to_degrees()));
    }
    let spread = usable
        .iter()
        .map(|&(_, t)| angle_between(t0, t))
        .fold(0.0, f64::max);
    if spread < 10f64.to_radians() {
        return Err(AxisFitError::TooLittleBend(spread.to_degrees()));
    }
    let n = usable.len() as f64;
    let mean = [0, 1, 2].map(|i| usable.iter().map(|s| s.1[i]).sum::<f64>() / n);
    let mut cov = [[0.0; 3]; 3];
    for &(_, t) in &usable {
        let d = [0, 1, 2].map(|i| t[i] - mean[i]);
        for (i, row) in cov.iter_mut().enumerate() {
            for (j, c) in row.iter_mut().enumerate() {
                *c += d[i] * d[j] / n;
            }
        }
    }
    let (values, vectors) = jacobi_eigen(cov);
    let smallest = (0..3)
        .min_by(|&i, &j| values[i].total_cmp(&values[j]))
        .unwrap_or(0);
    let mut a = unit([0, 1, 2].map(|r| vectors[r][smallest])).ok_or(AxisFitError::CoilAlongAxis)?;
    // The bend from the first sample to the farthest one is positive.
    let far = usable
        .iter()
        .max_by(|x, y| angle_between(t0, x.1).total_cmp(&angle_between(t0, y.1)))
        .map_or(t0, |s| s.1);
    if dot(cross(t0, far), a) < 0.0 {
        a = a.map(|v| -v);
    }
    // The straight joint: the median bend of the leading samples whose tip
    // is still within STILL of the first one, at most ZERO_SAMPLES (one
    // sample's noise would offset every later reading by it).
    let mut first_bends = usable
        .iter()
        .take(ZERO_SAMPLES)
        .take_while(|&&(_, t)| angle_between(t0, t) <= STILL)
        .map(|&(b, t)| bend_angle(b, t, a))
        .collect::<Option<Vec<f64>>>()
        .ok_or(AxisFitError::CoilAlongAxis)?;
    // Fewer than three still samples: a sweep that moves at once; its first.
    let first_bend = first_bends.first().copied();
    first_bends.sort_by(f64::total_cmp);
    let zero = if first_bends.len() >= 3 {
        first_bends.get(first_bends.len() / 2).copied()
    } else {
        first_bend
    }
    .ok_or(AxisFitError::CoilAlongAxis)?;
    let plane_rms = (usable
        .iter()
        .map(|&(_, t)| {
            let off = dot([0, 1, 2].map(|i| t[i] - mean[i]), a);
            off * off
        })
        .sum::<f64>()
        / n)
        .sqrt();
    let max_bend = usable
        .iter()
        .filter_map(|&(b, t)| bend_angle(b, t, a))
        .map(|th| (th - zero).abs())
        .fold(0.0, f64::max);
    Ok(AxisFit {
        axis: a,
        zero_rad: zero,
        plane_rms_deg: plane_rms.asin().to_degrees(),
        max_bend_deg: max_bend.to_degrees(),
        base_motion_deg: base_motion.to_degrees(),
        samples: usable.len(),
    })
}

/// Eigenvalues and eigenvectors (columns) of a symmetric 3×3 matrix, by
/// cyclic Jacobi rotations (converges in a few sweeps for 3×3).
fn jacobi_eigen(mut m: [[f64; 3]; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _ in 0..50 {
        let off = m[0][1].abs() + m[0][2].abs() + m[1][2].abs();
        if off < 1e-300 {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if m[p][q].abs() < 1e-300 {
                continue;
            }
            let theta = (m[q][q] - m[p][p]) / (2.0 * m[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            // m ← Jᵀ m J: columns p, q, then rows p, q.
            for row in &mut m {
                let (mkp, mkq) = (row[p], row[q]);
                row[p] = c * mkp - s * mkq;
                row[q] = s * mkp + c * mkq;
            }
            let (row_p, row_q) = (m[p], m[q]);
            for k in 0..3 {
                m[p][k] = c * row_p[k] - s * row_q[k];
                m[q][k] = s * row_p[k] + c * row_q[k];
            }
            for row in &mut v {
                let (vp, vq) = (row[p], row[q]);
                row[p] = c * vp - s * vq;
                row[q] = s * vp + c * vq;
            }
        }
    }
    ([m[0][0], m[1][1], m[2][2]], v)
}

#[cfg(test)]
mod tests {
    use super::jacobi_eigen;

    #[test]
    fn jacobi_diagonalises_a_symmetric_matrix() {
        let m = [[4.0, 1.0, -2.0], [1.0, 2.0, 0.5], [-2.0, 0.5, 3.0]];
        let (values, vectors) = jacobi_eigen(m);
        for k in 0..3 {
            for i in 0..3 {
                let mv: f64 = (0..3).map(|j| m[i][j] * vectors[j][k]).sum();
                assert!(
                    (mv - values[k] * vectors[i][k]).abs() < 1e-12,
                    "column {k} row {i}: {mv}"
                );
            }
        }
    }
}
