//! Joint angles from 5-DOF sensor axes.

use proptest::prelude::*;
use smartjoint_hw::aurora::geometry::*;

#[test]
fn thirty_degrees_from_the_notes_example() {
    let base = axis([1.0, 0.0, 0.0, 0.0]).expect("unit");
    let half = 15f64.to_radians();
    let tip = axis([half.cos(), half.sin(), 0.0, 0.0]).expect("unit");
    let a = calibrate_joint_axis(base, tip).expect("bent");
    assert!((bend_angle(base, tip, a) - 30f64.to_radians()).abs() < 1e-12);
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
    assert!((bend_angle(base, tip_rolled, a) - 30f64.to_radians()).abs() < 1e-12);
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
        let got = bend_angle(ab, at, k);
        prop_assert!((got - bend).abs() < 1e-9, "{} vs {}", got, bend);
    }
}

#[test]
fn degenerate_inputs_are_refused() {
    assert_eq!(axis([0.0, 0.0, 0.0, 0.0]), None);
    assert_eq!(axis([f64::NAN, 0.0, 0.0, 0.0]), None);
    assert_eq!(calibrate_joint_axis([0.0, 0.0, 1.0], [0.0, 0.0, 1.0]), None);
}
