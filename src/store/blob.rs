//! Sample arrays as BLOBs: little-endian IEEE-754 f64, 8 bytes a value, no header.

/// Encodes samples as little-endian f64 bytes.
#[must_use]
pub fn encode(values: &[f64]) -> Vec<u8> {
    let mut out = Vec::with_capacity(values.len() * 8);
    for v in values {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}

/// Decodes little-endian f64 bytes; `None` when the length is not a multiple of 8.
#[must_use]
pub fn decode(bytes: &[u8]) -> Option<Vec<f64>> {
    let chunks = bytes.chunks_exact(8);
    if !chunks.remainder().is_empty() {
        return None;
    }
    Some(
        chunks
            .map(|c| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_exactly() {
        let values = [0.0, -0.0, 1.0 / 3.0, 1e-300, -2.5e300, f64::MIN_POSITIVE];
        let back = decode(&encode(&values)).unwrap();
        assert_eq!(
            values.map(f64::to_bits).to_vec(),
            back.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        );
    }

    #[test]
    fn rejects_a_truncated_blob() {
        assert!(decode(&[0u8; 12]).is_none());
    }
}
