//! Base62 (`0-9A-Za-z`) of fixed-width big-endian numbers: the alphabet of tokens and
//! secrets, safe in URLs, headers, file names and a double-click selection.

const ALPHABET: &[u8; 62] = b"0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz";

/// The value of one base62 digit.
fn digit(c: u8) -> Option<u8> {
    match c {
        b'0'..=b'9' => Some(c - b'0'),
        b'A'..=b'Z' => Some(c - b'A' + 10),
        b'a'..=b'z' => Some(c - b'a' + 36),
        _ => None,
    }
}

/// `bytes` (a big-endian number) as exactly `width` base62 digits, zero-padded.
///
/// # Panics
/// When the number needs more than `width` digits (a caller's sizing mistake).
pub(super) fn encode(bytes: &[u8], width: usize) -> String {
    let mut number = bytes.to_vec();
    let mut digits = vec![b'0'; width];
    for slot in digits.iter_mut().rev() {
        // Long division of the whole number by 62; the remainder is the next digit.
        let mut remainder = 0u32;
        for byte in &mut number {
            let value = (remainder << 8) | u32::from(*byte);
            *byte = u8::try_from(value / 62).expect("a quotient digit is below 256");
            remainder = value % 62;
        }
        *slot = ALPHABET[remainder as usize];
    }
    assert!(
        number.iter().all(|b| *b == 0),
        "{} bytes do not fit in {width} base62 digits",
        bytes.len()
    );
    String::from_utf8(digits).expect("the alphabet is ASCII")
}

/// The `N`-byte big-endian number written by `text`, or `None` when a character is not
/// base62 or the number does not fit in `N` bytes.
pub(super) fn decode<const N: usize>(text: &str) -> Option<[u8; N]> {
    let mut number = [0u8; N];
    for c in text.bytes() {
        // number = number * 62 + digit
        let mut carry = u32::from(digit(c)?);
        for byte in number.iter_mut().rev() {
            let value = u32::from(*byte) * 62 + carry;
            *byte = (value & 0xff) as u8;
            carry = value >> 8;
        }
        if carry != 0 {
            return None;
        }
    }
    Some(number)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip_at_fixed_width() {
        assert_eq!(encode(&[0, 0], 3), "000");
        assert_eq!(encode(&[0, 61], 3), "00z");
        assert_eq!(encode(&[0, 62], 3), "010");
        let max = [0xff; 32];
        let text = encode(&max, 43);
        assert_eq!(text.len(), 43);
        assert_eq!(decode::<32>(&text), Some(max));
        assert_eq!(
            decode::<4>(&encode(&u32::MAX.to_be_bytes(), 6)),
            Some([0xff; 4])
        );
    }

    #[test]
    fn foreign_characters_and_overflow_are_refused() {
        assert_eq!(decode::<2>("0-1"), None);
        assert_eq!(decode::<1>("47"), Some([255])); // 4·62 + 7
        assert_eq!(decode::<1>("48"), None); // 256
        assert_eq!(decode::<1>("zz"), None); // 3843 > 255
    }
}
