//! The per-tick trace the harness writes: `trace.csv`, one row per servo tick, in the
//! part's own frame.

use std::fmt::Write as _;

use crate::haptics::ServoOutput;
use crate::math::{Isometry, Point, Vector};

/// The exact header line.
pub const HEADER: &str = "t,hip_x,hip_y,hip_z,proxy_x,proxy_y,proxy_z,fx,fy,fz,contact";

/// Accumulates CSV rows in memory (the harness is not the servo thread).
#[derive(Clone, Debug)]
pub struct Trace {
    text: String,
    rows: usize,
}

impl Default for Trace {
    fn default() -> Self {
        Trace::new()
    }
}

impl Trace {
    pub fn new() -> Trace {
        let mut text = String::with_capacity(1 << 16);
        text.push_str(HEADER);
        text.push('\n');
        Trace { text, rows: 0 }
    }

    /// Adds one tick; `to_part` maps machine-frame output into the part frame.
    pub fn push(&mut self, tick: u64, out: &ServoOutput, to_part: &Isometry) {
        let hip = to_part * out.hip;
        let proxy = to_part * out.proxy;
        let force = to_part * out.force;
        let _ = write!(self.text, "{}.{:03}", tick / 1000, tick % 1000);
        push_point(&mut self.text, &hip);
        push_point(&mut self.text, &proxy);
        push_vector(&mut self.text, &force);
        self.text.push(',');
        self.text.push_str(out.contact.label());
        self.text.push('\n');
        self.rows += 1;
    }

    pub fn rows(&self) -> usize {
        self.rows
    }

    pub fn as_str(&self) -> &str {
        &self.text
    }
}

fn push_point(s: &mut String, p: &Point) {
    push_vector(s, &p.coords)
}

fn push_vector(s: &mut String, v: &Vector) {
    for c in v.iter() {
        s.push(',');
        s.push_str(&fixed6(*c));
    }
}

/// Six decimals, never "-0.000000".
pub fn fixed6(x: f64) -> String {
    let s = format!("{:.6}", x);
    if s.starts_with('-') && s[1..].bytes().all(|b| b == b'0' || b == b'.') {
        s[1..].to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed6_has_no_negative_zero() {
        assert_eq!(fixed6(-0.0), "0.000000");
        assert_eq!(fixed6(-1e-9), "0.000000");
        assert_eq!(fixed6(-1.5), "-1.500000");
        assert_eq!(fixed6(2.0), "2.000000");
    }
}
