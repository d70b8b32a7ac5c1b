//! Bytes to text: byte-order marks, UTF-8, UTF-16 and the Windows-1252 fallback, and
//! the refusal of content that is not text at all.

use std::borrow::Cow;

use serde::Serialize;

use super::error::IngestError;

/// How the upload's bytes were turned into text.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum TextEncoding {
    #[serde(rename = "utf-8")]
    Utf8,
    #[serde(rename = "utf-8-bom")]
    Utf8Bom,
    #[serde(rename = "utf-16le")]
    Utf16Le,
    #[serde(rename = "utf-16be")]
    Utf16Be,
    /// Used when the bytes are not valid UTF-8 and carry no BOM (spreadsheet "ANSI").
    #[serde(rename = "windows-1252")]
    Windows1252,
}

/// File signatures of formats students upload by mistake.
const MAGIC: &[(&[u8], &str)] = &[
    (b"\x1f\x8b", "a gzip-compressed file"),
    (b"PK\x03\x04", "a ZIP archive (or an .xlsx/.docx document)"),
    (b"PK\x05\x06", "an empty ZIP archive"),
    (b"\x89PNG", "a PNG image"),
    (b"%PDF", "a PDF document"),
    (b"\xff\xd8\xff", "a JPEG image"),
    (b"\xd0\xcf\x11\xe0", "an old Office document (.xls/.doc)"),
    (b"7z\xbc\xaf", "a 7-Zip archive"),
    (b"Rar!", "a RAR archive"),
];

/// Decodes the upload. The returned text has no BOM.
pub fn decode(bytes: &[u8]) -> Result<(Cow<'_, str>, TextEncoding), IngestError> {
    if let Some((_, kind)) = MAGIC.iter().find(|(magic, _)| bytes.starts_with(magic)) {
        return Err(IngestError::BinaryContent { kind });
    }
    let (text, encoding) = if let Some(rest) = bytes.strip_prefix(b"\xff\xfe") {
        (
            utf16(encoding_rs::UTF_16LE, rest, "UTF-16LE")?,
            TextEncoding::Utf16Le,
        )
    } else if let Some(rest) = bytes.strip_prefix(b"\xfe\xff") {
        (
            utf16(encoding_rs::UTF_16BE, rest, "UTF-16BE")?,
            TextEncoding::Utf16Be,
        )
    } else if bytes.contains(&0) {
        return Err(IngestError::BinaryContent {
            kind: "binary data (it contains NUL bytes; UTF-16 text needs a byte-order mark)",
        });
    } else if let Some(rest) = bytes.strip_prefix(b"\xef\xbb\xbf") {
        match utf8_or_1252(rest) {
            (text, TextEncoding::Utf8) => (text, TextEncoding::Utf8Bom),
            other => other,
        }
    } else {
        utf8_or_1252(bytes)
    };
    if text.bytes().any(is_binary_control) {
        return Err(IngestError::BinaryContent {
            kind: "binary data (it contains control characters)",
        });
    }
    Ok((text, encoding))
}

fn utf16<'a>(
    encoding: &'static encoding_rs::Encoding,
    rest: &'a [u8],
    name: &'static str,
) -> Result<Cow<'a, str>, IngestError> {
    encoding
        .decode_without_bom_handling_and_without_replacement(rest)
        .ok_or(IngestError::InvalidEncoding { encoding: name })
}

fn utf8_or_1252(bytes: &[u8]) -> (Cow<'_, str>, TextEncoding) {
    match std::str::from_utf8(bytes) {
        Ok(text) => (Cow::Borrowed(text), TextEncoding::Utf8),
        Err(_) => {
            let (text, _) = encoding_rs::WINDOWS_1252.decode_without_bom_handling(bytes);
            (text, TextEncoding::Windows1252)
        }
    }
}

/// C0 controls other than tab, line feed, carriage return and form feed never occur in
/// a text export; NUL inside UTF-16 text is caught here too.
fn is_binary_control(b: u8) -> bool {
    b < 0x20 && !matches!(b, b'\t' | b'\n' | b'\r' | 0x0c)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kind_of(bytes: &[u8]) -> &'static str {
        match decode(bytes) {
            Err(IngestError::BinaryContent { kind }) => kind,
            other => panic!("expected binary_content, got {other:?}"),
        }
    }

    #[test]
    fn plain_ascii_is_borrowed_utf8() {
        let (text, enc) = decode(b"t\ty\r\n").unwrap();
        assert!(matches!(text, Cow::Borrowed("t\ty\r\n")));
        assert_eq!(enc, TextEncoding::Utf8);
    }

    #[test]
    fn strips_the_utf8_bom() {
        let (text, enc) = decode("\u{feff}t;\u{3b8}".as_bytes()).unwrap();
        assert_eq!((&*text, enc), ("t;\u{3b8}", TextEncoding::Utf8Bom));
    }

    #[test]
    fn decodes_utf16_in_both_byte_orders() {
        let le: Vec<u8> = [0xff, 0xfe]
            .into_iter()
            .chain("t\u{3b8}".encode_utf16().flat_map(u16::to_le_bytes))
            .collect();
        let be: Vec<u8> = [0xfe, 0xff]
            .into_iter()
            .chain("t\u{3b8}".encode_utf16().flat_map(u16::to_be_bytes))
            .collect();
        assert_eq!(
            decode(&le).unwrap(),
            (Cow::from("t\u{3b8}"), TextEncoding::Utf16Le)
        );
        assert_eq!(
            decode(&be).unwrap(),
            (Cow::from("t\u{3b8}"), TextEncoding::Utf16Be)
        );
    }

    #[test]
    fn rejects_utf16_with_an_odd_byte_count() {
        let e = decode(&[0xff, 0xfe, b't', 0, b'x']).unwrap_err();
        assert_eq!(e.code(), "invalid_encoding");
    }

    #[test]
    fn falls_back_to_windows_1252() {
        // 0xB0 is the degree sign and 0xE7 is "ç" in Windows-1252.
        let (text, enc) = decode(b"t;\xe7;\xb0").unwrap();
        assert_eq!(
            (&*text, enc),
            ("t;\u{e7};\u{b0}", TextEncoding::Windows1252)
        );
    }

    #[test]
    fn rejects_compressed_and_document_signatures() {
        assert!(kind_of(b"\x1f\x8b\x08\x00rest").contains("gzip"));
        assert!(kind_of(b"PK\x03\x04rest").contains("ZIP"));
        assert!(kind_of(b"\x89PNG\r\n\x1a\n").contains("PNG"));
        assert!(kind_of(b"%PDF-1.7\n").contains("PDF"));
    }

    #[test]
    fn rejects_nul_bytes_without_a_utf16_bom() {
        assert!(kind_of(b"t\0\ty\0").contains("NUL"));
    }

    #[test]
    fn rejects_other_control_characters() {
        assert!(kind_of(b"t\ty\n0\x01\t1\n").contains("control"));
    }
}
