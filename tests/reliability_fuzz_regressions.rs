//! Regression tests for the bugs the reliability work found (fuzzing, the corpus and CLI
//! tests). Each test states the input and what used to happen.

use std::path::Path;

use hvcmm::geometry::load::load_mesh_bytes;
use hvcmm::geometry::part::Part;
use hvcmm::geometry::Units;
use hvcmm::project::{parse_plan, ProjectError};

/// Any mesh that loads gives a part whose facet normals are unit vectors.
fn assert_unit_normals(name: &str, bytes: &[u8]) {
    if let Ok(m) = load_mesh_bytes(Path::new(name), bytes, Units::Mm) {
        let part = Part::new(m.mesh);
        for i in 0..part.triangle_count() {
            let n = part.facet_normal(i as u32);
            assert!((n.norm() - 1.0).abs() < 1e-9, "{name}: normal {n:?}");
        }
    }
}

/// Coordinates near `f64::MAX` (text formats can spell them) used to load: the mesh's
/// coordinates were finite, but edge cross products overflowed, so the part had NaN facet
/// normals (and the servo NaN contact normals). Fixed in `geometry/load.rs`: coordinates
/// beyond `MAX_COORDINATE_MM` (1e10 mm) are refused with the line or byte.
#[test]
fn huge_text_coordinates_are_refused_not_loaded_with_nan_normals() {
    let obj = "v 1e308 0 0\nv 0 1e308 0\nv 0 0 1e308\nf 1 2 3\n";
    assert_unit_normals("huge.obj", obj.as_bytes());
    let e = load_mesh_bytes(Path::new("huge.obj"), obj.as_bytes(), Units::Mm).unwrap_err();
    assert!(e.to_string().starts_with("huge.obj: line 1: "), "{e}");
    let stl = "solid s\nfacet normal 0 0 1\nouter loop\nvertex 1e308 0 0\nvertex 0 1e308 0\n\
               vertex 0 0 1e308\nendloop\nendfacet\nendsolid s\n";
    assert_unit_normals("huge.stl", stl.as_bytes());
    let e = load_mesh_bytes(Path::new("huge.stl"), stl.as_bytes(), Units::Mm).unwrap_err();
    assert!(e.to_string().starts_with("huge.stl: line 4: "), "{e}");
    // 1e9 mm in metres is 1e12 mm: refused too; 1e9 mm is fine.
    let metres = "v 1e9 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\n";
    assert!(load_mesh_bytes(Path::new("m.obj"), metres.as_bytes(), Units::M).is_err());
    assert!(load_mesh_bytes(Path::new("m.obj"), metres.as_bytes(), Units::Mm).is_ok());
    // A binary STL with f32::MAX (finite, 3.4e38) is refused at the coordinate's byte.
    let mut bin = vec![0u8; 80];
    bin.extend(1u32.to_le_bytes());
    bin.extend([0u8; 12]);
    for v in [[f32::MAX, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] {
        for c in v {
            bin.extend(c.to_le_bytes());
        }
    }
    bin.extend([0u8; 2]);
    let e = load_mesh_bytes(Path::new("max.stl"), &bin, Units::Mm).unwrap_err();
    assert!(e.to_string().starts_with("max.stl: byte 96: "), "{e}");
}

/// RON reads `NaN` and `inf` as numbers, and a plan file holding them used to load: `hvcmm
/// export` then wrote a DMIS program with `NaN` coordinates and exit code 0. Fixed in
/// `project/mod.rs` (`check_values`): such plans are refused, naming the field.
#[test]
fn plans_with_non_numbers_are_refused() {
    let text = "Plan(version: 1, name: \"n\", part: (path: \"a.stl\", units: mm),\n\
                probe: (probe: \"TP20\", stylus: \"M2-2x20\", tip_diameter: 2.0),\n\
                approach: NaN)\n";
    let e = parse_plan(text, Path::new("n.ron")).unwrap_err();
    assert!(matches!(e, ProjectError::Invalid { .. }), "{e}");
    assert!(e.to_string().contains("approach"), "{e}");
    let text = text.replace("approach: NaN", "approach: 5.0, points: [(point: (inf, 0.0, 0.0), normal: (0.0, 0.0, 1.0), offset_point: (0.0, 0.0, 5.0))]");
    let e = parse_plan(&text, Path::new("n.ron")).unwrap_err();
    assert!(e.to_string().contains("measuring point 1: point"), "{e}");
}
