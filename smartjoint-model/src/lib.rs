//! # smartjoint-model — the simulated rig
//!
//! The "true plant" the controller of `smartjoint-core` runs against: richer
//! than the controller's linearized model on purpose, since that mismatch is
//! what the thesis' disturbance observer is for.
//!
//! This crate is the physics alone (wires, joint, rig, sensors, the
//! open-loop calibration experiments the preset is fitted to): no rayon,
//! plotters or toml. The experiment harness — the closed-loop runner, the
//! thesis scenarios, metrics, report and plots, `smartjoint thesis`, the
//! robustness study, parameter files — is `smartjoint-experiments`.
//!
//! ## Example
//! ```
//! use smartjoint_model::{PlantParams, Rig};
//!
//! // The thesis joint at rest, SMA_B heated at 1 A for 3 s: it warms past
//! // A_s and the joint bends; SMA_R stays near ambient.
//! let mut rig = Rig::new(PlantParams::thesis_joint())?;
//! for _ in 0..3000 {
//!     rig.step(1.0, 0.0, 1e-3)?;
//! }
//! let (temp_b_c, temp_r_c) = rig.temperatures_c();
//! assert!(temp_b_c > 50.0 && temp_r_c < 25.0);
//! assert!(rig.angle_rad() > 0.1);
//! # Ok::<(), smartjoint_model::ModelError>(())
//! ```
//!
//! ## The wire ([`wire`])
//! State per wire: temperature T, martensite fraction ξ, transformation strain
//! ε_tr carried by *oriented* martensite (|ε_tr| ≤ ε_L ξ, Brinson's split of
//! ξ into oriented and twinned parts), and the branch memories ξ_A, ξ_M.
//! - Heat (thesis Eq. 3, plus exchange with the other wire, Fig. 14):
//!   m c_p dT/dt = I² R(ξ) − h A_c (T − T_a) − H_x (T − T_other) + m ΔH dξ/dt,
//!   the Joule and exchange part integrated exactly over each step with
//!   T_other held. The latent heat (ΔH = 24.2 J/g, Dynalloy's *Technical
//!   Characteristics of Flexinol*: 5.78 cal/g; ΔH/c_p ≈ 29 °C, about the
//!   sensible heat across A_s–A_f; M→A absorbs, A→M releases): the step's
//!   kinetics run at T* = T_J + (ΔH/c_p)(ξ(T*) − ξ_prev), solved at the
//!   committed stress ([`SmaWire::latent_temperature_c`]), and the committed
//!   temperature is T_J + (ΔH/c_p)Δξ with the Δξ the balance found, so energy
//!   is conserved exactly and a heated wire transforms every step instead of
//!   alternating transforming and idle steps (tests check both). R(ξ) = R_A + ξ(R_M − R_A), 0.8 Ω (M) to 1.0 Ω (A), the Flexinol
//!   resistivity ratio around the thesis' 0.9 Ω (Fig. 4): what a resistance
//!   measurement sees, and what the virtual supply's voltage readback reports
//!   (I·R(ξ)). The controller's estimator keeps Table 1's constant 0.9 Ω and
//!   no latent heat, so it runs hot of the true wire while it transforms.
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
//!   each step (see the joint below; [`SmaWire::solve`] does it for one wire at a
//!   given strain).
//! - Optional damage (Fig. 18, Eq. 24): above A_f + |σ|/C_A + a margin while
//!   |σ| exceeds a critical stress, ε_L decays permanently.
//!
//! ## The joint ([`joint`])
//! Each wire is a bending beam about its trained shape (Eq. 6): SMA_B trained
//! at θ_B* = 60°, ε_B = (θ_B* − θ) d/(2 l_c); SMA_R trained at θ_R* = −2°,
//! ε_R = (θ − θ_R*) d/(2 l_c) — the pre-strain ε_R0 of the antagonistic
//! kinematics ε₂ = ε₂₀ + θ d/(2 l_c) (background §2.1), 0.11 %, carried as
//! oriented martensite at rest, so SMA_R still pulls when the joint is
//! straight; the links meet at θ = 0 (a lower stop). A round wire's bending moment is σ S with S = π d³/32.
//! Quasi-static moment balance with the backbone spring K_b and an optional
//! external moment M_ext:
//! F(θ) = S σ_B(θ) − S σ_R(θ) − K_b θ − M_ext = 0, F decreasing in θ, solved
//! each internal step (1 ms) with SMA_B's stress as the one unknown: a trial
//! σ_B gives SMA_B's strain and so θ, the balance then gives σ_R, and the
//! residual is SMA_R's strain mismatch (no solve nested in another). The
//! first guess is the elastic predictor plus the last step's offset from it,
//! exact when nothing transforms; a transforming step then takes Newton on a
//! carried slope, a secant bracket and Anderson–Björck false position (≈ 3–4
//! trials, two kinetics calls each), stresses to 1e-4 Pa. [`JointMechanics::balance_nested`] keeps the obvious nested
//! solver as the reference the tests compare with. Both return
//! [`ModelError::NoEquilibrium`] or [`ModelError::NotConverged`] instead of
//! looping or panicking. A hard stop clamps θ when F still pushes past it. Left out: inertia and damping (the
//! thermal time constant is seconds, the mechanics milliseconds), friction,
//! gravity on the links of the two-joint tool (the joints are independent).
//!
//! ## Calibration (frozen in [`PlantParams::thesis_joint`])
//! Table 1 fixes the wire; the rest was fitted to the thesis' open-loop
//! observations, never to a closed-loop result ([`calibration`] reruns each
//! experiment, `smartjoint calibration --json` prints them,
//! `cargo test -p smartjoint-model --test calibration` checks each). The
//! Fig. 11/14/17 experiments run at the nominal controller's I_max, 1.105 A (the
//! thesis does not give the current; with latent heat 1.0 A bends only 35° in 5 s):
//!
//! | thesis | observation | rig |
//! |---|---|---|
//! | Fig. 7 | single wire: motion starts near A_s, most of the stroke near A_f | onset 38.1 °C, 90 % at 64.4 °C, stroke 58.9° (0.8 A, setup stiffness 1e-3 N·m/rad) |
//! | Fig. 11 | SMA_B 5 s → about 60°; the bend holds through a 20 s wait | 56.8° after 5 s, 51.6° after the wait |
//! | Fig. 11/13 | SMA_R 5 s straightens (reset levels within ±0.0095 rad) | 0.14° |
//! | Fig. 17 | a reset from 40° against a still-hot SMA_B stops near 10°; cooled, it is straight | **not reproduced**: 0.79° hot (SMA_B at 72.8 °C when it starts), 0.14° cooled |
//! | Fig. 14 | the idle wire warms while the active one heats | idle 23.3 °C while the active one reaches 86.2 °C |
//! | Eq. 3 | cooling time constant m c_p/(h A_c) | 3.49 s |
//!
//! The fitted values: σ_s^cr = 50 MPa, σ_f^cr = 120 MPa (tried: 100/170 — the
//! Brinson values — left SMA_R unable to straighten past 3.4°; 40/100 let the
//! bend relax to 15° while SMA_B cooled, contradicting Fig. 11), K_b = 1e-3
//! N·m/rad, θ_R* = −2° (−1° leaves the reset at 1.1°, −1.5° at 0.6°; 0° — a
//! straight-trained SMA_R — at 2.1°: its pull vanishes as the joint straightens
//! while the cold SMA_B needs σ_s^cr to re-orient. Modelling the strain through
//! the wire's thickness does not remove that floor: the moment a fully
//! re-oriented section needs is σ_s^cr d³/6, and an austenitic SMA_R gives
//! E_A (π d⁴/64) θ/l_c, so θ ≥ 2.3°). H_x = 1e-3 W/°C: Fig. 14's numbers are not
//! in the text; conduction through still air between two parallel wires
//! ([`calibration::air_conductance_w_c`], Incropera & DeWitt Table 4.1) gives
//! 0.47–0.90 mW/°C at 10–2 mm spacing, and the backbone adds a path, so the
//! value is bounded within a factor of two, not fitted. Fig. 17's stop is not
//! reproduced: SMA_B cools with τ = 3.5 s (Table 1's h) and yields to SMA_R
//! by stress-induced martensite within ≈ 2 s of SMA_R's heating; a stop near
//! 10° would need SMA_B to stay near 70 °C for the whole reset, i.e. a slower
//! cooling than Table 1 gives, for which the thesis has no open-loop figure.
//! The lever inside the material is C_M (the stress SMA_B needs, per °C above
//! M_s, to turn martensite under SMA_R's pull; every other figure above is
//! unchanged by it): the hot reset stops at 0.8° / 1.5° / 4.6° / 8.4° / 14.4°
//! for C_M = 8 / 10 / 13.8 / 16 / 20 MPa/°C (`smartjoint calibration
//! --plant-params`). ≈ 10° needs ≈ 17 MPa/°C, above the published 4–14 MPa/°C
//! (background §2.3), so the preset keeps the literature's 8 MPa/°C.
//!
//! ## Sensors ([`sensors`])
//! The bench encoder rounds to 0.6°. The EMT chain (Aurora 5-DOF, 40 Hz) gives
//! each sensor an axis angle with 0.3° Gaussian noise and a 1 % chance of a
//! lost frame; joint i is the difference of sensors i and i − 1, so two joints
//! use three sensors. All noise comes from a seeded generator.

#![warn(missing_docs)]

pub mod calibration;
pub mod error;
pub mod joint;
pub mod material;
pub mod rig;
pub mod sensors;
pub mod wire;

pub use error::ModelError;
pub use joint::{JointMechanics, MechanicsParams, MechanicsState};
pub use material::Material;
pub use rig::{DamageParams, PlantParams, Rig, RigSnapshot};
pub use sensors::{EmtChain, EmtFrames, Encoder, NoisyEncoder, SensorParams, SupplyReadback};
pub use wire::{SmaWire, SmaWireState};

pub use smartjoint_core as core;

/// The README's example, compiled and run as a doctest so that it stays true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
