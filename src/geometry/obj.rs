//! Wavefront OBJ reader: `v` and `f` statements (polygons fan-triangulated, negative
//! relative indices, `i`, `i/j`, `i//k`, `i/j/k`); everything else that OBJ defines is
//! ignored. Errors name the line.

use super::error::{Location, ParseError};
use super::load::{Format, MeshBuilder, Parsed};
use super::stl::{parse_number, show};

/// OBJ statements that carry nothing a triangle mesh needs.
const IGNORED: &[&str] = &[
    "vt", "vn", "vp", "g", "o", "s", "usemtl", "mtllib", "l", "p", "mg", "lod", "maplib",
    "usemap", "shadow_obj", "trace_obj", "bevel", "c_interp", "d_interp", "cstype", "deg",
    "bmat", "step", "curv", "curv2", "surf", "parm", "trim", "hole", "scrv", "sp", "end", "con",
    "ctech", "stech", "call", "csh",
];

/// Reads an OBJ file; coordinates are multiplied by `scale` (mm per unit).
pub(crate) fn parse(bytes: &[u8], scale: f64) -> Result<Parsed, ParseError> {
    let mut builder = MeshBuilder::new(scale, bytes.len() / 32);
    let mut positions: Vec<[f64; 3]> = Vec::with_capacity(bytes.len() / 64);
    let mut face: Vec<usize> = Vec::with_capacity(8);
    let mut joined: Vec<u8> = Vec::new();
    let mut lines = bytes.split(|&b| b == b'\n').enumerate();
    while let Some((index, first)) = lines.next() {
        let line_no = index + 1;
        let mut line = first;
        if let Some(head) = continued(first) {
            // `\` at the end of a line joins it with the next one.
            joined.clear();
            joined.extend_from_slice(head);
            joined.push(b' ');
            for (_, next) in lines.by_ref() {
                match continued(next) {
                    Some(more) => {
                        joined.extend_from_slice(more);
                        joined.push(b' ');
                    }
                    None => {
                        joined.extend_from_slice(next);
                        break;
                    }
                }
            }
            line = &joined;
        }
        let mut tokens = line
            .split(|b| b.is_ascii_whitespace())
            .filter(|t| !t.is_empty())
            .take_while(|t| !t.starts_with(b"#"));
        let Some(keyword) = tokens.next() else {
            continue;
        };
        match keyword {
            b"v" => {
                let mut p = [0.0; 3];
                for (k, c) in p.iter_mut().enumerate() {
                    let token = tokens.next().ok_or_else(|| {
                        (
                            Location::Line(line_no),
                            format!("vertex has {k} coordinate(s), needs 3"),
                        )
                    })?;
                    let raw = parse_number(token, line_no)?;
                    *c = builder.to_mm(raw).ok_or_else(|| {
                        (
                            Location::Line(line_no),
                            format!("coordinate '{}' is too large", show(token)),
                        )
                    })?;
                }
                // An optional weight `w` (or vertex colours) may follow; they are not used.
                positions.push(p);
            }
            b"f" => {
                face.clear();
                for token in tokens {
                    face.push(resolve(token, positions.len(), line_no)?);
                }
                if face.len() < 3 {
                    return Err((
                        Location::Line(line_no),
                        format!("face has {} vertex/vertices, needs at least 3", face.len()),
                    ));
                }
                for w in face.get(1..).unwrap_or_default().windows(2) {
                    let corner = |i: usize| positions.get(i).copied().unwrap_or_default();
                    builder
                        .push_triangle([corner(face[0]), corner(w[0]), corner(w[1])])
                        .map_err(|m| (Location::Line(line_no), m))?;
                }
            }
            other if IGNORED.iter().any(|k| k.as_bytes() == other) => {}
            other => {
                return Err((
                    Location::Line(line_no),
                    format!("unknown OBJ statement '{}'", show(other)),
                ))
            }
        }
    }
    Ok(Parsed {
        builder,
        format: Format::Obj,
        warnings: Vec::new(),
    })
}

/// The line without its trailing `\` (and CR / spaces), if it ends with one.
fn continued(line: &[u8]) -> Option<&[u8]> {
    let end = line
        .iter()
        .rposition(|b| !b.is_ascii_whitespace())
        .map_or(0, |i| i + 1);
    let trimmed = line.get(..end)?;
    trimmed.strip_suffix(b"\\")
}

/// A face corner (`i`, `i/j`, `i//k`, `i/j/k`) to a 0-based vertex index, checked against
/// the `defined` vertices so far; negative indices count back from the last one.
fn resolve(token: &[u8], defined: usize, line_no: usize) -> Result<usize, ParseError> {
    let err = |message: String| (Location::Line(line_no), message);
    let index_text = token.split(|&b| b == b'/').next().unwrap_or_default();
    let index: i64 = std::str::from_utf8(index_text)
        .ok()
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| err(format!("bad vertex index '{}'", show(token))))?;
    let defined_i = i64::try_from(defined).unwrap_or(i64::MAX);
    let resolved = match index {
        0 => return Err(err("vertex index 0 is invalid (OBJ indices start at 1)".into())),
        i if i > 0 => i - 1,
        i => defined_i.saturating_add(i),
    };
    if resolved < 0 || resolved >= defined_i {
        return Err(err(format!(
            "vertex index {index} is out of range: {defined} vertices are defined before this line"
        )));
    }
    usize::try_from(resolved).map_err(|_| err(format!("vertex index {index} is out of range")))
}
