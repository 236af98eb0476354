//! The supply's readback and the encoder's count noise as the loop sees
//! them: readings on the CPX200's 10 mV / 1 mA grid with their meter noise,
//! zero at zero current, exact when the resolutions are 0; an encoder one
//! count off at the stated rate and never more; fields validated by name.

use smartjoint_model::error::ModelError;
use smartjoint_model::{Encoder, NoisyEncoder, SensorParams, SupplyReadback};

fn on_grid(value: f64, step: f64) -> bool {
    ((value / step) - (value / step).round()).abs() < 1e-6
}

#[test]
fn readings_lie_on_the_supply_grid_and_scatter_by_the_meter_noise() {
    let params = SensorParams::thesis();
    let mut readback = SupplyReadback::new(&params, 1, 0).expect("valid");
    let (current_a, resistance_ohm) = (0.6543, 0.9123);
    let true_v = current_a * resistance_ohm;
    let n = 20_000;
    let (mut sum_v, mut sum_i, mut spread_v) = (0.0, 0.0, 0.0_f64);
    for _ in 0..n {
        let (v, i) = readback.read(current_a, resistance_ohm);
        assert!(on_grid(v, 0.01) && on_grid(i, 0.001), "{v} V {i} A");
        sum_v += v;
        sum_i += i;
        spread_v = spread_v.max((v - true_v).abs());
    }
    // Half a count of noise before the rounding: unbiased, and a few counts at most.
    assert!(
        (sum_v / n as f64 - true_v).abs() < 0.001,
        "{}",
        sum_v / n as f64
    );
    assert!((sum_i / n as f64 - current_a).abs() < 0.0001);
    assert!((0.01..=0.035).contains(&spread_v), "{spread_v} V");
    // The power is the product of the two readings.
    let mut again = SupplyReadback::new(&params, 1, 0).expect("valid");
    let (v, i) = again.read(current_a, resistance_ohm);
    let mut third = SupplyReadback::new(&params, 1, 0).expect("valid");
    assert_eq!(third.power_w(current_a, resistance_ohm), v * i);
}

#[test]
fn zero_current_reads_zero_and_exact_settings_read_exactly() {
    let params = SensorParams::thesis();
    let mut readback = SupplyReadback::new(&params, 3, 1).expect("valid");
    for _ in 0..100 {
        assert_eq!(readback.read(0.0, 0.9), (0.0, 0.0));
        assert_eq!(readback.read(f64::NAN, 0.9), (0.0, 0.0));
    }
    let exact = params.with_exact_readback();
    let mut readback = SupplyReadback::new(&exact, 3, 1).expect("valid");
    assert_eq!(readback.read(0.6543, 0.9123), (0.6543 * 0.9123, 0.6543));
}

#[test]
fn each_output_and_seed_has_its_own_noise() {
    let params = SensorParams::thesis();
    let take = |seed, output| {
        let mut r = SupplyReadback::new(&params, seed, output).expect("valid");
        (0..50).map(|_| r.read(0.5, 0.9).0).collect::<Vec<_>>()
    };
    assert_eq!(take(1, 0), take(1, 0), "seeded");
    assert_ne!(take(1, 0), take(1, 1));
    assert_ne!(take(1, 0), take(2, 0));
}

#[test]
fn encoder_count_noise_is_one_count_at_the_stated_rate() {
    let mut params = SensorParams::thesis();
    let step = params.encoder_resolution_rad;
    let plain = Encoder::new(step);
    // Without noise it is the plain encoder.
    let mut quiet = NoisyEncoder::new(&params, 1).expect("valid");
    for k in 0..1000 {
        let a = k as f64 * 0.0013 - 0.6;
        assert_eq!(quiet.read(a), plain.read(a));
    }
    params.encoder_noise_probability = 0.1;
    let mut noisy = NoisyEncoder::new(&params, 1).expect("valid");
    let n = 20_000;
    let (mut off, mut up) = (0, 0);
    for k in 0..n {
        let a = k as f64 * 1e-4 - 1.0;
        let d = (noisy.read(a) - plain.read(a)) / step;
        assert!(d.abs() < 1.0 + 1e-9, "{d} counts");
        if d.abs() > 0.5 {
            off += 1;
            up += usize::from(d > 0.0);
        }
    }
    let share = off as f64 / n as f64;
    assert!((share - 0.1).abs() < 0.01, "{share}");
    assert!((up as f64 / off as f64 - 0.5).abs() < 0.05);
}

#[test]
fn bad_sensor_fields_are_named() {
    type Spoil = fn(&mut SensorParams);
    let cases: [(Spoil, &str); 5] = [
        (
            |p| p.encoder_noise_probability = 1.0,
            "encoder_noise_probability",
        ),
        (
            |p| p.encoder_noise_probability = f64::NAN,
            "encoder_noise_probability",
        ),
        (
            |p| p.readback_voltage_resolution_v = -0.01,
            "readback_voltage_resolution_v",
        ),
        (
            |p| p.readback_current_resolution_a = f64::INFINITY,
            "readback_current_resolution_a",
        ),
        (|p| p.readback_noise_counts = 11.0, "readback_noise_counts"),
    ];
    for (spoil, name) in cases {
        let mut p = SensorParams::thesis();
        spoil(&mut p);
        match p.validate() {
            Err(ModelError::Parameter { field, .. }) => assert_eq!(field, name),
            other => panic!("{name}: {other:?}"),
        }
        assert!(SupplyReadback::new(&p, 1, 0).is_err());
        assert!(NoisyEncoder::new(&p, 1).is_err());
    }
}
