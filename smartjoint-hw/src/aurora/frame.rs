//! Tracking frames: TX (text) and BX (binary) bodies of reply option 0x0001.

use super::{crc16, parse_text_reply, AuroraError};

/// One handle's tracking data in a frame.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Transform {
    /// A pose: quaternion (q0, qx, qy, qz), position in mm, RMS error in mm.
    Valid {
        /// Scalar-first unit quaternion.
        q: [f64; 4],
        /// Position, mm.
        t_mm: [f64; 3],
        /// Fit error, mm.
        rms_mm: f64,
        /// Port status bits.
        port_status: u32,
        /// Frame number.
        frame: u32,
    },
    /// The sensor is not seen (out of volume, disconnected coil).
    Missing {
        /// Port status bits.
        port_status: u32,
        /// Frame number.
        frame: u32,
    },
    /// The handle is not enabled.
    Disabled,
}

/// A tracking frame: every reported handle and the system status.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// (handle, data) in reply order.
    pub handles: Vec<(u8, Transform)>,
    /// System status bits.
    pub system_status: u16,
}

impl Frame {
    /// The data of `handle`; a handle absent from the frame reads as disabled (ndicapi does so).
    pub fn get(&self, handle: u8) -> Transform {
        self.handles
            .iter()
            .find(|(h, _)| *h == handle)
            .map_or(Transform::Disabled, |(_, t)| *t)
    }

    /// The coil axis of `handle` (unit, tracker coordinates), if it is seen.
    pub fn coil_axis(&self, handle: u8) -> Option<super::geometry::Vec3> {
        match self.get(handle) {
            Transform::Valid { q, .. } => super::geometry::axis(q),
            _ => None,
        }
    }
}

/// A fixed-width signed decimal field: sign + digits, scaled.
fn signed(field: &str, scale: f64) -> Result<f64, AuroraError> {
    let (sign, digits) = field.split_at(1);
    let v: f64 = digits
        .parse::<u32>()
        .map_err(|_| AuroraError::Malformed("TX number"))?
        .into();
    match sign {
        "+" => Ok(v * scale),
        "-" => Ok(-v * scale),
        _ => Err(AuroraError::Malformed("TX sign")),
    }
}

fn hex_field<T: TryFrom<u64>>(s: &str) -> Result<T, AuroraError> {
    u64::from_str_radix(s, 16)
        .ok()
        .and_then(|v| T::try_from(v).ok())
        .ok_or(AuroraError::Malformed("TX hex field"))
}

/// Parses a `TX` body (reply option 0x0001): per handle `HH` + 51 chars of pose
/// (or `MISSING` / `DISABLED`) + port status (8 hex) + frame (8 hex) + LF,
/// then the system status (4 hex).
pub fn parse_tx(body: &str) -> Result<Frame, AuroraError> {
    if !body.is_ascii() {
        return Err(AuroraError::Malformed("TX not ASCII"));
    }
    let mut lines: Vec<&str> = body.split('\n').collect();
    let status = lines.pop().ok_or(AuroraError::Malformed("TX empty"))?;
    let first = lines.first().copied().unwrap_or(status);
    let count = first
        .get(..2)
        .ok_or(AuroraError::Malformed("TX count"))
        .and_then(hex_field::<usize>)?;
    if let Some(l) = lines.first_mut() {
        *l = &l[2..];
    }
    let status_field = if count == 0 {
        status.get(2..)
    } else {
        Some(status)
    };
    let system_status = status_field
        .filter(|s| s.len() == 4)
        .ok_or(AuroraError::Malformed("TX system status"))
        .and_then(hex_field::<u16>)?;
    if lines.len() != count {
        return Err(AuroraError::Malformed("TX handle count"));
    }
    let mut handles = Vec::with_capacity(count);
    for line in lines {
        let handle = line
            .get(..2)
            .ok_or(AuroraError::Malformed("TX handle"))
            .and_then(hex_field::<u8>)?;
        let rest = &line[2..];
        let tail = |s: &str| -> Result<(u32, u32), AuroraError> {
            if s.len() != 16 {
                return Err(AuroraError::Malformed("TX port status and frame"));
            }
            Ok((hex_field(&s[..8])?, hex_field(&s[8..])?))
        };
        let data = if let Some(s) = rest.strip_prefix("MISSING") {
            let (port_status, frame) = tail(s)?;
            Transform::Missing { port_status, frame }
        } else if rest.starts_with("DISABLED") {
            Transform::Disabled
        } else {
            if rest.len() != 51 + 16 || !rest.is_ascii() {
                return Err(AuroraError::Malformed("TX pose length"));
            }
            let q = [
                signed(&rest[0..6], 1e-4)?,
                signed(&rest[6..12], 1e-4)?,
                signed(&rest[12..18], 1e-4)?,
                signed(&rest[18..24], 1e-4)?,
            ];
            let t_mm = [
                signed(&rest[24..31], 0.01)?,
                signed(&rest[31..38], 0.01)?,
                signed(&rest[38..45], 0.01)?,
            ];
            let rms_mm = signed(&rest[45..51], 1e-4)?;
            let (port_status, frame) = tail(&rest[51..])?;
            Transform::Valid {
                q,
                t_mm,
                rms_mm,
                port_status,
                frame,
            }
        };
        handles.push((handle, data));
    }
    Ok(Frame {
        handles,
        system_status,
    })
}

fn fixed(v: f64, scale: f64, digits: usize) -> String {
    let n = (v / scale).round();
    let max = 10f64.powi(digits as i32) - 1.0;
    let n = n.clamp(-max, max);
    format!(
        "{}{:0width$}",
        if n < 0.0 { '-' } else { '+' },
        n.abs() as u64,
        width = digits
    )
}

/// Encodes a `TX` body (reply option 0x0001).
pub fn encode_tx(frame: &Frame) -> String {
    let mut s = format!("{:02X}", frame.handles.len());
    for (h, t) in &frame.handles {
        s.push_str(&format!("{h:02X}"));
        match t {
            Transform::Valid {
                q,
                t_mm,
                rms_mm,
                port_status,
                frame,
            } => {
                for c in q {
                    s.push_str(&fixed(*c, 1e-4, 5));
                }
                for c in t_mm {
                    s.push_str(&fixed(*c, 0.01, 6));
                }
                s.push_str(&fixed(*rms_mm, 1e-4, 5));
                s.push_str(&format!("{port_status:08X}{frame:08X}"));
            }
            Transform::Missing { port_status, frame } => {
                s.push_str(&format!("MISSING{port_status:08X}{frame:08X}"))
            }
            Transform::Disabled => s.push_str("DISABLED"),
        }
        s.push('\n');
    }
    s.push_str(&format!("{:04X}", frame.system_status));
    s
}

/// Start sequence of a binary reply.
pub const BX_START: u16 = 0xA5C4;

struct Reader<'a>(&'a [u8]);

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> Result<[u8; N], AuroraError> {
        let (head, rest) = self
            .0
            .split_first_chunk::<N>()
            .ok_or(AuroraError::Malformed("BX truncated"))?;
        self.0 = rest;
        Ok(*head)
    }
    fn u8(&mut self) -> Result<u8, AuroraError> {
        Ok(self.take::<1>()?[0])
    }
    fn u16(&mut self) -> Result<u16, AuroraError> {
        Ok(u16::from_le_bytes(self.take()?))
    }
    fn u32(&mut self) -> Result<u32, AuroraError> {
        Ok(u32::from_le_bytes(self.take()?))
    }
    fn f32(&mut self) -> Result<f64, AuroraError> {
        Ok(f64::from(f32::from_le_bytes(self.take()?)))
    }
}

/// Parses a whole `BX` reply (header, body, CRC; option 0x0001), checking both CRCs.
/// A text `ERRORxx` reply (as sent outside tracking) is recognised too.
pub fn parse_bx(bytes: &[u8]) -> Result<Frame, AuroraError> {
    let mut frame = Frame {
        handles: Vec::new(),
        system_status: 0,
    };
    parse_bx_into(bytes, &mut frame)?;
    Ok(frame)
}

/// [`parse_bx`] into `frame`, reusing its handle list (no allocation once it
/// has held as many handles). On an error `frame` holds no handles.
pub fn parse_bx_into(bytes: &[u8], frame: &mut Frame) -> Result<(), AuroraError> {
    frame.handles.clear();
    frame.system_status = 0;
    let parsed = fill_bx(bytes, frame);
    if parsed.is_err() {
        frame.handles.clear();
    }
    parsed
}

fn fill_bx(bytes: &[u8], frame: &mut Frame) -> Result<(), AuroraError> {
    if bytes.starts_with(b"ERROR") {
        return parse_text_reply(bytes).map(|_| ());
    }
    let mut r = Reader(bytes);
    if r.u16()? != BX_START {
        return Err(AuroraError::Malformed("BX start sequence"));
    }
    let len = usize::from(r.u16()?);
    let header_crc = r.u16()?;
    let computed = crc16(
        bytes
            .get(..4)
            .ok_or(AuroraError::Malformed("BX truncated"))?,
    );
    if header_crc != computed {
        return Err(AuroraError::Crc {
            received: header_crc,
            computed,
        });
    }
    let body = bytes
        .get(6..6 + len)
        .ok_or(AuroraError::Malformed("BX body truncated"))?;
    let crc_bytes = bytes
        .get(6 + len..8 + len)
        .ok_or(AuroraError::Malformed("BX CRC truncated"))?;
    let received = u16::from_le_bytes([crc_bytes[0], crc_bytes[1]]);
    let computed = crc16(body);
    if received != computed {
        return Err(AuroraError::Crc { received, computed });
    }
    let mut r = Reader(body);
    let count = r.u8()?;
    let handles = &mut frame.handles;
    handles.reserve(usize::from(count));
    for _ in 0..count {
        let handle = r.u8()?;
        let status = r.u8()?;
        let data = match status {
            0x01 => {
                let q = [r.f32()?, r.f32()?, r.f32()?, r.f32()?];
                let t_mm = [r.f32()?, r.f32()?, r.f32()?];
                let rms_mm = r.f32()?;
                Transform::Valid {
                    q,
                    t_mm,
                    rms_mm,
                    port_status: r.u32()?,
                    frame: r.u32()?,
                }
            }
            0x02 => Transform::Missing {
                port_status: r.u32()?,
                frame: r.u32()?,
            },
            0x04 => Transform::Disabled,
            _ => return Err(AuroraError::Malformed("BX handle status")),
        };
        handles.push((handle, data));
    }
    frame.system_status = r.u16()?;
    Ok(())
}

/// Encodes a whole `BX` reply (option 0x0001).
pub fn encode_bx(frame: &Frame) -> Vec<u8> {
    let mut body = vec![frame.handles.len() as u8];
    for (h, t) in &frame.handles {
        body.push(*h);
        match t {
            Transform::Valid {
                q,
                t_mm,
                rms_mm,
                port_status,
                frame,
            } => {
                body.push(0x01);
                for v in q.iter().chain(t_mm.iter()).chain(std::iter::once(rms_mm)) {
                    body.extend_from_slice(&(*v as f32).to_le_bytes());
                }
                body.extend_from_slice(&port_status.to_le_bytes());
                body.extend_from_slice(&frame.to_le_bytes());
            }
            Transform::Missing { port_status, frame } => {
                body.push(0x02);
                body.extend_from_slice(&port_status.to_le_bytes());
                body.extend_from_slice(&frame.to_le_bytes());
            }
            Transform::Disabled => body.push(0x04),
        }
    }
    body.extend_from_slice(&frame.system_status.to_le_bytes());
    let mut out = Vec::with_capacity(body.len() + 8);
    out.extend_from_slice(&BX_START.to_le_bytes());
    out.extend_from_slice(&(body.len() as u16).to_le_bytes());
    let header_crc = crc16(&out);
    out.extend_from_slice(&header_crc.to_le_bytes());
    let body_crc = crc16(&body);
    out.extend_from_slice(&body);
    out.extend_from_slice(&body_crc.to_le_bytes());
    out
}
