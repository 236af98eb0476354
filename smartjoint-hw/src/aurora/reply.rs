//! Text replies: framing, the CRC check, `ERRORxx`, and the PHSR body.

use super::{crc16, hex_u16, AuroraError};

/// Frames a text reply: body + CRC + CR.
pub fn frame_reply(body: &str) -> Vec<u8> {
    let mut out = body.as_bytes().to_vec();
    out.extend_from_slice(format!("{:04X}", crc16(body.as_bytes())).as_bytes());
    out.push(b'\r');
    out
}

/// Checks a text reply (with or without its CR) and returns its body.
/// `ERRORxx` becomes [`AuroraError::Device`].
pub fn parse_text_reply(bytes: &[u8]) -> Result<String, AuroraError> {
    let bytes = bytes.strip_suffix(b"\r").unwrap_or(bytes);
    if bytes.len() < 4 {
        return Err(AuroraError::Malformed("shorter than a CRC"));
    }
    let (body, crc) = bytes.split_at(bytes.len() - 4);
    let received = hex_u16(crc).ok_or(AuroraError::Malformed("CRC is not hex"))?;
    let computed = crc16(body);
    if received != computed {
        return Err(AuroraError::Crc { received, computed });
    }
    let body = std::str::from_utf8(body).map_err(|_| AuroraError::Malformed("not text"))?;
    if let Some(code) = body.strip_prefix("ERROR") {
        let code = code
            .get(..2)
            .and_then(|c| u8::from_str_radix(c, 16).ok())
            .ok_or(AuroraError::Malformed("error code"))?;
        return Err(AuroraError::Device(code));
    }
    Ok(body.to_string())
}

/// A port handle and its status bits (`PHSR`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PortHandle {
    /// Handle number.
    pub handle: u8,
    /// Status: 0x01 occupied, 0x10 initialized, 0x20 enabled.
    pub status: u16,
}

/// Parses a `PHSR` body: `NN` then NN × (`HH` + `SSS`).
pub fn parse_phsr(body: &str) -> Result<Vec<PortHandle>, AuroraError> {
    if !body.is_ascii() {
        return Err(AuroraError::Malformed("PHSR not ASCII"));
    }
    let b = body.as_bytes();
    let count = b
        .get(..2)
        .and_then(|d| std::str::from_utf8(d).ok())
        .and_then(|d| usize::from_str_radix(d, 16).ok());
    let count = count.ok_or(AuroraError::Malformed("PHSR count"))?;
    if b.len() < 2 + count * 5 {
        return Err(AuroraError::Malformed("PHSR truncated"));
    }
    (0..count)
        .map(|i| {
            let rec = &body[2 + i * 5..2 + i * 5 + 5];
            let handle = u8::from_str_radix(&rec[..2], 16)
                .map_err(|_| AuroraError::Malformed("PHSR handle"))?;
            let status = u16::from_str_radix(&rec[2..], 16)
                .map_err(|_| AuroraError::Malformed("PHSR status"))?;
            Ok(PortHandle { handle, status })
        })
        .collect()
}

/// Encodes a `PHSR` body.
pub fn encode_phsr(handles: &[PortHandle]) -> String {
    let mut s = format!("{:02X}", handles.len());
    for h in handles {
        s.push_str(&format!("{:02X}{:03X}", h.handle, h.status));
    }
    s
}
