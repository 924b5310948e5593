//! Errors and warnings of the part loaders (STL, OBJ, STEP).
//!
//! Every error names the file and, where it can, the place in it: a byte offset for
//! binary STL, a line number for ASCII STL and OBJ.

use std::fmt;
use std::path::PathBuf;

/// Where in a part file a problem was found.
#[derive(Clone, Debug, PartialEq)]
pub enum Location {
    /// Byte offset from the start of the file (binary STL).
    Byte(u64),
    /// 1-based line number (ASCII STL, OBJ).
    Line(usize),
    /// The file as a whole (unreadable, empty mesh, ...).
    Whole,
}

/// A part file that could not be loaded.
#[derive(Clone, Debug, thiserror::Error)]
#[error("{}: {}{}", file.display(), LocationPrefix(location), message)]
pub struct LoadError {
    pub file: PathBuf,
    pub location: Location,
    pub message: String,
}

/// Formats "byte N: " / "line N: " / "" in front of an error message.
struct LocationPrefix<'a>(&'a Location);

impl fmt::Display for LocationPrefix<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Location::Byte(n) => write!(f, "byte {n}: "),
            Location::Line(n) => write!(f, "line {n}: "),
            Location::Whole => Ok(()),
        }
    }
}

/// A problem that did not stop the part from loading.
#[derive(Clone, Debug, PartialEq)]
pub enum LoadWarning {
    /// This many triangles had zero area (or a repeated corner) and were dropped.
    DegenerateDropped(usize),
    /// The surface is open: this many edges belong to only one triangle.
    OpenMesh { boundary_edges: usize },
    /// This many edges are shared by more than two triangles.
    NonManifold { edges: usize },
    /// A binary STL has this many extra bytes (fewer than one triangle record) after
    /// the triangles its header declares; they were ignored.
    TrailingBytes(u64),
    /// This many ASCII STL facets had more than three vertices and were split into a
    /// triangle fan.
    PolygonFacets(usize),
    /// A STEP reader's note (a face that could not be tessellated, a unit, ...).
    Step(String),
    /// Read in millimetres, the part is only this many millimetres across (its largest
    /// side): the file is most likely in metres.
    Tiny { size_mm: f64 },
}

impl fmt::Display for LoadWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LoadWarning::DegenerateDropped(n) => write!(
                f,
                "{n} degenerate triangle(s) (zero area or a repeated vertex) were dropped"
            ),
            LoadWarning::OpenMesh { boundary_edges } => write!(
                f,
                "the mesh is open: {boundary_edges} edge(s) belong to only one triangle"
            ),
            LoadWarning::NonManifold { edges } => write!(
                f,
                "the mesh is non-manifold: {edges} edge(s) are shared by more than two triangles"
            ),
            LoadWarning::TrailingBytes(n) => write!(
                f,
                "{n} trailing byte(s) after the last declared triangle were ignored"
            ),
            LoadWarning::PolygonFacets(n) => write!(
                f,
                "{n} facet(s) with more than three vertices were split into triangles"
            ),
            LoadWarning::Step(s) => f.write_str(s),
            LoadWarning::Tiny { size_mm } => write!(
                f,
                "the part is only {size_mm:.3} mm across: if its file is in metres, open it \
                 in m ({:.0} mm; --units m, or the Part panel's units)",
                size_mm * 1000.0
            ),
        }
    }
}

/// A parse failure inside one file, before the file name is attached.
pub(crate) type ParseError = (Location, String);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_names_file_and_location() {
        let e = |location| LoadError {
            file: PathBuf::from("parts/a.stl"),
            location,
            message: "bad thing".into(),
        };
        assert_eq!(
            e(Location::Byte(84)).to_string(),
            "parts/a.stl: byte 84: bad thing"
        );
        assert_eq!(
            e(Location::Line(7)).to_string(),
            "parts/a.stl: line 7: bad thing"
        );
        assert_eq!(e(Location::Whole).to_string(), "parts/a.stl: bad thing");
    }

    #[test]
    fn warnings_read_as_sentences() {
        let w = LoadWarning::OpenMesh { boundary_edges: 3 }.to_string();
        assert!(w.contains("3 edge(s)") && w.contains("open"), "{w}");
        let w = LoadWarning::TrailingBytes(1).to_string();
        assert!(w.contains("1 trailing byte"), "{w}");
    }
}
