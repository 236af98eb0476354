//! Processor-in-the-loop (issue 32): the host side. The rig, its sensors and
//! the scenario's reference run here; the controller runs elsewhere — on an
//! emulated chip behind a [`Link`] ([`Remote`]), or here as
//! `JointController<f32>` ([`Local`]) — and the loop is the same for both.
//! The frame layout is the firmware's (`firmware/src/bin/pil.rs`).
//!
//! Each sample: the host reads the sensor, sends the measurement, the powers
//! the supply read back for the last currents and the reference (r_k and
//! the value entering the preview's window), and drives the rig with the two
//! currents that come back. A reply that is corrupt, out of sequence, an
//! error frame or late is a fault: the rig's outputs go to 0 A and the run
//! ends with the reason.

use crate::run::SensorKind;
use crate::scenario::Scenario;
use serde::Serialize;
use smartjoint_core::{ControllerParams, JointConfig, JointController, WireParams};
use smartjoint_model::error::ModelError;
use smartjoint_model::rig::Rig;
use smartjoint_model::sensors::{EmtChain, NoisyEncoder, SupplyReadback};
use std::time::Duration;

/// How a frame's bytes reach the controller and its reply comes back.
pub trait Link {
    /// Sends `bytes`.
    fn send(&mut self, bytes: &[u8]) -> std::io::Result<()>;
    /// The next byte, or `None` when none came within `timeout`.
    fn receive(&mut self, timeout: Duration) -> std::io::Result<Option<u8>>;
}

/// Why a processor-in-the-loop run ended early.
#[derive(Debug, Clone, PartialEq)]
pub enum PilError {
    /// The scenario is not one PIL runs (one joint, one segment).
    Scenario(String),
    /// The plant.
    Plant(String),
    /// The link failed.
    Link(String),
    /// No reply within the deadline (a lost or late frame).
    Late {
        /// The sample.
        sample: u32,
    },
    /// A reply failed its CRC or did not parse.
    Corrupt {
        /// The sample.
        sample: u32,
    },
    /// A reply for another sample.
    Sequence {
        /// Expected.
        expected: u16,
        /// Received.
        got: u16,
    },
    /// The chip reported an error (code: 1 CRC, 2 sequence, 3 frame type,
    /// 4 length) and stopped.
    Chip {
        /// The sample.
        sample: u32,
        /// Its code.
        code: u8,
    },
}

impl std::fmt::Display for PilError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Scenario(s) => write!(f, "scenario: {s}"),
            Self::Plant(e) => write!(f, "plant: {e}"),
            Self::Link(e) => write!(f, "link: {e}"),
            Self::Late { sample } => write!(f, "sample {sample}: a frame or its reply later than the deadline (lost or late); outputs off"),
            Self::Corrupt { sample } => write!(f, "sample {sample}: a corrupt reply; outputs off"),
            Self::Sequence { expected, got } => write!(f, "a reply for frame {got} where {expected} was due; outputs off"),
            Self::Chip { sample, code } => write!(
                f,
                "sample {sample}: the chip refused the frame ({}) and stopped; outputs off",
                match code {
                    1 => "CRC",
                    2 => "sequence",
                    3 => "frame type",
                    4 => "length",
                    _ => "other",
                }
            ),
        }
    }
}

impl std::error::Error for PilError {}

impl From<ModelError> for PilError {
    fn from(e: ModelError) -> Self {
        Self::Plant(e.to_string())
    }
}

/// The CRC of every frame: CRC-16/CCITT-FALSE.
pub fn crc16(bytes: &[u8]) -> u16 {
    let mut crc = 0xFFFFu16;
    for &b in bytes {
        crc ^= u16::from(b) << 8;
        for _ in 0..8 {
            crc = if crc & 0x8000 != 0 {
                (crc << 1) ^ 0x1021
            } else {
                crc << 1
            };
        }
    }
    crc
}

/// One sample's inputs to the controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inputs<'a> {
    /// The sample.
    pub k: u32,
    /// The measured angle, rad.
    pub angle_rad: Option<f32>,
    /// The supply's power readback of the last currents (SMA_B, SMA_R), W.
    pub last_power_w: Option<(f32, f32)>,
    /// r_k, rad.
    pub now_rad: f32,
    /// The reference ahead, rad (r_{k+1} …).
    pub ahead_rad: &'a [f32],
}

/// The controller's answer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outputs {
    /// (SMA_B, SMA_R), A.
    pub currents_a: (f32, f32),
    /// SysTick ticks the step took on the chip (0 on the host).
    pub ticks: u32,
}

/// A controller end of the loop.
pub trait ControllerEnd {
    /// Starts the run with the reference window of sample 0.
    fn start(&mut self, ahead_rad: &[f32]) -> Result<(), PilError>;
    /// One sample.
    fn step(&mut self, inputs: Inputs<'_>) -> Result<Outputs, PilError>;
}

/// The controller's configuration both ends build: Table 1 and the shipped
/// defaults in f32, with the scenario's interlock and preview.
pub fn config(interlock: bool, preview: bool) -> Result<JointConfig<f32>, PilError> {
    let wire = WireParams::<f32>::thesis_table1();
    let d = ControllerParams::for_wire(&wire);
    let params = ControllerParams {
        interlock_threshold_c: d.interlock_threshold_c.filter(|_| interlock),
        preview: d.preview.filter(|_| preview),
        ..d
    };
    JointConfig::try_new(wire, params).map_err(|e| PilError::Scenario(e.to_string()))
}

/// `JointController<f32>` on the host.
pub struct Local(pub JointController<f32>);

impl ControllerEnd for Local {
    fn start(&mut self, _ahead_rad: &[f32]) -> Result<(), PilError> {
        Ok(())
    }
    fn step(&mut self, i: Inputs<'_>) -> Result<Outputs, PilError> {
        if let Some((b, r)) = i.last_power_w {
            self.0.record_power(Some(b), Some(r));
        }
        let out = self.0.step_preview(i.now_rad, i.ahead_rad, i.angle_rad);
        Ok(Outputs {
            currents_a: (out.current_b_a, out.current_r_a),
            ticks: 0,
        })
    }
}

/// The chip's end statistics.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct ChipStats {
    /// The most SysTick ticks one step took.
    pub worst_ticks: u32,
    /// The stack's high-water mark, bytes.
    pub stack_bytes: u32,
    /// Samples the chip stepped.
    pub samples: u32,
    /// SysTick ticks of [`CALIBRATION_INSTRUCTIONS`] instructions.
    pub calibration_ticks: u32,
}

/// The instructions of the chip's calibration loop (`subs`, `bne` × 100,000).
pub const CALIBRATION_INSTRUCTIONS: u32 = 200_000;

impl ChipStats {
    /// Instructions per SysTick tick (under qemu's `-icount`, ticks follow
    /// the instructions executed), from the calibration loop.
    pub fn instructions_per_tick(&self) -> Option<f64> {
        (self.calibration_ticks > 0)
            .then(|| f64::from(CALIBRATION_INSTRUCTIONS) / f64::from(self.calibration_ticks))
    }
}

/// The controller on the far side of a [`Link`].
pub struct Remote<L> {
    link: L,
    interlock: bool,
    preview: bool,
    seq: u16,
    /// How long a reply may take.
    pub deadline: Duration,
    /// Test hook: the frame (by sequence number) to corrupt, skip or delay.
    pub fault: Option<(u16, FrameFault)>,
    /// When the last reply came.
    last_reply: Option<std::time::Instant>,
}

/// A fault injected into one outgoing frame (tests of the protocol).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameFault {
    /// One payload byte flipped.
    Corrupt,
    /// Not sent (the next frame's sequence number skips it).
    Lose,
    /// Sent later than the deadline after the last reply.
    Delay,
}

impl<L: Link> Remote<L> {
    /// A remote controller built for the scenario's interlock and preview.
    pub fn new(link: L, interlock: bool, preview: bool) -> Self {
        Self {
            link,
            interlock,
            preview,
            seq: 0,
            deadline: Duration::from_secs(5),
            fault: None,
            last_reply: None,
        }
    }

    fn frame(&mut self, kind: u8, payload: &[u8]) -> Result<(), PilError> {
        let mut body = vec![kind];
        body.extend_from_slice(&self.seq.to_le_bytes());
        body.extend_from_slice(payload);
        let crc = crc16(&body);
        let mut bytes = vec![0xA5];
        bytes.extend_from_slice(&body);
        bytes.extend_from_slice(&crc.to_le_bytes());
        let fault = self.fault.filter(|(s, _)| *s == self.seq).map(|(_, f)| f);
        self.seq = self.seq.wrapping_add(1);
        match fault {
            Some(FrameFault::Lose) => return Ok(()),
            Some(FrameFault::Corrupt) => {
                let at = bytes.len() - 3;
                bytes[at] ^= 0x40;
            }
            // A late frame is the host's own overrun: `step` checks the time.
            Some(FrameFault::Delay) | None => {}
        }
        self.link
            .send(&bytes)
            .map_err(|e| PilError::Link(e.to_string()))
    }

    /// Reads one reply: its kind, sequence number and payload of `len` bytes
    /// (the error frame's single byte is read whatever `len`).
    fn reply(&mut self, sample: u32, len: usize) -> Result<(u8, u16, Vec<u8>), PilError> {
        let next = |link: &mut L| -> Result<u8, PilError> {
            link.receive(self.deadline)
                .map_err(|e| PilError::Link(e.to_string()))?
                .ok_or(PilError::Late { sample })
        };
        while next(&mut self.link)? != 0x5A {}
        let kind = next(&mut self.link)?;
        let seq = u16::from_le_bytes([next(&mut self.link)?, next(&mut self.link)?]);
        let n = if kind == 0xEE { 1 } else { len };
        let mut payload = Vec::with_capacity(n);
        for _ in 0..n {
            payload.push(next(&mut self.link)?);
        }
        let crc = u16::from_le_bytes([next(&mut self.link)?, next(&mut self.link)?]);
        let mut body = vec![kind];
        body.extend_from_slice(&seq.to_le_bytes());
        body.extend_from_slice(&payload);
        if crc16(&body) != crc {
            return Err(PilError::Corrupt { sample });
        }
        if kind == 0xEE {
            return Err(PilError::Chip {
                sample,
                code: payload[0],
            });
        }
        Ok((kind, seq, payload))
    }

    /// Ends the run and reads the chip's statistics.
    pub fn finish(&mut self, sample: u32) -> Result<ChipStats, PilError> {
        let seq = self.seq;
        self.frame(3, &[])?;
        let (kind, got, p) = self.reply(sample, 16)?;
        if kind != 0x83 || got != seq {
            return Err(PilError::Corrupt { sample });
        }
        let u = |i: usize| u32::from_le_bytes([p[i], p[i + 1], p[i + 2], p[i + 3]]);
        Ok(ChipStats {
            worst_ticks: u(0),
            stack_bytes: u(4),
            samples: u(8),
            calibration_ticks: u(12),
        })
    }
}

impl<L: Link> ControllerEnd for Remote<L> {
    fn start(&mut self, ahead_rad: &[f32]) -> Result<(), PilError> {
        let flags = u8::from(self.interlock) | (u8::from(self.preview) << 1);
        let len = u16::try_from(ahead_rad.len())
            .map_err(|_| PilError::Scenario("window too long".into()))?;
        let mut payload = vec![flags];
        payload.extend_from_slice(&len.to_le_bytes());
        for r in ahead_rad {
            payload.extend_from_slice(&r.to_le_bytes());
        }
        self.frame(1, &payload)?;
        let (kind, _, _) = self.reply(0, 0)?;
        if kind != 0x81 {
            return Err(PilError::Corrupt { sample: 0 });
        }
        Ok(())
    }

    fn step(&mut self, i: Inputs<'_>) -> Result<Outputs, PilError> {
        let flags = u8::from(i.angle_rad.is_some()) | (u8::from(i.last_power_w.is_some()) << 1);
        let (pb, pr) = i.last_power_w.unwrap_or((0.0, 0.0));
        let newest = i.ahead_rad.last().copied().unwrap_or(i.now_rad);
        let mut payload = vec![flags];
        for v in [i.angle_rad.unwrap_or(0.0), pb, pr, i.now_rad, newest] {
            payload.extend_from_slice(&v.to_le_bytes());
        }
        let expected = self.seq;
        if self.fault == Some((expected, FrameFault::Delay)) {
            std::thread::sleep(self.deadline + Duration::from_millis(100));
        }
        // A frame later than the deadline after the last reply is a fault on
        // this side too: the chip would act on a stale measurement.
        if self.last_reply.is_some_and(|t| t.elapsed() > self.deadline) {
            return Err(PilError::Late { sample: i.k });
        }
        self.frame(2, &payload)?;
        let (kind, seq, p) = self.reply(i.k, 13)?;
        if kind != 0x82 {
            return Err(PilError::Corrupt { sample: i.k });
        }
        if seq != expected {
            return Err(PilError::Sequence { expected, got: seq });
        }
        self.last_reply = Some(std::time::Instant::now());
        let f = |at: usize| f32::from_le_bytes([p[at], p[at + 1], p[at + 2], p[at + 3]]);
        Ok(Outputs {
            currents_a: (f(0), f(4)),
            ticks: u32::from_le_bytes([p[9], p[10], p[11], p[12]]),
        })
    }
}

/// What a loop run measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LoopResult {
    /// RMS of reference − true angle, rad (over the samples run).
    pub rms_error_rad: f64,
    /// Samples run.
    pub samples: u32,
    /// The largest |controller − shadow| current over the run, A (the
    /// shadow: `JointController<f32>` on the host fed the same inputs;
    /// `None` when the run had none).
    pub max_current_difference_a: Option<f64>,
    /// Mean and worst SysTick ticks per step.
    pub mean_ticks: f64,
    /// See `mean_ticks`.
    pub worst_ticks: u32,
    /// Why it ended early (outputs off), if it did.
    pub fault: Option<String>,
}

/// Runs `scenario` (one joint, one segment) with `end` as the controller,
/// seeded; with `shadow`, a host `JointController<f32>` is fed the same
/// inputs and its currents compared with the end's (pointless when the end is
/// [`Local`] itself). The true rig sees the end's currents; on a fault its
/// outputs are switched to 0 A and the run ends.
pub fn run_loop(
    scenario: &Scenario,
    end: &mut dyn ControllerEnd,
    shadow: bool,
    seed: u64,
) -> Result<LoopResult, PilError> {
    if scenario.joints != 1 || scenario.segments.len() != 1 {
        return Err(PilError::Scenario(format!(
            "{}: processor-in-the-loop runs one joint and one segment",
            scenario.name
        )));
    }
    let segment = &scenario.segments[0];
    let reference = &segment.references[0];
    let cfg = config(scenario.interlock, scenario.preview)?;
    let tau = f64::from(cfg.sample_period_s());
    let window = cfg
        .params()
        .preview
        .map_or(1, |p| p.window_samples as usize);
    let mut shadow = shadow.then(|| Local(JointController::new(cfg)));
    let mut rig = Rig::new(scenario.plant)?;
    let sensors = scenario.plant.sensors;
    let mut encoder = NoisyEncoder::new(&sensors, seed)?;
    let mut emt = EmtChain::new(&sensors, 1, seed)?;
    let mut readback_b = SupplyReadback::new(&sensors, seed, 0)?;
    let mut readback_r = SupplyReadback::new(&sensors, seed, 1)?;
    let steps = (segment.duration_s / tau).round() as u32;
    let mut ahead = vec![0.0f64; window];
    let mut ahead32 = vec![0.0f32; window];
    let now0 = reference.preview(0, tau, &mut ahead);
    for (a, b) in ahead32.iter_mut().zip(&ahead) {
        *a = *b as f32;
    }
    end.start(&ahead32)?;
    let (mut sq, mut last_power, mut max_diff, mut ticks_sum, mut worst, mut samples) =
        (0.0, None, None::<f64>, 0u64, 0u32, 0u32);
    let mut fault = None;
    for k in 0..steps {
        let now = if k == 0 {
            now0
        } else {
            reference.advance_preview(k, tau, &mut ahead)
        };
        if k > 0 {
            ahead32.rotate_left(1);
            if let (Some(slot), Some(v)) = (ahead32.last_mut(), ahead.last()) {
                *slot = *v as f32;
            }
        }
        let truth = rig.angle_rad();
        let measured = match scenario.sensor {
            SensorKind::Encoder => Some(encoder.read(truth)),
            SensorKind::Emt => emt.sample(f64::from(k) * tau, &[truth])[0],
        };
        let inputs = Inputs {
            k,
            angle_rad: measured.map(|a| a as f32),
            last_power_w: last_power,
            now_rad: now as f32,
            ahead_rad: &ahead32,
        };
        let out = match end.step(inputs) {
            Ok(o) => o,
            Err(e) => {
                // Outputs off: the rig gets no current from here on.
                fault = Some(e.to_string());
                break;
            }
        };
        if let Some(shadow) = shadow.as_mut() {
            let mine = shadow.step(inputs)?.currents_a;
            let d = f64::from((out.currents_a.0 - mine.0).abs())
                .max(f64::from((out.currents_a.1 - mine.1).abs()));
            max_diff = Some(max_diff.map_or(d, |m| m.max(d)));
        }
        ticks_sum += u64::from(out.ticks);
        worst = worst.max(out.ticks);
        let e = now - truth;
        sq += e * e;
        samples += 1;
        let (ib, ir) = (f64::from(out.currents_a.0), f64::from(out.currents_a.1));
        let (db, dr) = rig.delivered_currents_a(ib, ir);
        let (rb, rr) = rig.resistances_ohm();
        last_power = Some((
            readback_b.power_w(db, rb) as f32,
            readback_r.power_w(dr, rr) as f32,
        ));
        rig.step(ib, ir, tau)?;
    }
    let n = f64::from(samples.max(1));
    Ok(LoopResult {
        rms_error_rad: (sq / n).sqrt(),
        samples,
        max_current_difference_a: max_diff,
        mean_ticks: ticks_sum as f64 / n,
        worst_ticks: worst,
        fault,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The frames' CRC is CRC-16/CCITT-FALSE: its check value.
    #[test]
    fn the_crc_is_ccitt_false() {
        assert_eq!(crc16(b"123456789"), 0x29B1);
    }

    /// The host loop with the host controller at the far end: the shadow
    /// agrees with it exactly, and a scenario of two joints is refused.
    #[test]
    fn the_local_end_matches_its_shadow() {
        let sc = crate::scenario::by_name("sine-0.04")
            .expect("builds")
            .expect("exists");
        let cfg = config(sc.interlock, sc.preview).expect("config");
        let r = run_loop(&sc, &mut Local(JointController::new(cfg)), true, 1).expect("runs");
        assert_eq!(r.max_current_difference_a, Some(0.0));
        assert!(r.rms_error_rad < 0.02, "{}", r.rms_error_rad);
        assert_eq!(r.fault, None);
        let two = crate::scenario::by_name("two-joints")
            .expect("builds")
            .expect("exists");
        let e =
            run_loop(&two, &mut Local(JointController::new(cfg)), false, 1).expect_err("refused");
        assert!(matches!(e, PilError::Scenario(_)), "{e}");
    }
}
