//! Loading a part file (binary STL, ASCII STL, OBJ, STEP) into an indexed [`Mesh`] in
//! millimetres. The format is told by content ([`detect`]): the ISO-10303-21 header, an STL
//! (binary by its exact size, ASCII by "solid"), OBJ statements; the extension only picks
//! the parser whose error a broken `.stl` / `.obj` gets.
//!
//! The format parsers ([`super::stl`], [`super::obj`]) feed triangles, already scaled to
//! millimetres, into a [`MeshBuilder`], which merges exactly equal vertices, drops
//! degenerate triangles and, at the end, counts open and non-manifold edges.
//!
//! Two choices, both checked against the real parts in `testdata/parts`:
//! - Coordinates with |x| < [`SNAP_TO_ZERO_MM`] become exactly 0 before merging. CAD
//!   exporters write zero as `±1e-17` noise; without the snap, closed parts such as
//!   `featuretype.stl` would show hundreds of false boundary edges.
//! - Edges are counted over the kept triangles plus the dropped zero-area triangles whose
//!   three corners are distinct vertices: such a sliver closes a zero-width crack, so a
//!   closed part whose slivers are dropped still counts as closed. Triangles with a
//!   repeated vertex are points or segments and have no edges.

use super::edges::count_edges;
use super::error::{LoadError, LoadWarning, Location, ParseError};
pub(crate) use super::mesh_builder::MeshBuilder;
use super::step::{self, BrepFaces};
use super::{obj, stl, Mesh, Units};
use std::fmt::Write as _;
use std::path::Path;
use std::sync::Arc;

/// The file format a part was read from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    BinaryStl,
    AsciiStl,
    Obj,
    /// ISO 10303-21 (AP203 / AP214): tessellated B-rep faces.
    Step,
}

impl Format {
    /// Human-readable name ("binary STL", ...).
    pub fn name(self) -> &'static str {
        match self {
            Format::BinaryStl => "binary STL",
            Format::AsciiStl => "ASCII STL",
            Format::Obj => "OBJ",
            Format::Step => "STEP",
        }
    }
}

/// A loaded part mesh together with what the loader found on the way.
#[derive(Clone, Debug)]
pub struct LoadedMesh {
    /// The indexed mesh, in millimetres, without degenerate triangles.
    pub mesh: Mesh,
    pub format: Format,
    /// The unit the file was read in (coordinates were multiplied by `units.to_mm()`).
    pub units: Units,
    /// Triangles in the file (after splitting polygons into triangles).
    pub source_triangles: usize,
    /// Triangles dropped for zero area or a repeated vertex.
    pub degenerate_dropped: usize,
    /// Edges used by exactly one triangle (kept ones and zero-area slivers, see the
    /// module docs).
    pub boundary_edges: usize,
    /// Edges used by more than two triangles (same counting).
    pub non_manifold_edges: usize,
    pub warnings: Vec<LoadWarning>,
    /// For a STEP part: its B-rep faces (surface type, exact parameters) and each
    /// triangle's face. `None` for STL and OBJ.
    pub faces: Option<Arc<BrepFaces>>,
}

/// Reads and loads a part file (format by content, see [`detect`]). `units` is the unit of
/// STL and OBJ coordinates; a STEP file declares its own. STEP faces are tessellated to
/// [`step::DEFAULT_TOLERANCE`].
pub fn load_mesh(path: &Path, units: Units) -> Result<LoadedMesh, LoadError> {
    load_mesh_with(path, units, step::DEFAULT_TOLERANCE)
}

/// [`load_mesh`] with the chordal tolerance (mm) STEP faces are tessellated to.
pub fn load_mesh_with(path: &Path, units: Units, tolerance: f64) -> Result<LoadedMesh, LoadError> {
    if let Some(parsed) = stl::read_big_binary(path, units.to_mm()) {
        return parsed
            .and_then(|p| p.finish(units))
            .map_err(|(location, message)| LoadError {
                file: path.to_path_buf(),
                location,
                message,
            });
    }
    let bytes = std::fs::read(path).map_err(|e| LoadError {
        file: path.to_path_buf(),
        location: Location::Whole,
        message: format!("cannot read the file: {e}"),
    })?;
    load_bytes_with(path, &bytes, units, tolerance)
}

/// Loads a part from bytes already in memory; `name` is the file name errors report (its
/// extension decides only which parser reports a file whose content is none of the
/// formats).
pub fn load_mesh_bytes(name: &Path, bytes: &[u8], units: Units) -> Result<LoadedMesh, LoadError> {
    load_bytes_with(name, bytes, units, step::DEFAULT_TOLERANCE)
}

/// The format `bytes` hold, told by content: the ISO-10303-21 header (STEP), a binary STL
/// whose size matches its triangle count, an ASCII STL ("solid" and text), OBJ statements.
/// `None`: none of these.
pub fn detect(bytes: &[u8]) -> Option<Format> {
    if step::part21::is_part21(bytes) {
        return Some(Format::Step);
    }
    if stl::is_exact_binary(bytes) {
        return Some(Format::BinaryStl);
    }
    if stl::detect(bytes) == Format::AsciiStl {
        return Some(Format::AsciiStl);
    }
    obj::looks_like_obj(bytes).then_some(Format::Obj)
}

fn load_bytes_with(
    name: &Path,
    bytes: &[u8],
    units: Units,
    tolerance: f64,
) -> Result<LoadedMesh, LoadError> {
    let ext = name
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
        .unwrap_or_default();
    let format = detect(bytes).or(match ext.as_str() {
        // A broken file of a known extension gets that parser's precise error.
        "stl" => Some(Format::BinaryStl),
        "obj" => Some(Format::Obj),
        _ => None,
    });
    let parsed = match format {
        Some(Format::Step) => step::load::parsed(bytes, tolerance),
        Some(Format::Obj) => obj::parse(bytes, units.to_mm()),
        Some(_) => stl::parse(bytes, units.to_mm()),
        None => Err((
            Location::Whole,
            if bytes.is_empty() {
                "the file is empty".to_string()
            } else {
                "unknown format: the content is not STEP (no ISO-10303-21 header), STL or OBJ"
                    .to_string()
            },
        )),
    };
    parsed
        .and_then(|p| {
            let units = p.units.unwrap_or(units);
            p.finish(units)
        })
        .map_err(|(location, message)| LoadError {
            file: name.to_path_buf(),
            location,
            message,
        })
}

impl LoadedMesh {
    /// The part ready for queries, keeping a STEP part's faces.
    pub fn into_part(self) -> super::part::Part {
        super::part::Part::with_faces(self.mesh, self.faces)
    }

    /// Multi-line description for `hvcmm info PART`.
    pub fn summary(&self, path: &Path) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "file:      {}", path.display());
        let _ = writeln!(s, "format:    {}", self.format.name());
        let _ = writeln!(
            s,
            "triangles: {} kept / {} in file",
            self.mesh.triangles.len(),
            self.source_triangles
        );
        let _ = writeln!(s, "vertices:  {}", self.mesh.vertices.len());
        let _ = writeln!(
            s,
            "units:     {} (x {} to mm)",
            self.units,
            self.units.to_mm()
        );
        if let Some(bb) = self.mesh.aabb() {
            let size = bb.extents();
            let _ = writeln!(
                s,
                "bbox min:  ({:.4}, {:.4}, {:.4}) mm",
                bb.min.x, bb.min.y, bb.min.z
            );
            let _ = writeln!(
                s,
                "bbox max:  ({:.4}, {:.4}, {:.4}) mm",
                bb.max.x, bb.max.y, bb.max.z
            );
            let _ = writeln!(
                s,
                "size:      {:.4} x {:.4} x {:.4} mm",
                size.x, size.y, size.z
            );
        }
        if let Some(f) = &self.faces {
            let kinds: Vec<String> = f
                .counts()
                .iter()
                .map(|(k, n)| format!("{n} {}", k.name()))
                .collect();
            let _ = writeln!(
                s,
                "faces:     {} ({}), {} failed; tessellated to {} mm",
                f.faces.len(),
                kinds.join(", "),
                f.failed().count(),
                f.tolerance
            );
        }
        if self.warnings.is_empty() {
            let _ = writeln!(s, "warnings:  none (closed, manifold)");
        }
        for w in &self.warnings {
            let _ = writeln!(s, "warning:   {w}");
        }
        s
    }
}

/// What a format parser hands back: the triangles it read, plus its own warnings.
pub(crate) struct Parsed {
    pub builder: MeshBuilder,
    pub format: Format,
    pub warnings: Vec<LoadWarning>,
    /// STEP only: the B-rep faces, `triangle_face` filled for the kept triangles.
    pub faces: Option<BrepFaces>,
    /// STEP only: the unit the file declares (overrides the caller's).
    pub units: Option<Units>,
}

impl Parsed {
    /// Counts edges, adds the mesh-quality warnings, and rejects empty meshes.
    pub(crate) fn finish(self, units: Units) -> Result<LoadedMesh, ParseError> {
        let Parsed {
            builder,
            format,
            mut warnings,
            faces,
            ..
        } = self;
        if builder.source_triangles == 0 {
            return Err((Location::Whole, "the file contains no triangles".into()));
        }
        if builder.triangles.is_empty() {
            return Err((
                Location::Whole,
                format!(
                    "all {} triangles are degenerate (zero area): nothing left to load",
                    builder.source_triangles
                ),
            ));
        }
        let (boundary_edges, non_manifold_edges) = count_edges(
            &[&builder.triangles, &builder.slivers],
            builder.vertices.len(),
        );
        let mut builder = builder;
        builder.drop_unused_vertices();
        if builder.degenerate > 0 {
            warnings.push(LoadWarning::DegenerateDropped(builder.degenerate));
        }
        if boundary_edges > 0 {
            warnings.push(LoadWarning::OpenMesh { boundary_edges });
        }
        if non_manifold_edges > 0 {
            warnings.push(LoadWarning::NonManifold {
                edges: non_manifold_edges,
            });
        }
        let mesh = Mesh {
            vertices: builder.vertices,
            triangles: builder.triangles,
        };
        // (A STEP file declares its unit: only meshes are told theirs by the caller.)
        let size_mm = mesh.aabb().map_or(0.0, |b| (b.max - b.min).max());
        if units == Units::Mm && format != Format::Step && size_mm < TINY_MM {
            warnings.push(LoadWarning::Tiny { size_mm });
        }
        Ok(LoadedMesh {
            mesh,
            format,
            units,
            source_triangles: builder.source_triangles,
            degenerate_dropped: builder.degenerate,
            boundary_edges,
            non_manifold_edges,
            warnings,
            faces: faces.map(Arc::new),
        })
    }
}

/// A part read in millimetres whose largest side is below this (mm) gets
/// [`LoadWarning::Tiny`]: the test parts in metres (a 156 mm bunny, a 52 mm flange) read
/// as under a millimetre, smaller than the probe's tip.
const TINY_MM: f64 = 1.0;

/// File coordinates further from zero than this (mm, after scaling) are refused: edge
/// cross products of coordinates near `f64::MAX` overflow to infinity, which would give
/// the part NaN normals. 10⁷ m is far beyond any part a CMM measures.
pub const MAX_COORDINATE_MM: f64 = 1e10;

/// File coordinates closer to zero than this (in mm, after scaling) are exactly zero.
pub const SNAP_TO_ZERO_MM: f64 = 1e-9;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::mesh_builder::is_zero_area;
    use std::collections::BTreeMap;

    fn builder_with(tris: &[[[f64; 3]; 3]]) -> Parsed {
        let mut b = MeshBuilder::new(1.0, tris.len());
        for t in tris {
            let t = t.map(|p| p.map(|c| b.to_mm(c).unwrap()));
            b.push_triangle(t).unwrap();
        }
        Parsed {
            builder: b,
            format: Format::BinaryStl,
            warnings: Vec::new(),
            faces: None,
            units: None,
        }
    }

    #[test]
    fn negative_zero_and_noise_merge_with_zero() {
        let tris = [
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            [[-0.0, 1.0, 0.0], [1.0, -1e-17, 0.0], [1.0, 1.0, 2e-16]],
        ];
        let m = builder_with(&tris).finish(Units::Mm).unwrap();
        assert_eq!(m.mesh.vertices.len(), 4);
        assert_eq!(m.boundary_edges, 4);
        assert!(m
            .mesh
            .vertices
            .iter()
            .all(|p| p.iter().all(|c| c.to_bits() != (-0.0f64).to_bits())));
    }

    #[test]
    fn zero_area_threshold_is_relative_to_the_longest_edge() {
        let sliver = |h: f64| [[0.0, 0.0, 0.0], [1000.0, 0.0, 0.0], [500.0, h, 0.0]];
        let good = [[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        // |cross| = 1000 h; limit 1e-12 · 1000² = 1e-6, so h = 1e-10 is degenerate.
        let m = builder_with(&[sliver(1e-10), sliver(1e-8), good])
            .finish(Units::Mm)
            .unwrap();
        assert_eq!(m.degenerate_dropped, 1);
        assert_eq!(m.mesh.triangles.len(), 2);
    }

    /// Brute force reference: count edges by coordinates over every source triangle with
    /// three distinct corners.
    fn reference_edges(tris: &[[[f64; 3]; 3]]) -> (usize, usize) {
        let key = |p: [f64; 3]| p.map(|c| (c + 0.0).to_bits());
        let mut count: BTreeMap<([u64; 3], [u64; 3]), usize> = BTreeMap::new();
        for t in tris {
            let k = t.map(key);
            if k[0] == k[1] || k[1] == k[2] || k[0] == k[2] {
                continue;
            }
            for (p, q) in [(k[0], k[1]), (k[1], k[2]), (k[2], k[0])] {
                *count.entry((p.min(q), p.max(q))).or_default() += 1;
            }
        }
        let boundary = count.values().filter(|&&c| c == 1).count();
        let non_manifold = count.values().filter(|&&c| c > 2).count();
        (boundary, non_manifold)
    }

    #[test]
    fn edge_counts_match_brute_force_on_random_meshes() {
        let mut state = 12345u64;
        let mut next = move |n: u64| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 33) % n
        };
        for _ in 0..50 {
            // Corners on a 3x3x2 grid, so edges repeat, collinear slivers and repeats occur.
            let mut tris = Vec::new();
            let n = 1 + next(60);
            for _ in 0..n {
                let mut p = || [next(3) as f64, next(3) as f64, next(2) as f64];
                tris.push([p(), p(), p()]);
            }
            let expected = reference_edges(&tris);
            let expected_distinct_points = {
                let mut pts: Vec<_> = tris
                    .iter()
                    .filter(|t| !is_zero_area(t))
                    .flat_map(|t| t.iter().map(|p| p.map(f64::to_bits)))
                    .collect();
                pts.sort();
                pts.dedup();
                pts.len()
            };
            match builder_with(&tris).finish(Units::Mm) {
                Ok(m) => {
                    assert_eq!((m.boundary_edges, m.non_manifold_edges), expected);
                    assert_eq!(m.mesh.vertices.len(), expected_distinct_points);
                    assert_eq!(m.source_triangles, tris.len());
                    for (i, t) in m.mesh.triangles.iter().enumerate() {
                        assert!(t.iter().all(|&v| (v as usize) < m.mesh.vertices.len()));
                        assert!(m.mesh.facet_normal(i).is_some());
                    }
                }
                Err((loc, msg)) => {
                    assert_eq!(loc, Location::Whole);
                    assert!(tris.iter().all(is_zero_area), "{msg}");
                }
            }
        }
    }

    #[test]
    fn a_part_under_a_millimetre_read_in_mm_is_flagged_as_likely_metres() {
        let tri = |s: f64| [[0.0, 0.0, 0.0], [s, 0.0, 0.0], [0.0, 0.5 * s, 0.2 * s]];
        let tiny = |m: &LoadedMesh| {
            m.warnings
                .iter()
                .find(|w| matches!(w, LoadWarning::Tiny { .. }))
                .map(|w| w.to_string())
        };
        let m = builder_with(&[tri(0.156)]).finish(Units::Mm).unwrap();
        let w = tiny(&m).expect("flagged");
        assert!(
            w.contains("0.156 mm across") && w.contains("in m (156 mm; --units m"),
            "{w}"
        );
        // A millimetre part, or the same file told to be in metres or inches, is not.
        assert_eq!(
            tiny(&builder_with(&[tri(20.0)]).finish(Units::Mm).unwrap()),
            None
        );
        assert_eq!(
            tiny(&builder_with(&[tri(0.156)]).finish(Units::M).unwrap()),
            None
        );
        assert_eq!(
            tiny(&builder_with(&[tri(0.156)]).finish(Units::In).unwrap()),
            None
        );
    }

    #[test]
    fn summary_lists_the_facts() {
        let tris = [
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 2.0, 0.0]],
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]],
        ];
        let mut p = builder_with(&tris);
        p.warnings.push(LoadWarning::TrailingBytes(3));
        let m = p.finish(Units::In).unwrap();
        let s = m.summary(Path::new("x/part.stl"));
        for needle in [
            "x/part.stl",
            "binary STL",
            "1 kept / 2 in file",
            "vertices:  3",
            "units:     in",
            "1.0000 x 2.0000 x 0.0000 mm",
            "3 trailing byte",
            "1 degenerate",
            "4 edge(s) belong to only one", // the sliver edges to (2, 0, 0) count
        ] {
            assert!(s.contains(needle), "{needle:?} missing in\n{s}");
        }
    }

    #[test]
    fn format_follows_the_content_and_read_errors_name_the_file() {
        let obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
        let m = load_mesh_bytes(Path::new("A.ObJ"), obj, Units::Mm).unwrap();
        assert_eq!(m.format, Format::Obj);
        // The content decides, not the name.
        let m = load_mesh_bytes(Path::new("a.stl"), obj, Units::Mm).unwrap();
        assert_eq!(m.format, Format::Obj);
        assert!(m.faces.is_none());
        // Neither STEP, STL nor OBJ, and not named .stl: an unknown format.
        let e =
            load_mesh_bytes(Path::new("a.stp"), b"PK\x03\x04 zip bytes", Units::Mm).unwrap_err();
        assert!(e.message.contains("unknown format"), "{e}");
        let e = load_mesh_bytes(
            Path::new("a.stp"),
            b"ISO-10303-21;\nHEADER;\nENDSEC;\nDATA;\n#1=PLANE(;",
            Units::Mm,
        )
        .unwrap_err();
        assert_eq!(e.location, Location::Line(5), "{e}");
        let e = load_mesh(Path::new("/nonexistent/dir/part.stl"), Units::Mm).unwrap_err();
        assert_eq!(e.location, Location::Whole);
        assert!(e
            .to_string()
            .starts_with("/nonexistent/dir/part.stl: cannot read"));
    }
}
