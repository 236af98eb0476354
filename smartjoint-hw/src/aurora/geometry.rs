//! Joint angles from 5-DOF EMT sensors.
//!
//! A 5-DOF coil measures its axis d = R(q)·ẑ; roll about it is arbitrary. The
//! bend between a base and a tip sensor is θ = atan2((d_b × d_t)·a, d_b·d_t)
//! about the joint axis a (⟂ d_b), accurate near 0 where acos is not. The
//! axis a is calibrated once at a known positive bend: a = normalize(d_b × d_t).

/// A 3-vector.
pub type Vec3 = [f64; 3];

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

/// The coil axis R(q)·ẑ of a scalar-first quaternion (normalized first).
pub fn axis(q: [f64; 4]) -> Option<Vec3> {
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

/// The joint axis from a base and tip axis at a known positive bend.
pub fn calibrate_joint_axis(base: Vec3, tip: Vec3) -> Option<Vec3> {
    let c = cross(base, tip);
    let n = norm(c);
    (n > 1e-6).then(|| c.map(|v| v / n))
}

/// Signed bend of `tip` relative to `base` about `joint_axis`, rad.
pub fn bend_angle(base: Vec3, tip: Vec3, joint_axis: Vec3) -> f64 {
    dot(cross(base, tip), joint_axis).atan2(dot(base, tip))
}

/// The "zero-roll" quaternion that turns ẑ into `d` (the emulator's choice, not NDI's).
pub fn quaternion_for_axis(d: Vec3) -> [f64; 4] {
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

/// `d` rotated by `angle` about the unit vector `k` (Rodrigues).
pub fn rotate(d: Vec3, k: Vec3, angle: f64) -> Vec3 {
    let (s, c) = angle.sin_cos();
    let kxd = cross(k, d);
    let kd = dot(k, d);
    [0, 1, 2].map(|i| d[i] * c + kxd[i] * s + k[i] * kd * (1.0 - c))
}
