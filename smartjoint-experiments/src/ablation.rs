//! The ablation table's rows: the DISMC with one safeguard taken away (or
//! an opt-in part added), and the scenarios the table runs them on.

use smartjoint_core::{AntiWindup, ControllerParams, PreviewParams};

/// One safeguard taken away (or an opt-in part added), for the ablation table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Ablation {
    /// Every safeguard on.
    Full,
    /// No back-calculation.
    NoAntiWindup,
    /// No T_max cap.
    NoTemperatureCap,
    /// No deadband and no switch hysteresis.
    NoSwitchHysteresis,
    /// No disturbance observer.
    NoObserver,
    /// The observer's estimate compensated in full (κ = 1, the thesis' law).
    FullObserverWeight,
    /// No reference preview (pre-cooling, pre-heating, interlock scheduling).
    NoPreview,
    /// The estimator on the nominal resistance, whatever the supply reports.
    NoPowerFeedback,
    /// No giving up on a moving reference out of reach.
    NoUnreachable,
    /// The preview without aiming over the interlock waits.
    NoAim,
    /// Interlock waits centred on the reversal instead of timed by least squares.
    NoLeastSquaresWaits,
    /// The thesis' input gain: no latent heat in the model's heat capacity
    /// (and so none booked for the T_max cap either).
    NoLatentHeat,
    /// The T_max cap on the Joule estimate alone: no latent heat booked from the motion.
    NoLatentBook,
    /// An opt-in part added instead: the nonlinear feed-forward over 1 s.
    WithFeedForward,
}

impl Ablation {
    /// Every variant, in table order.
    pub const ALL: [Self; 14] = [
        Self::Full,
        Self::NoAntiWindup,
        Self::NoTemperatureCap,
        Self::NoSwitchHysteresis,
        Self::NoObserver,
        Self::FullObserverWeight,
        Self::NoPreview,
        Self::NoPowerFeedback,
        Self::NoUnreachable,
        Self::NoAim,
        Self::NoLeastSquaresWaits,
        Self::NoLatentHeat,
        Self::NoLatentBook,
        Self::WithFeedForward,
    ];

    /// Row label.
    pub fn label(self) -> &'static str {
        match self {
            Self::Full => "DISMC, every safeguard",
            Self::NoAntiWindup => "− anti-windup",
            Self::NoTemperatureCap => "− T_max cap",
            Self::NoSwitchHysteresis => "− deadband and switch hysteresis",
            Self::NoObserver => "− disturbance observer",
            Self::FullObserverWeight => "− observer weighting (κ = 1)",
            Self::NoPreview => "− preview",
            Self::NoPowerFeedback => "− power feedback",
            Self::NoUnreachable => "− giving up unreachable references",
            Self::NoAim => "− aiming over interlock waits",
            Self::NoLeastSquaresWaits => "− least-squares wait timing (centred waits)",
            Self::NoLatentHeat => "− latent heat (in the gain and the cap's book)",
            Self::NoLatentBook => "− latent heat booked for the T_max cap",
            Self::WithFeedForward => "+ nonlinear feed-forward (1 s, opt-in)",
        }
    }

    /// The controller without this safeguard.
    pub fn apply(self, p: ControllerParams<f64>) -> ControllerParams<f64> {
        match self {
            Self::Full => p,
            Self::NoAntiWindup => ControllerParams {
                anti_windup: AntiWindup::None,
                ..p
            },
            Self::NoTemperatureCap => ControllerParams {
                max_temperature_c: None,
                ..p
            },
            Self::NoSwitchHysteresis => ControllerParams {
                deadband_a2: 0.0,
                switch_threshold_a2: 0.0,
                ..p
            },
            Self::NoObserver => ControllerParams {
                dob_enabled: false,
                ..p
            },
            Self::FullObserverWeight => ControllerParams {
                dob_weight: 1.0,
                ..p
            },
            Self::NoPreview => ControllerParams { preview: None, ..p },
            Self::NoPowerFeedback => ControllerParams {
                power_feedback: false,
                ..p
            },
            Self::NoUnreachable => ControllerParams {
                unreachable_time_s: None,
                ..p
            },
            Self::NoLatentHeat => ControllerParams {
                latent_heat_j_kg: 0.0,
                ..p
            },
            Self::NoLatentBook => ControllerParams {
                latent_stroke_rad: None,
                ..p
            },
            Self::WithFeedForward => ControllerParams {
                feed_forward_s: Some(1.0),
                ..p
            },
            Self::NoAim => with_preview(p, |v| PreviewParams {
                aim_samples: 0,
                ..v
            }),
            Self::NoLeastSquaresWaits => with_preview(p, |v| PreviewParams {
                least_squares_waits: false,
                ..v
            }),
        }
    }
}

/// `p` with its preview (if any) changed by `change`.
fn with_preview(
    p: ControllerParams<f64>,
    change: impl FnOnce(PreviewParams<f64>) -> PreviewParams<f64>,
) -> ControllerParams<f64> {
    ControllerParams {
        preview: p.preview.map(change),
        ..p
    }
}

/// The scenarios of the ablation table.
pub const ABLATION_SCENARIOS: [&str; 3] = ["sine-0.04", "large-steps", "continuous-interlock"];
