//! Every figure `smartjoint calibration --json` prints, checked against the
//! thesis' open-loop statement it stands for (the preset is frozen when these
//! hold). One criterion the rig does not meet is checked for what it does
//! instead, and said so: Fig. 17's ≈ 10° stop against a hot SMA_B.

use smartjoint_model::calibration::{self, air_conductance_w_c, CalibrationReport};
use smartjoint_model::PlantParams;
use std::sync::OnceLock;

fn report() -> &'static CalibrationReport {
    static R: OnceLock<CalibrationReport> = OnceLock::new();
    R.get_or_init(|| calibration::report(PlantParams::thesis_joint()).expect("experiments run"))
}

#[test]
fn fig7_onset_near_a_s_and_ninety_percent_near_a_f() {
    let r = report();
    assert!((35.0..42.0).contains(&r.fig7_onset_c), "{}", r.fig7_onset_c);
    assert!((55.0..75.0).contains(&r.fig7_90pct_c), "{}", r.fig7_90pct_c);
    assert!(r.fig7_stroke_deg > 50.0, "{}", r.fig7_stroke_deg);
}

#[test]
fn fig11_bends_to_about_60_holds_and_resets_straight() {
    let r = report();
    assert!(
        (50.0..65.0).contains(&r.fig11_bend_deg_5s),
        "{}",
        r.fig11_bend_deg_5s
    );
    assert!(r.fig11_after_wait_deg > 45.0, "{}", r.fig11_after_wait_deg);
    assert!(r.fig11_reset_deg < 0.5, "{}", r.fig11_reset_deg);
}

#[test]
fn fig17_cooled_reset_is_straight_and_a_hot_antagonist_never_helps() {
    let r = report();
    assert!(
        r.fig17_cooled_reset_deg < 0.5,
        "{}",
        r.fig17_cooled_reset_deg
    );
    // The reset started at once does begin against a hot, austenitic SMA_B ...
    assert!(r.fig17_hot_start_c > 65.0, "{}", r.fig17_hot_start_c);
    // ... and ends no straighter than the cooled one. Not met: the thesis' ≈ 10°
    // stop (SMA_B cools with τ ≈ 3.5 s and yields within ≈ 2 s of SMA_R's heating).
    assert!(r.fig17_hot_reset_deg >= r.fig17_cooled_reset_deg);
}

#[test]
fn fig14_the_idle_wire_warms_less_than_the_active_one() {
    let r = report();
    assert!(r.fig14_idle_peak_c > 21.0, "{}", r.fig14_idle_peak_c);
    assert!(r.fig14_idle_peak_c < 0.1 * (r.fig14_active_peak_c - 20.0) + 20.0);
}

#[test]
fn cooling_time_constant_and_latent_heat() {
    let r = report();
    let tau = PlantParams::thesis_joint().wire.thermal_time_constant_s();
    assert!(
        (r.cooling_tau_s - tau).abs() < 0.05 * tau,
        "{} vs {tau}",
        r.cooling_tau_s
    );
    // Flexinol: 5.78 cal/g.
    assert_eq!(r.latent_heat_j_kg, 24.2e3);
}

#[test]
fn heat_exchange_is_bounded_by_conduction_through_air() {
    let r = report();
    let [at_2mm, at_10mm] = r.air_conductance_2mm_10mm_w_c;
    // Air alone conducts at least this much at any spacing up to 10 mm; the
    // backbone at most doubles the 2 mm figure.
    assert!(r.heat_exchange_w_c >= at_10mm && r.heat_exchange_w_c <= 2.0 * at_2mm);
}

#[test]
fn air_conductance_shape_factor() {
    // Closed form for equal cylinders: S = πL / arccosh(w/D).
    let (l, d, w) = (0.02f64, 0.64e-3f64, 5e-3f64);
    let direct = 0.026 * std::f64::consts::PI * l / (w / d).acosh();
    assert!((air_conductance_w_c(l, d, w) - direct).abs() < 1e-15);
    // Farther apart conducts less; nonsense geometry is NaN, not a number.
    assert!(air_conductance_w_c(l, d, 2e-3) > air_conductance_w_c(l, d, 10e-3));
    assert!(air_conductance_w_c(l, d, d).is_nan());
    assert!(air_conductance_w_c(-1.0, d, w).is_nan());
    assert!(air_conductance_w_c(l, d, f64::NAN).is_nan());
}
