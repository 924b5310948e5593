//! STL reader: binary and ASCII, told apart by content and size (never by the word
//! "solid" alone: many binary files start with it).

use super::error::{LoadWarning, Location, ParseError};
use super::load::{Format, MeshBuilder, Parsed};
use super::parallel::{join, two_cores};

/// Bytes before the first binary triangle record: 80-byte header + u32 count.
const HEADER: u64 = 84;
/// Bytes per binary triangle record: normal, 3 vertices (12 f32), u16 attribute.
const RECORD: u64 = 50;
/// How much of the start of a file is checked for being text.
const TEXT_PROBE: usize = 1024;

/// Which STL flavour `bytes` holds: binary when the size is exactly what the header count
/// says; otherwise ASCII if it starts (after whitespace) with "solid", any case, and the
/// start of the file is text; otherwise binary (whose size check then reports the problem).
pub fn detect(bytes: &[u8]) -> Format {
    if let Some(n) = declared_count(bytes) {
        if bytes.len() as u64 == HEADER + RECORD * u64::from(n) {
            return Format::BinaryStl;
        }
    }
    let start = bytes
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(bytes.len());
    let rest = bytes.get(start..).unwrap_or_default();
    let keyword = rest
        .get(..5)
        .is_some_and(|k| k.eq_ignore_ascii_case(b"solid"));
    let after = rest.get(5).is_none_or(|b| b.is_ascii_whitespace());
    if keyword && after && looks_like_text(bytes) {
        Format::AsciiStl
    } else {
        Format::BinaryStl
    }
}

/// True when the file's size is exactly what its binary header's triangle count says.
pub(crate) fn is_exact_binary(bytes: &[u8]) -> bool {
    declared_count(bytes).is_some_and(|n| bytes.len() as u64 == HEADER + RECORD * u64::from(n))
}

/// Reads an STL file of either flavour; coordinates are multiplied by `scale` (mm per unit).
pub(crate) fn parse(bytes: &[u8], scale: f64) -> Result<Parsed, ParseError> {
    match detect(bytes) {
        Format::AsciiStl => parse_ascii(bytes, scale),
        _ => parse_binary(bytes, scale),
    }
}

/// The u32 triangle count at bytes 80..84, if the file is that long.
fn declared_count(bytes: &[u8]) -> Option<u32> {
    let b: [u8; 4] = bytes.get(80..84)?.try_into().ok()?;
    Some(u32::from_le_bytes(b))
}

/// No control bytes other than tab, CR, LF in the first [`TEXT_PROBE`] bytes.
fn looks_like_text(bytes: &[u8]) -> bool {
    let probe = bytes.get(..TEXT_PROBE).unwrap_or(bytes);
    probe
        .iter()
        .all(|&b| matches!(b, b'\t' | b'\n' | b'\r') || (b >= 0x20 && b != 0x7f))
}

fn parse_binary(bytes: &[u8], scale: f64) -> Result<Parsed, ParseError> {
    parse_binary_with(bytes, scale, PARALLEL_PARSE_MIN)
}

/// [`parse_binary`], reading two halves on two threads from `parallel_min` triangles.
fn parse_binary_with(bytes: &[u8], scale: f64, parallel_min: usize) -> Result<Parsed, ParseError> {
    let len = bytes.len() as u64;
    if len == 0 {
        return Err((Location::Whole, "the file is empty".into()));
    }
    let hint = if looks_like_text(bytes) {
        " (the file is text but not an ASCII STL: it does not start with \"solid\")"
    } else {
        ""
    };
    let Some(n) = declared_count(bytes) else {
        return Err((
            Location::Byte(len),
            format!(
                "the file is only {len} bytes, shorter than the 84-byte binary STL header{hint}"
            ),
        ));
    };
    let expected = HEADER + RECORD * u64::from(n);
    if len < expected {
        let complete = (len - HEADER) / RECORD;
        return Err((
            Location::Byte(len),
            format!(
                "truncated binary STL: the header declares {n} triangles ({expected} bytes) \
                 but the triangle data stops at byte {len}, after {complete} complete triangle(s){hint}"
            ),
        ));
    }
    let extra = len - expected;
    if extra >= RECORD {
        return Err((
            Location::Byte(expected),
            format!(
                "the header declares {n} triangles ({expected} bytes) but the file is {len} bytes \
                 (room for {} triangles): the triangle count disagrees with the file size{hint}",
                (len - HEADER) / RECORD
            ),
        ));
    }
    // `expected <= len`, so both the data slice and the reservation are bounded by the file.
    let data = usize::try_from(expected)
        .ok()
        .and_then(|end| bytes.get(HEADER as usize..end))
        .unwrap_or_default();
    let records = data.len() / RECORD as usize;
    let builder = if records >= parallel_min.max(2) && two_cores() {
        // Two halves on two threads, then merged: the vertices keep their first-occurrence
        // order, so the mesh is the one a single pass gives; the first half's error, if
        // any, is the file's first.
        let half = records / 2;
        let (front, back) = data.split_at(half * RECORD as usize);
        let (first, second) = join(
            true,
            || read_records(front, 0, scale),
            || read_records(back, half, scale),
        );
        let mut builder = first?;
        builder
            .merge(second?)
            .map_err(|m| (Location::Byte(HEADER + RECORD * half as u64), m))?;
        builder
    } else {
        read_records(data, 0, scale)?
    };
    let mut warnings = Vec::new();
    if extra > 0 {
        warnings.push(LoadWarning::TrailingBytes(extra));
    }
    Ok(Parsed {
        builder,
        format: Format::BinaryStl,
        warnings,
        faces: None,
        units: None,
    })
}

/// From this many triangles a binary STL is read as two halves on two threads.
const PARALLEL_PARSE_MIN: usize = 200_000;

/// Reads whole binary triangle records (`data`, the first of them record `first` of the
/// file) into a new builder; errors give the file's byte offset and triangle number.
fn read_records(data: &[u8], first: usize, scale: f64) -> Result<MeshBuilder, ParseError> {
    let mut builder = MeshBuilder::new(scale, data.len() / RECORD as usize);
    read_records_into(&mut builder, data, first)?;
    Ok(builder)
}

/// [`read_records`] into `builder`.
fn read_records_into(
    builder: &mut MeshBuilder,
    data: &[u8],
    first: usize,
) -> Result<(), ParseError> {
    for (i, record) in data.chunks_exact(RECORD as usize).enumerate() {
        let i = first + i;
        let offset = HEADER + RECORD * i as u64;
        let mut corners = [[0.0; 3]; 3];
        for (v, corner) in corners.iter_mut().enumerate() {
            for (k, c) in corner.iter_mut().enumerate() {
                let at = 12 + 12 * v + 4 * k;
                let raw = record
                    .get(at..at + 4)
                    .and_then(|b| <[u8; 4]>::try_from(b).ok())
                    .map(f32::from_le_bytes)
                    .unwrap_or(f32::NAN);
                let mm = builder.to_mm(f64::from(raw));
                *c = mm.ok_or_else(|| {
                    (
                        Location::Byte(offset + at as u64),
                        format!(
                            "triangle {}, vertex {}: {} coordinate is {} (not a finite number of at most 1e10 mm)",
                            i + 1,
                            v + 1,
                            ["x", "y", "z"][k],
                            raw
                        ),
                    )
                })?;
            }
        }
        builder
            .push_triangle(corners)
            .map_err(|m| (Location::Byte(offset), m))?;
    }
    Ok(())
}

/// Where the ASCII parser is in the `solid / facet / outer loop / vertex` nesting.
#[derive(Clone, Copy, PartialEq)]
enum State {
    Outside,
    Solid,
    Facet,
    Loop,
    LoopDone,
}

fn parse_ascii(bytes: &[u8], scale: f64) -> Result<Parsed, ParseError> {
    let mut builder = MeshBuilder::new(scale, bytes.len() / 256);
    let mut state = State::Outside;
    let (mut solid_line, mut facet_line, mut last_line) = (0, 0, 0);
    let mut polygons = 0;
    let mut corners: Vec<[f64; 3]> = Vec::with_capacity(4);
    for (index, line) in bytes.split(|&b| b == b'\n').enumerate() {
        let line_no = index + 1;
        let mut tokens = line
            .split(|b| b.is_ascii_whitespace())
            .filter(|t| !t.is_empty());
        let Some(keyword) = tokens.next() else {
            continue;
        };
        last_line = line_no;
        // The rest of `solid`, `endsolid` (names) and `facet normal` lines is not used.
        let is = |word: &str| keyword.eq_ignore_ascii_case(word.as_bytes());
        let unexpected = |wanted: &str| {
            (
                Location::Line(line_no),
                format!("expected {wanted} but found '{}'", show(keyword)),
            )
        };
        state = match state {
            State::Outside if is("solid") => {
                solid_line = line_no;
                State::Solid
            }
            State::Outside => return Err(unexpected("'solid' or the end of the file")),
            State::Solid if is("facet") => {
                facet_line = line_no;
                State::Facet
            }
            State::Solid if is("endsolid") => State::Outside,
            State::Solid => return Err(unexpected("'facet' or 'endsolid'")),
            State::Facet if is("outer") => {
                match tokens.next() {
                    Some(t) if t.eq_ignore_ascii_case(b"loop") => {}
                    _ => return Err(unexpected("'outer loop'")),
                }
                no_more(&mut tokens, line_no, "'outer loop'")?;
                corners.clear();
                State::Loop
            }
            State::Facet => return Err(unexpected("'outer loop'")),
            State::Loop if is("vertex") => {
                let p = parse_vertex(&mut tokens, line_no, &builder)?;
                no_more(&mut tokens, line_no, "the three vertex coordinates")?;
                corners.push(p);
                State::Loop
            }
            State::Loop if is("endloop") => {
                if corners.len() < 3 {
                    return Err((
                        Location::Line(line_no),
                        format!(
                            "the facet starting on line {facet_line} has only {} vertex/vertices, needs 3",
                            corners.len()
                        ),
                    ));
                }
                if corners.len() > 3 {
                    polygons += 1;
                }
                for w in corners.get(1..).unwrap_or_default().windows(2) {
                    builder
                        .push_triangle([corners[0], w[0], w[1]])
                        .map_err(|m| (Location::Line(line_no), m))?;
                }
                State::LoopDone
            }
            State::Loop => return Err(unexpected("'vertex' or 'endloop'")),
            State::LoopDone if is("endfacet") => State::Solid,
            State::LoopDone => return Err(unexpected("'endfacet'")),
        };
    }
    let eof = Location::Line(last_line.max(1));
    match state {
        State::Outside if solid_line == 0 => {
            Err((eof, "no 'solid' found: not an ASCII STL file".into()))
        }
        State::Outside => {
            let mut warnings = Vec::new();
            if polygons > 0 {
                warnings.push(LoadWarning::PolygonFacets(polygons));
            }
            Ok(Parsed {
                builder,
                format: Format::AsciiStl,
                warnings,
                faces: None,
                units: None,
            })
        }
        State::Solid => Err((
            eof,
            format!("the file ends inside the solid started on line {solid_line} (no 'endsolid')"),
        )),
        _ => Err((
            eof,
            format!("the file ends inside the facet started on line {facet_line} (no 'endfacet')"),
        )),
    }
}

/// Fails if the line has tokens left after `what`.
fn no_more<'a>(
    tokens: &mut impl Iterator<Item = &'a [u8]>,
    line_no: usize,
    what: &str,
) -> Result<(), ParseError> {
    match tokens.next() {
        None => Ok(()),
        Some(t) => Err((
            Location::Line(line_no),
            format!("unexpected '{}' after {what}", show(t)),
        )),
    }
}

/// Parses a decimal number (E-notation allowed); rejects NaN and infinity spelled out.
pub(crate) fn parse_number(token: &[u8], line_no: usize) -> Result<f64, ParseError> {
    let plain = token
        .iter()
        .all(|b| b.is_ascii_digit() || matches!(b, b'+' | b'-' | b'.' | b'e' | b'E'));
    let value = if plain {
        std::str::from_utf8(token)
            .ok()
            .and_then(|s| s.parse::<f64>().ok())
    } else {
        None
    };
    match value {
        Some(v) if v.is_finite() => Ok(v),
        Some(_) => Err((
            Location::Line(line_no),
            format!("number '{}' is out of range", show(token)),
        )),
        None => {
            let lower = show(token).to_ascii_lowercase();
            let word = lower.trim_start_matches(['+', '-']);
            let message = if word.starts_with("nan") || word.starts_with("inf") {
                format!("coordinate '{}' is NaN or infinite", show(token))
            } else {
                format!("bad number '{}'", show(token))
            };
            Err((Location::Line(line_no), message))
        }
    }
}

/// The three coordinates of a `vertex` (STL) or `v` (OBJ) line, scaled to mm.
pub(crate) fn parse_vertex<'a>(
    tokens: &mut impl Iterator<Item = &'a [u8]>,
    line_no: usize,
    builder: &MeshBuilder,
) -> Result<[f64; 3], ParseError> {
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
    Ok(p)
}

/// A token for an error message: lossy UTF-8, at most 40 characters.
pub(crate) fn show(token: &[u8]) -> String {
    String::from_utf8_lossy(token).chars().take(40).collect()
}

mod file;
pub(crate) use file::read_big_binary;

#[cfg(test)]
mod tests;
