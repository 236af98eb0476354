//! The control loop, written against embedded-hal 1.0 (`SetDutyCycle`) and
//! one small trait for the angle, so that it is the same on any board: each
//! period it books the power the last duties put into the wires, reads the
//! angle, steps `JointController<f32>` and sets the two duties.
//!
//! A wire switched by a MOSFET from a supply of V volts, at duty d, takes
//! on average P = d·V²/R; the controller's current I (A) asks for P = I²·R,
//! so d = (I·R/V)², at most 1.

use embedded_hal::pwm::SetDutyCycle;
use smartjoint_core::{JointController, JointOutput};

/// The joint angle, rad (`None`: no reading this period).
pub trait AngleSource {
    /// The angle now.
    fn angle_rad(&mut self) -> Option<f32>;
}

/// How the wires are driven.
#[derive(Clone, Copy)]
pub struct Drive {
    /// The supply the MOSFETs switch, V.
    pub supply_v: f32,
    /// Each wire's resistance, Ω (Table 1's 0.9 Ω).
    pub resistance_ohm: f32,
}

impl Drive {
    /// The duty (0–1) that puts `current_a`²·R into a wire on average.
    pub fn duty(&self, current_a: f32) -> f32 {
        let d = current_a * self.resistance_ohm / self.supply_v;
        if d.is_finite() {
            (d * d).clamp(0.0, 1.0)
        } else {
            0.0
        }
    }

    /// The average power of a duty, W.
    pub fn power_w(&self, duty: f32) -> f32 {
        duty * self.supply_v * self.supply_v / self.resistance_ohm
    }
}

/// The loop's parts: the controller, the two PWM channels (SMA_B, SMA_R) and
/// the angle.
pub struct JointLoop<B, R, A> {
    controller: JointController<f32>,
    sma_b: B,
    sma_r: R,
    angle: A,
    drive: Drive,
    last_duty: Option<(f32, f32)>,
}

impl<B: SetDutyCycle, R: SetDutyCycle, A: AngleSource> JointLoop<B, R, A> {
    /// A loop with both outputs off.
    pub fn new(
        controller: JointController<f32>,
        sma_b: B,
        sma_r: R,
        angle: A,
        drive: Drive,
    ) -> Self {
        let mut l = Self {
            controller,
            sma_b,
            sma_r,
            angle,
            drive,
            last_duty: None,
        };
        l.off();
        l
    }

    /// One period: the reference now and ahead (rad). A PWM error switches
    /// both outputs off and is returned.
    pub fn period(&mut self, now_rad: f32, ahead_rad: &[f32]) -> Result<JointOutput<f32>, ()> {
        if let Some((b, r)) = self.last_duty {
            self.controller
                .record_power(Some(self.drive.power_w(b)), Some(self.drive.power_w(r)));
        }
        let measured = self.angle.angle_rad();
        let out = self.controller.step_preview(now_rad, ahead_rad, measured);
        let (b, r) = (
            self.drive.duty(out.current_b_a),
            self.drive.duty(out.current_r_a),
        );
        let set = |ch: &mut dyn FnMut(u16) -> bool, duty: f32, max: u16| {
            ch((duty * f32::from(max)) as u16)
        };
        let max_b = self.sma_b.max_duty_cycle();
        let max_r = self.sma_r.max_duty_cycle();
        let ok_b = set(&mut |d| self.sma_b.set_duty_cycle(d).is_ok(), b, max_b);
        let ok_r = set(&mut |d| self.sma_r.set_duty_cycle(d).is_ok(), r, max_r);
        if !(ok_b && ok_r) {
            self.off();
            return Err(());
        }
        self.last_duty = Some((b, r));
        Ok(out)
    }

    /// Both outputs off.
    pub fn off(&mut self) {
        let _ = self.sma_b.set_duty_cycle_fully_off();
        let _ = self.sma_r.set_duty_cycle_fully_off();
        self.last_duty = Some((0.0, 0.0));
    }
}
