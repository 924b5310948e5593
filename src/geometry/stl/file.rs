//! A big binary STL read from its file in pieces by the two threads that parse it, instead
//! of into one buffer first: the whole file's buffer would cost a page fault every 4 KiB
//! and a copy on one thread before any parsing starts.

use super::{read_records_into, HEADER, PARALLEL_PARSE_MIN, RECORD};
use crate::geometry::error::{Location, ParseError};
use crate::geometry::load::{Format, MeshBuilder, Parsed};
use crate::geometry::parallel::{join, two_cores};
use std::fs::File;
use std::path::Path;

/// Records each thread reads per piece (1 MB).
const PIECE_RECORDS: usize = 20_000;

/// The parse of `path` when it is a binary STL of at least [`PARALLEL_PARSE_MIN`]
/// triangles whose size is exactly what its header says, and nothing the content test
/// ([`crate::geometry::load::detect`]) could take for STEP; `None` otherwise (and where the
/// file cannot be opened or its header read, or the machine has one core): the caller then
/// reads the whole file. The result is what parsing the whole file gives.
pub(crate) fn read_big_binary(path: &Path, scale: f64) -> Option<Result<Parsed, ParseError>> {
    read_with(path, scale, PARALLEL_PARSE_MIN, PIECE_RECORDS)
}

#[cfg(unix)]
fn read_with(
    path: &Path,
    scale: f64,
    parallel_min: usize,
    piece: usize,
) -> Option<Result<Parsed, ParseError>> {
    use std::os::unix::fs::FileExt;
    if !two_cores() {
        return None;
    }
    let file = File::open(path).ok()?;
    let len = file.metadata().ok()?.len();
    let mut head = [0u8; HEADER as usize];
    file.read_exact_at(&mut head, 0).ok()?;
    // STEP is told by "ISO-10303-21" after blanks, comments or a byte-order mark: a file
    // starting with any of those is left to the whole-file path.
    let first = head[0];
    if first.is_ascii_whitespace() || matches!(first, b'/' | 0xEF) || head.starts_with(b"ISO") {
        return None;
    }
    let n = u32::from_le_bytes([head[80], head[81], head[82], head[83]]);
    let records = n as usize;
    if len != HEADER + RECORD * u64::from(n) || records < parallel_min.max(2) {
        return None;
    }
    // Records `[from, to)`, read piece by piece into one reused buffer.
    let read = |from: usize, to: usize| -> Result<MeshBuilder, ParseError> {
        let mut builder = MeshBuilder::new(scale, to - from);
        let mut buf = vec![0u8; piece.min(to - from) * RECORD as usize];
        let mut at = from;
        while at < to {
            let k = piece.min(to - at);
            let bytes = &mut buf[..k * RECORD as usize];
            let offset = HEADER + RECORD * at as u64;
            file.read_exact_at(bytes, offset)
                .map_err(|e| (Location::Byte(offset), format!("cannot read the file: {e}")))?;
            read_records_into(&mut builder, bytes, at)?;
            at += k;
        }
        Ok(builder)
    };
    // As the whole-file parse: two halves, merged; the first half's error is the file's.
    let half = records / 2;
    let (first, second) = join(true, || read(0, half), || read(half, records));
    Some(merged(first, second, half))
}

/// The parse from the two halves' builders (the second's records from `half` on).
#[cfg(unix)]
fn merged(
    first: Result<MeshBuilder, ParseError>,
    second: Result<MeshBuilder, ParseError>,
    half: usize,
) -> Result<Parsed, ParseError> {
    let mut builder = first?;
    builder
        .merge(second?)
        .map_err(|m| (Location::Byte(HEADER + RECORD * half as u64), m))?;
    Ok(Parsed {
        builder,
        format: Format::BinaryStl,
        warnings: Vec::new(),
        faces: None,
        units: None,
    })
}

#[cfg(not(unix))]
fn read_with(_: &Path, _: f64, _: usize, _: usize) -> Option<Result<Parsed, ParseError>> {
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::load::load_mesh_bytes;
    use crate::geometry::Units;

    /// A binary STL of a `k` × `k` grid (2k² triangles) with header `head`.
    fn grid(head: &[u8], k: usize) -> Vec<u8> {
        let mut b = vec![b'x'; 80];
        b[..head.len()].copy_from_slice(head);
        b.extend_from_slice(&((2 * k * k) as u32).to_le_bytes());
        let p = |i: usize, j: usize| [i as f32, j as f32, ((i * 7 + j * 3) % 5) as f32 * 0.1];
        for i in 0..k {
            for j in 0..k {
                for t in [
                    [p(i, j), p(i + 1, j), p(i, j + 1)],
                    [p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)],
                ] {
                    b.extend_from_slice(&[0u8; 12]);
                    for c in t.iter().flatten() {
                        b.extend_from_slice(&c.to_le_bytes());
                    }
                    b.extend_from_slice(&[0u8; 2]);
                }
            }
        }
        b
    }

    #[cfg(unix)]
    #[test]
    fn pieces_read_on_two_threads_give_the_whole_file_parse() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("grid.stl");
        let mut bytes = grid(b"binary", 30);
        std::fs::write(&path, &bytes).unwrap();
        let whole = load_mesh_bytes(&path, &bytes, Units::Mm).unwrap();
        // Pieces of 7 records, so halves and pieces end mid-row.
        let read = |p: &Path| read_with(p, 1.0, 2, 7).map(|r| r.and_then(|p| p.finish(Units::Mm)));
        let got = read(&path).unwrap().unwrap();
        assert_eq!(got.mesh, whole.mesh);
        assert_eq!(
            (got.source_triangles, got.boundary_edges, got.format),
            (whole.source_triangles, whole.boundary_edges, whole.format)
        );
        // A bad coordinate in the second half: the same error, at the same byte.
        let at = 84 + 50 * 1500 + 12 + 4;
        bytes[at..at + 4].copy_from_slice(&f32::NAN.to_le_bytes());
        std::fs::write(&path, &bytes).unwrap();
        let want = load_mesh_bytes(&path, &bytes, Units::Mm).unwrap_err();
        let (loc, msg) = read(&path).unwrap().unwrap_err();
        assert_eq!((loc, msg), (want.location, want.message));
        // Left to the whole-file read: a header STEP's test could skip or match, a size
        // the count does not give, too few triangles.
        for head in [&b" binary"[..], b"/*", b"ISO-10303-21;"] {
            std::fs::write(&path, grid(head, 4)).unwrap();
            assert!(read(&path).is_none());
        }
        let mut long = grid(b"binary", 4);
        long.push(0);
        std::fs::write(&path, long).unwrap();
        assert!(read(&path).is_none());
        std::fs::write(&path, grid(b"binary", 4)).unwrap();
        assert!(read(&path).is_some());
        assert!(read_with(&path, 1.0, 33, 7).is_none());
        assert!(read(&dir.path().join("missing.stl")).is_none());
    }
}
