//! Joint angles from 5-DOF sensor axes.

use proptest::prelude::*;
use smartjoint_hw::aurora::geometry::*;

#[test]
fn thirty_degrees_from_the_notes_example() {
    let base = axis([1.0, 0.0, 0.0, 0.0]).expect("unit");
    let half = 15f64.to_radians();
    let tip = axis([half.cos(), half.sin(), 0.0, 0.0]).expect("unit");
    let a = calibrate_joint_axis(base, tip).expect("bent");
    assert!((bend_angle(base, tip, a).expect("in plane") - 30f64.to_radians()).abs() < 1e-12);
    // Roll about the tip's own axis changes nothing.
    let roll = 77f64.to_radians();
    let q_roll = [(roll / 2.0).cos(), 0.0, 0.0, (roll / 2.0).sin()];
    let q_tip = [half.cos(), half.sin(), 0.0, 0.0];
    // q_tip ∘ q_roll: roll first about the sensor's z.
    let q = [
        q_tip[0] * q_roll[0] - q_tip[3] * q_roll[3],
        q_tip[1] * q_roll[0] + q_tip[2] * q_roll[3],
        q_tip[2] * q_roll[0] - q_tip[1] * q_roll[3],
        q_tip[3] * q_roll[0] + q_tip[0] * q_roll[3],
    ];
    let tip_rolled = axis(q).expect("unit");
    assert!(
        (bend_angle(base, tip_rolled, a).expect("in plane") - 30f64.to_radians()).abs() < 1e-12
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    /// The emulator's encoding (zero-roll quaternion of a rotated axis) and the
    /// driver's decoding give back the bend, signed, whatever the base pose.
    #[test]
    fn bend_round_trips_through_quaternions(
        base in proptest::array::uniform3(-1.0f64..1.0),
        perpendicular_seed in proptest::array::uniform3(-1.0f64..1.0),
        bend in -1.5f64..2.5,
    ) {
        let n = (base[0] * base[0] + base[1] * base[1] + base[2] * base[2]).sqrt();
        prop_assume!(n > 0.1);
        let d_b = base.map(|v| v / n);
        // A joint axis ⟂ d_b.
        let s = perpendicular_seed;
        let dot = s[0] * d_b[0] + s[1] * d_b[1] + s[2] * d_b[2];
        let k = [s[0] - dot * d_b[0], s[1] - dot * d_b[1], s[2] - dot * d_b[2]];
        let kn = (k[0] * k[0] + k[1] * k[1] + k[2] * k[2]).sqrt();
        prop_assume!(kn > 0.1);
        let k = k.map(|v| v / kn);
        let d_t = rotate(d_b, k, bend);
        let qb = quaternion_for_axis(d_b);
        let qt = quaternion_for_axis(d_t);
        let (ab, at) = (axis(qb).expect("unit"), axis(qt).expect("unit"));
        let got = bend_angle(ab, at, k).expect("in plane");
        prop_assert!((got - bend).abs() < 1e-9, "{} vs {}", got, bend);
    }
}

#[test]
fn degenerate_inputs_are_refused() {
    assert_eq!(axis([0.0, 0.0, 0.0, 0.0]), None);
    assert_eq!(axis([f64::NAN, 0.0, 0.0, 0.0]), None);
    assert_eq!(calibrate_joint_axis([0.0, 0.0, 1.0], [0.0, 0.0, 1.0]), None);
}

/// A random unit quaternion from three uniforms (Shoemake).
fn random_rotation(u: [f64; 3]) -> Quat {
    let (a, b) = ((1.0 - u[0]).sqrt(), u[0].sqrt());
    let (t1, t2) = (std::f64::consts::TAU * u[1], std::f64::consts::TAU * u[2]);
    [b * t2.cos(), a * t1.sin(), a * t1.cos(), b * t2.sin()]
}

fn unit3(v: [f64; 3]) -> Option<[f64; 3]> {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    (n > 0.2).then(|| v.map(|c| c / n))
}

/// A small deterministic generator (splitmix64) of uniform numbers in [0, 1).
fn splitmix(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed;
    move || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The coils' quaternions for a joint bent by `theta` about `k` (setup
/// frame), the setup turned by `mount`; coils with their own mountings.
fn coils(mount: Quat, k: [f64; 3], base_coil: Quat, tip_coil: Quat, theta: f64) -> (Quat, Quat) {
    (
        quat_mul(mount, base_coil),
        quat_mul(mount, quat_mul(quat_about(k, theta), tip_coil)),
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    /// Any orientation of the whole setup, any roll of either coil, a tip coil
    /// tilted up to 60° out of the bending plane: the projected bend, less its
    /// straight-joint value, is the joint's bend.
    #[test]
    fn the_bend_is_invariant_under_rotations_of_the_setup(
        mount in proptest::array::uniform3(0.0f64..1.0),
        base_coil in proptest::array::uniform3(0.0f64..1.0),
        k_seed in proptest::array::uniform3(-1.0f64..1.0),
        tilt in -1.0f64..1.0,
        roll in 0.0f64..6.3,
        theta in -1.5f64..2.5,
    ) {
        let k = unit3(k_seed);
        prop_assume!(k.is_some());
        let k = k.expect("checked");
        let mount = random_rotation(mount);
        let base_coil = random_rotation(base_coil);
        prop_assume!(bend_angle(axis(base_coil).expect("unit"), [0.0, 0.0, 1.0], k).is_some());
        // The tip coil: the base coil's pose, tilted about an in-plane direction, rolled.
        let in_plane = {
            let d = axis(base_coil).expect("unit");
            let along = d[0] * k[0] + d[1] * k[1] + d[2] * k[2];
            unit3([0, 1, 2].map(|i| d[i] - along * k[i]))
        };
        prop_assume!(in_plane.is_some());
        let p = in_plane.expect("checked");
        let side = [k[1] * p[2] - k[2] * p[1], k[2] * p[0] - k[0] * p[2], k[0] * p[1] - k[1] * p[0]];
        let tip_coil = quat_mul(quat_about(side, tilt), quat_mul(base_coil, quat_about([0.0, 0.0, 1.0], roll)));
        let k_tracker = rotate_by(mount, k);
        let measure = |th: f64| {
            let (qb, qt) = coils(mount, k, base_coil, tip_coil, th);
            bend_angle(axis(qb).expect("unit"), axis(qt).expect("unit"), k_tracker)
        };
        let (zero, bent) = (measure(0.0), measure(theta));
        prop_assume!(zero.is_some() && bent.is_some());
        let got = bent.expect("checked") - zero.expect("checked");
        // Wrapped to (−π, π]: the straight offset can be anything.
        let err = (got - theta + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
        prop_assert!(err.abs() < 1e-9, "{} vs {}", got, theta);
    }

    /// A sweep 0 → 50° → 0 of a setup at any orientation: the fit finds the
    /// joint axis (exactly without noise; within 2.5° with 0.3° coil noise).
    #[test]
    fn the_fit_finds_the_axis_of_a_setup_at_any_orientation(
        mount in proptest::array::uniform3(0.0f64..1.0),
        tilt in -0.5f64..0.5,
        noise_seed in 0u64..1000,
    ) {
        let mount = random_rotation(mount);
        let k = [1.0, 0.0, 0.0];
        let base_coil = quaternion_for_axis([0.0, 0.0, 1.0]);
        let tip_coil = quat_mul(quat_about([0.0, 1.0, 0.0], tilt), base_coil);
        let bends: Vec<f64> = (0..=100)
            .map(|i| 50f64.to_radians() * (std::f64::consts::PI * i as f64 / 100.0).sin())
            .collect();
        let truth = rotate_by(mount, k);
        for noise_deg in [0.0f64, 0.3] {
            let mut uniform = splitmix(noise_seed);
            let mut noise = || (uniform() - 0.5) * 2.0 * noise_deg.to_radians();
            let samples: Vec<_> = bends
                .iter()
                .map(|&th| {
                    let (qb, qt) = coils(mount, k, base_coil, tip_coil, th);
                    let jitter = |q: Quat, n: &mut dyn FnMut() -> f64| {
                        quat_mul(quat_about([1.0, 0.0, 0.0], n()), quat_mul(quat_about([0.0, 1.0, 0.0], n()), q))
                    };
                    (axis(jitter(qb, &mut noise)).expect("unit"), axis(jitter(qt, &mut noise)).expect("unit"))
                })
                .collect();
            let fit = fit_joint_axis(&samples).expect("a fit");
            let err_deg = angle_between(fit.axis, truth).to_degrees();
            // A 50° arc pins the normal least about its chord: 0.3° of noise moves it
            // up to ≈ 2°, which changes a bend measured from in-plane coils by < 0.1 %.
            let bound = if noise_deg == 0.0 { 1e-6 } else { 2.5 };
            prop_assert!(err_deg < bound, "noise {}°: axis off by {}°", noise_deg, err_deg);
            prop_assert!((fit.max_bend_deg - 50.0).abs() < 1.0 + 3.0 * noise_deg, "{}", fit.max_bend_deg);
        }
    }
}

#[test]
fn a_sweep_that_cannot_give_an_axis_says_why() {
    let z = [0.0, 0.0, 1.0];
    let still: Vec<_> = (0..20).map(|_| (z, z)).collect();
    assert!(matches!(
        fit_joint_axis(&still),
        Err(AxisFitError::TooLittleBend(_))
    ));
    assert!(matches!(
        fit_joint_axis(&still[..5]),
        Err(AxisFitError::TooFewSamples(5))
    ));
    let moving: Vec<_> = (0..20)
        .map(|i| {
            let b = rotate(z, [1.0, 0.0, 0.0], 0.01 * i as f64);
            (b, rotate(b, [1.0, 0.0, 0.0], 0.05 * i as f64))
        })
        .collect();
    assert!(matches!(
        fit_joint_axis(&moving),
        Err(AxisFitError::BaseMoved(_))
    ));
    // NaN axes are skipped, not fitted.
    let nan: Vec<_> = (0..20).map(|_| ([f64::NAN; 3], z)).collect();
    assert!(matches!(
        fit_joint_axis(&nan),
        Err(AxisFitError::TooFewSamples(0))
    ));
}

/// Normal coil noise of the Aurora's class (σ = 0.3° per coil and axis, as
/// the virtual bench emulates): over a 10 s sweep (201 samples) single
/// samples of a still base differ by more than 1°, which is not motion, and
/// the first sample alone misplaces the straight joint by up to ≈ 1°. The
/// fit smooths both: no sweep of ten seeds is refused, the zero offset is
/// within 0.25° of the truth. A base that really slips by 2° mid-sweep is
/// still refused.
#[test]
fn coil_noise_is_not_base_motion_and_does_not_move_the_zero() {
    let k = [1.0, 0.0, 0.0];
    let base_coil = quaternion_for_axis([0.0, 0.0, 1.0]);
    let tip_coil = base_coil;
    let mount = random_rotation([0.3, 0.6, 0.9]);
    let sweep = |seed: u64, slip_rad: f64| {
        // Box–Muller on splitmix64: a deterministic normal noise.
        let mut uniform = splitmix(seed);
        let mut normal = move || {
            let (u1, u2) = (uniform().max(1e-300), uniform());
            (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos() * 0.3f64.to_radians()
        };
        (0..=200)
            .map(|i| {
                // Straight for the first 0.6 s, then 0 → 40° → 0.
                let th = if i < 12 {
                    0.0
                } else {
                    40f64.to_radians() * (std::f64::consts::PI * (i - 12) as f64 / 188.0).sin()
                };
                // The slip turns the whole setup about an axis ⟂ the base coil.
                let slip = if i > 100 { slip_rad } else { 0.0 };
                let m = quat_mul(mount, quat_about([0.0, 1.0, 0.0], slip));
                let (qb, qt) = coils(m, k, base_coil, tip_coil, th);
                let mut jitter = |q: Quat| {
                    let (a, b) = (normal(), normal());
                    quat_mul(
                        quat_about([1.0, 0.0, 0.0], a),
                        quat_mul(quat_about([0.0, 1.0, 0.0], b), q),
                    )
                };
                (
                    axis(jitter(qb)).expect("unit"),
                    axis(jitter(qt)).expect("unit"),
                )
            })
            .collect::<Vec<_>>()
    };
    let mut worst_zero = 0f64;
    for seed in 0..10 {
        let fit = fit_joint_axis(&sweep(seed, 0.0)).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        worst_zero = worst_zero.max(fit.zero_rad.abs().to_degrees());
        assert!(
            fit.base_motion_deg < 0.5,
            "seed {seed}: {}",
            fit.base_motion_deg
        );
    }
    println!("worst zero offset over ten noisy sweeps: {worst_zero:.3}°");
    assert!(worst_zero < 0.25, "{worst_zero}°");
    for seed in 0..3 {
        assert!(
            matches!(
                fit_joint_axis(&sweep(seed, 2f64.to_radians())),
                Err(AxisFitError::BaseMoved(_))
            ),
            "seed {seed}: a 2° slip of the base"
        );
    }
}
