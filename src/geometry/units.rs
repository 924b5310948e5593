//! Length units of part files. Everything inside HVCMM is millimetres.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// The unit a part file's coordinates are written in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Units {
    #[default]
    Mm,
    Cm,
    M,
    In,
}

impl Units {
    /// Millimetres per file unit.
    pub fn to_mm(self) -> f64 {
        match self {
            Units::Mm => 1.0,
            Units::Cm => 10.0,
            Units::M => 1000.0,
            Units::In => 25.4,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Units::Mm => "mm",
            Units::Cm => "cm",
            Units::M => "m",
            Units::In => "in",
        }
    }
}

impl fmt::Display for Units {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Units {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "mm" | "millimetre" | "millimeter" | "millimetres" | "millimeters" => Ok(Units::Mm),
            "cm" => Ok(Units::Cm),
            "m" | "metre" | "meter" | "metres" | "meters" => Ok(Units::M),
            "in" | "inch" | "inches" => Ok(Units::In),
            other => Err(format!("unknown unit '{other}' (expected mm, cm, m or in)")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_scales() {
        assert_eq!("IN".parse::<Units>().unwrap().to_mm(), 25.4);
        assert_eq!("mm".parse::<Units>().unwrap(), Units::Mm);
        assert!("furlong".parse::<Units>().is_err());
    }
}
