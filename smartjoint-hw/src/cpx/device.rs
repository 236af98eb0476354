//! The CPX200DP as a device (sans-IO): command lines in, reply lines out,
//! with the CV/CC physics of each output into a resistive load
//! (the facts listed in [`crate::cpx`]). The emulator serves it on a
//! pseudo-terminal; the virtual rig reads its output currents.

/// Limits of one CPX200DP output.
pub const MAX_VOLTS: f64 = 60.0;
/// Current limit range, A.
pub const MAX_AMPS: f64 = 10.0;
/// Power envelope per output, W.
pub const MAX_WATTS: f64 = 180.0;

/// LSR bits (limit event status).
pub mod lsr {
    /// Entered constant voltage.
    pub const CV: u8 = 0x01;
    /// Entered constant current.
    pub const CC: u8 = 0x02;
    /// Over-voltage trip.
    pub const OVP: u8 = 0x04;
    /// Over-current trip.
    pub const OCP: u8 = 0x08;
    /// Outside the power envelope (unregulated).
    pub const UNREGULATED: u8 = 0x10;
}

/// ESR bit 5: command error (malformed or unknown command).
pub const ESR_COMMAND_ERROR: u8 = 0x20;
/// ESR bit 4: execution error (detail in EER).
pub const ESR_EXECUTION_ERROR: u8 = 0x10;
/// EER 100: range error.
pub const EER_RANGE: u32 = 100;

/// One output's settings and state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutputChannel {
    /// Voltage setpoint, V.
    pub volts_set: f64,
    /// Current limit, A.
    pub amps_set: f64,
    /// Output switched on.
    pub on: bool,
    /// Over-voltage trip level, V.
    pub ovp_volts: f64,
    /// Over-current trip level, A.
    pub ocp_amps: f64,
    /// Latched LSR bits (cleared when read).
    pub lsr: u8,
    /// Load resistance, Ω (∞ = open circuit).
    pub load_ohm: f64,
    /// Tripped (OVP/OCP): stays off, `OP<n> 1` is refused until `TRIPRST`.
    pub tripped: bool,
    regulation: u8,
}

impl Default for OutputChannel {
    fn default() -> Self {
        Self {
            volts_set: 1.0,
            amps_set: 1.0,
            on: false,
            ovp_volts: 66.0,
            ocp_amps: 11.0,
            lsr: 0,
            load_ohm: f64::INFINITY,
            tripped: false,
            regulation: 0,
        }
    }
}

impl OutputChannel {
    /// (volts, amps) at the terminals now.
    pub fn measured(&self) -> (f64, f64) {
        if !self.on {
            return (0.0, 0.0);
        }
        let r = self.load_ohm;
        if r.is_nan() || r <= 0.0 {
            // A short (or no sensible load): constant current at 0 V.
            return (0.0, self.amps_set);
        }
        let cv_amps = if r.is_finite() {
            self.volts_set / r
        } else {
            0.0
        };
        let (v, i) = if cv_amps <= self.amps_set {
            (self.volts_set, cv_amps)
        } else {
            (self.amps_set * r, self.amps_set)
        };
        if v * i > MAX_WATTS {
            // Outside the envelope: the output falls to the 180 W hyperbola.
            let i = (MAX_WATTS / r).sqrt();
            return (i * r, i);
        }
        (v, i)
    }

    /// Updates regulation bits and trips after any change.
    fn settle(&mut self) {
        if !self.on {
            self.regulation = 0;
            return;
        }
        let (v, i) = self.measured();
        let mode = if v * i >= MAX_WATTS - 1e-9 {
            lsr::UNREGULATED
        } else if (i - self.amps_set).abs() < 1e-12 && self.load_ohm.is_finite() {
            lsr::CC
        } else {
            lsr::CV
        };
        if mode != self.regulation {
            self.lsr |= mode;
            self.regulation = mode;
        }
        if v > self.ovp_volts {
            self.on = false;
            self.tripped = true;
            self.lsr |= lsr::OVP;
            self.regulation = 0;
        } else if i > self.ocp_amps {
            self.on = false;
            self.tripped = true;
            self.lsr |= lsr::OCP;
            self.regulation = 0;
        }
    }
}

/// The emulated supply.
#[derive(Debug, Clone, PartialEq)]
pub struct CpxDevice {
    /// Outputs 1 and 2.
    pub outputs: [OutputChannel; 2],
    /// Standard event status register (read and cleared by `*ESR?`).
    pub esr: u8,
    /// Execution error register (read and cleared by `EER?`).
    pub eer: u32,
    /// `*IDN?` reply.
    pub identity: String,
}

impl Default for CpxDevice {
    fn default() -> Self {
        Self::new()
    }
}

impl CpxDevice {
    /// A CPX200DP at power-on: both outputs off, 1 V / 1 A, open-circuit loads.
    pub fn new() -> Self {
        Self {
            outputs: [OutputChannel::default(); 2],
            esr: 0x80,
            eer: 0,
            identity: "THURLBY THANDAR, CPX200DP, 510042, 1.00-1.00-4.20".into(),
        }
    }

    /// Connects a load (Ω) to output `n` (1 or 2).
    pub fn set_load(&mut self, n: usize, ohm: f64) {
        if let Some(o) = self.outputs.get_mut(n.wrapping_sub(1)) {
            o.load_ohm = ohm;
            o.settle();
        }
    }

    /// Trips output `n` as an over-current event would (fault injection).
    pub fn trip(&mut self, n: usize) {
        if let Some(o) = self.outputs.get_mut(n.wrapping_sub(1)) {
            o.on = false;
            o.tripped = true;
            o.lsr |= lsr::OCP;
            o.regulation = 0;
        }
    }

    /// One received line (without its LF): the replies, each without CR LF.
    /// Several commands may share the line, separated by `;`.
    pub fn handle_line(&mut self, line: &[u8]) -> Vec<String> {
        // The high bit of each byte is ignored (manual).
        let text: String = line.iter().map(|b| char::from(b & 0x7f)).collect();
        let mut replies = Vec::new();
        for part in text.split(';') {
            let part = part.trim_matches(|c: char| c <= ' ');
            if part.is_empty() {
                continue;
            }
            let (header, args) = match part.find(|c: char| c <= ' ') {
                Some(i) => (&part[..i], part[i..].trim_matches(|c: char| c <= ' ')),
                None => (part, ""),
            };
            match self.execute(&header.to_ascii_uppercase(), args) {
                Ok(Some(reply)) => replies.push(reply),
                Ok(None) => {}
                Err(()) => self.esr |= ESR_COMMAND_ERROR,
            }
        }
        replies
    }

    fn output_of(&mut self, digit: &str) -> Result<&mut OutputChannel, ()> {
        match digit {
            "1" => Ok(&mut self.outputs[0]),
            "2" => Ok(&mut self.outputs[1]),
            _ => Err(()),
        }
    }

    fn range_error(&mut self) {
        self.eer = EER_RANGE;
        self.esr |= ESR_EXECUTION_ERROR;
    }

    /// Executes one command; `Err` is a command error (no reply, ESR bit 5).
    fn execute(&mut self, header: &str, args: &str) -> Result<Option<String>, ()> {
        let value = || args.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or(());
        match header {
            "*IDN?" => return Ok(Some(self.identity.clone())),
            "*RST" => {
                self.outputs = [
                    OutputChannel {
                        load_ohm: self.outputs[0].load_ohm,
                        ..OutputChannel::default()
                    },
                    OutputChannel {
                        load_ohm: self.outputs[1].load_ohm,
                        ..OutputChannel::default()
                    },
                ];
                return Ok(None);
            }
            "*CLS" => {
                self.esr = 0;
                self.eer = 0;
                self.outputs.iter_mut().for_each(|o| o.lsr = 0);
                return Ok(None);
            }
            "*ESR?" => return Ok(Some(std::mem::take(&mut self.esr).to_string())),
            "*OPC?" => return Ok(Some("1".into())),
            "EER?" => return Ok(Some(std::mem::take(&mut self.eer).to_string())),
            "LOCAL" => return Ok(None),
            "TRIPRST" => {
                self.outputs.iter_mut().for_each(|o| o.tripped = false);
                return Ok(None);
            }
            "OPALL" => {
                let on = match args {
                    "0" => false,
                    "1" => true,
                    _ => return Err(()),
                };
                for o in &mut self.outputs {
                    o.on = on && !o.tripped;
                    o.settle();
                }
                return Ok(None);
            }
            _ => {}
        }
        // Per-output commands: NAME<n>[suffix].
        let (name, rest) = header.split_at(header.find(|c: char| c.is_ascii_digit()).ok_or(())?);
        let (digit, suffix) = rest.split_at(1);
        match (name, suffix) {
            ("V", "") | ("V", "V") => {
                let v = value()?;
                if !(0.0..=MAX_VOLTS).contains(&v) {
                    self.range_error();
                    return Ok(None);
                }
                let o = self.output_of(digit)?;
                o.volts_set = (v * 100.0).round() / 100.0;
                o.settle();
                Ok(None)
            }
            ("I", "") => {
                let a = value()?;
                if !(0.0..=MAX_AMPS).contains(&a) {
                    self.range_error();
                    return Ok(None);
                }
                let o = self.output_of(digit)?;
                o.amps_set = (a * 1000.0).round() / 1000.0;
                o.settle();
                Ok(None)
            }
            ("OVP", "") => {
                let v = value()?;
                let o = self.output_of(digit)?;
                o.ovp_volts = v;
                o.settle();
                Ok(None)
            }
            ("OCP", "") => {
                let a = value()?;
                let o = self.output_of(digit)?;
                o.ocp_amps = a;
                o.settle();
                Ok(None)
            }
            ("OP", "") => {
                let on = match args {
                    "0" => false,
                    "1" => true,
                    _ => return Err(()),
                };
                let o = self.output_of(digit)?;
                o.on = on && !o.tripped;
                o.settle();
                Ok(None)
            }
            ("V", "?") => {
                let v = self.output_of(digit)?.volts_set;
                Ok(Some(format!("V{digit} {v:.2}")))
            }
            ("I", "?") => {
                let a = self.output_of(digit)?.amps_set;
                Ok(Some(format!("I{digit} {a:.3}")))
            }
            ("V", "O?") => Ok(Some(format!("{:.2}V", self.output_of(digit)?.measured().0))),
            ("I", "O?") => Ok(Some(format!("{:.3}A", self.output_of(digit)?.measured().1))),
            ("OP", "?") => Ok(Some(u8::from(self.output_of(digit)?.on).to_string())),
            ("OVP", "?") => Ok(Some(format!(
                "VP{digit} {:.2}",
                self.output_of(digit)?.ovp_volts
            ))),
            ("OCP", "?") => Ok(Some(format!(
                "CP{digit} {:.3}",
                self.output_of(digit)?.ocp_amps
            ))),
            ("LSR", "?") => {
                let o = self.output_of(digit)?;
                Ok(Some(std::mem::take(&mut o.lsr).to_string()))
            }
            _ => Err(()),
        }
    }
}
