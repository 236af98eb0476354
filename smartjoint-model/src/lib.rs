//! # smartjoint-model — the simulated rig
//!
//! The "true plant" the controller of `smartjoint-core` runs against: richer
//! than the controller's linearized model on purpose, since that mismatch is
//! what the thesis' disturbance observer is for.
//!
//! The physics (wires, joint, rig, sensors, the open-loop calibration
//! experiments) is always built. The experiment harness — the closed-loop
//! runner, the thesis scenarios, metrics, report and plots, `smartjoint
//! thesis`, the robustness study, parameter files — is the default feature
//! `experiments` (rayon, plotters, toml, serde_json). It stays in this crate
//! because the scenarios and the calibrated preset are one body of evidence:
//! the preset's constants are fitted by the experiments beside them. A user
//! who wants the plant alone takes `default-features = false`.
//!
//! ## Example
//! ```
//! use smartjoint_core::ControllerParams;
//! use smartjoint_model::{metrics::metrics, scenario};
//!
//! let sc = scenario::by_name("obstacle")?.expect("a thesis scenario");
//! let run = scenario::run(&sc, ControllerParams::for_wire(&sc.controller_model), 1)?;
//! let m = metrics(&run);
//! assert_eq!(m.faults, ["stall"]); // the hard stop at 20° is detected
//! assert!(m.max_temperature_c <= 90.0);
//! # Ok::<(), smartjoint_model::ModelError>(())
//! ```
//!
//! ## The wire ([`wire`])
//! State per wire: temperature T, martensite fraction ξ, transformation strain
//! ε_tr carried by *oriented* martensite (|ε_tr| ≤ ε_L ξ, Brinson's split of
//! ξ into oriented and twinned parts), and the branch memories ξ_A, ξ_M.
//! - Heat (thesis Eq. 3, plus exchange with the other wire, Fig. 14):
//!   m c_p dT/dt = I² R(ξ) − h A_c (T − T_a) − H_x (T − T_other), integrated
//!   exactly over each step with T_other held; R(ξ) = R_A + ξ(R_M − R_A)
//!   (Fig. 4). Latent heat is left out.
//! - Kinetics (Eq. 2 cosine, or Eq. 1 Tanaka): the transformation is driven by
//!   where (σ, T) lies relative to the stress-shifted bands, through the
//!   effective temperatures T − |σ|/C_A and T − |σ|/C_M (b = −a/C). ξ moves
//!   down to the M→A branch or up to the A→M branch, whichever the present
//!   point demands, else it holds; after each move the opposite branch is
//!   re-anchored through the present point (ξ_A, ξ_M), so reversals
//!   mid-transformation give continuous minor loops. Loading at constant
//!   temperature therefore forms martensite (the superelastic plateau), as in
//!   Elahinia & Ahmadian's enhanced model, and keeps stresses in the hundreds
//!   of MPa instead of GPa.
//! - New martensite is oriented in proportion w(|σ|) (0 below σ_s^cr, 1 above
//!   σ_f^cr, a cosine ramp between), and twinned martensite reorients to
//!   ε_tr = ε_L ξ w(|σ|) in the direction of σ; M→A recovers ε_tr in
//!   proportion to ξ.
//! - Constitutive law (Eq. 5, Ω = −ε_L E(ξ) on the oriented part):
//!   σ = E(ξ)(ε − ε_tr), E(ξ) = E_A + ξ(E_M − E_A). Thermal expansion gives no
//!   bending strain and is left out. σ and the kinetics are solved together
//!   each step (see the joint below; [`Wire::solve`] does it for one wire at a
//!   given strain).
//! - Optional damage (Fig. 18, Eq. 24): above A_f + |σ|/C_A + a margin while
//!   |σ| exceeds a critical stress, ε_L decays permanently.
//!
//! ## The joint ([`joint`])
//! Each wire is a bending beam about its trained shape (Eq. 6): SMA_B trained
//! at θ_B* = 60°, ε_B = (θ_B* − θ) d/(2 l_c); SMA_R trained straight,
//! ε_R = θ d/(2 l_c). A round wire's bending moment is σ S with S = π d³/32.
//! Quasi-static moment balance with the backbone spring K_b and an optional
//! external moment M_ext:
//! F(θ) = S σ_B(θ) − S σ_R(θ) − K_b θ − M_ext = 0, F decreasing in θ, solved
//! each internal step (1 ms) with SMA_B's stress as the one unknown: a trial
//! σ_B gives SMA_B's strain and so θ, the balance then gives σ_R, and the
//! residual is SMA_R's strain mismatch (no solve nested in another). An
//! elastic predictor settles the steps that do not transform (about half);
//! the others take Newton on a carried slope, a secant bracket and
//! Anderson–Björck false position (≈ 5 trials, two kinetics calls each),
//! stresses to 1e-4 Pa. [`Joint::balance_nested`] keeps the obvious nested
//! solver as the reference the tests compare with. Both return
//! [`ModelError::NoEquilibrium`] or [`ModelError::NotConverged`] instead of
//! looping or panicking. A hard stop clamps θ when F still pushes past it. Left out: inertia and damping (the
//! thermal time constant is seconds, the mechanics milliseconds), friction,
//! gravity on the links of the two-joint tool (the joints are independent).
//!
//! ## Calibration (frozen in [`PlantParams::thesis_joint`])
//! Table 1 fixes the wire; the rest was fitted once to the thesis' open-loop
//! observations, before any closed-loop run, and is never changed to improve
//! a controller result ([`calibration`] reruns each experiment, tests check it):
//!
//! | thesis | observation | rig (command: `cargo test -p smartjoint-model --test phenomena -- --nocapture`) |
//! |---|---|---|
//! | Fig. 7 | single wire: motion starts near A_s, most of the stroke near A_f | onset 38.3 °C, 90 % at 64.4 °C, stroke 58.9° (0.8 A, setup stiffness 1e-3 N·m/rad) |
//! | Fig. 11 | SMA_B 5 s → about 60°; after 20 s SMA_R 5 s straightens | 1.0 A: 56.8° after 5 s, 51.7° after the wait, 2.1° after SMA_R |
//! | Fig. 14 | the idle wire warms while the active one heats | idle wire 23.4 °C while the active one reaches 86.9 °C (H_x = 1e-3 W/°C) |
//!
//! The fitted values: σ_s^cr = 50 MPa, σ_f^cr = 120 MPa (tried: 100/170 — the
//! Brinson values — left SMA_R unable to straighten past 3.4°; 40/100 let the
//! bend relax to 15° while SMA_B cooled, contradicting Fig. 11), K_b = 1e-3
//! N·m/rad. H_x could not be fitted to data (Fig. 14's numbers are not in the
//! text): it is set so the idle wire warms by about 5 % of the active wire's
//! rise, and is flagged here as a guess. The rest floor of the joint after a
//! reset (≈ 2°) is a consequence of this model: a straight-trained SMA_R pulls
//! less the straighter the joint is, while the cold SMA_B must be reoriented.
//!
//! ## Sensors ([`sensors`])
//! The bench encoder rounds to 0.6°. The EMT chain (Aurora 5-DOF, 40 Hz) gives
//! each sensor an axis angle with 0.3° Gaussian noise and a 1 % chance of a
//! lost frame; joint i is the difference of sensors i and i − 1, so two joints
//! use three sensors. All noise comes from a seeded generator.

#![warn(missing_docs)]

// The physics: always built.
pub mod calibration;
pub mod error;
pub mod joint;
pub mod material;
pub mod rig;
pub mod sensors;
pub mod wire;

// The experiment harness (feature `experiments`, on by default).
#[cfg(feature = "experiments")]
pub mod config;
#[cfg(feature = "experiments")]
pub mod files;
#[cfg(feature = "experiments")]
pub mod metrics;
#[cfg(feature = "experiments")]
pub mod report;
#[cfg(feature = "experiments")]
pub mod robustness;
#[cfg(feature = "experiments")]
pub mod run;
#[cfg(feature = "experiments")]
pub mod scenario;
#[cfg(feature = "experiments")]
pub mod suite;
#[cfg(feature = "experiments")]
mod suite_report;

pub use error::ModelError;
pub use joint::{Joint, JointParams, JointState};
pub use material::Material;
pub use rig::{DamageParams, PlantParams, Rig};
#[cfg(feature = "experiments")]
pub use run::{run_loop, JointReference, LoopSpec, Sample, SensorKind, Trace};
pub use sensors::{EmtChain, Encoder, SensorParams};
pub use wire::{Wire, WireState};

pub use smartjoint_core as core;
