//! Text encodings DMIS files arrive in: UTF-8, UTF-8 with a byte-order mark, Latin-1.

use serde::{Deserialize, Serialize};

/// How a program's bytes were decoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Encoding {
    /// Valid UTF-8 without a byte-order mark (plain ASCII included).
    Utf8,
    /// UTF-8 starting with the byte-order mark EF BB BF (removed).
    Utf8Bom,
    /// Not valid UTF-8: read as ISO 8859-1, one character per byte.
    Latin1,
}

impl Encoding {
    /// Human-readable name.
    pub fn name(self) -> &'static str {
        match self {
            Encoding::Utf8 => "UTF-8",
            Encoding::Utf8Bom => "UTF-8 with BOM",
            Encoding::Latin1 => "Latin-1",
        }
    }
}

/// Decodes program bytes: a UTF-8 BOM is removed; bytes that are not valid UTF-8 are read
/// as Latin-1 (every byte is a character there, so decoding never fails).
pub fn decode(bytes: &[u8]) -> (String, Encoding) {
    if let Some(rest) = bytes.strip_prefix(&[0xEF, 0xBB, 0xBF]) {
        if let Ok(s) = std::str::from_utf8(rest) {
            return (s.to_string(), Encoding::Utf8Bom);
        }
    }
    match std::str::from_utf8(bytes) {
        Ok(s) => (s.to_string(), Encoding::Utf8),
        Err(_) => (bytes.iter().map(|&b| b as char).collect(), Encoding::Latin1),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_three_encodings_are_told_apart() {
        let word = "F(MESSPUNKT_Ä)=FEAT/POINT";
        assert_eq!(decode(word.as_bytes()), (word.to_string(), Encoding::Utf8));
        let mut bom = vec![0xEF, 0xBB, 0xBF];
        bom.extend_from_slice(word.as_bytes());
        assert_eq!(decode(&bom), (word.to_string(), Encoding::Utf8Bom));
        let latin1: Vec<u8> = word.chars().map(|c| c as u32 as u8).collect();
        assert_eq!(decode(&latin1), (word.to_string(), Encoding::Latin1));
    }
}
