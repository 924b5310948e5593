//! Every real part file in `testdata/parts` (and the two NIST STLs) against the facts
//! recorded in `testdata/parts/SOURCES.md` / `testdata/nist/SOURCES.md`, plus broken
//! variants (truncated, miscounted, NaN-patched) derived from real files.

#[path = "common/testdata.rs"]
mod skip;

use hvcmm::geometry::error::{LoadWarning, Location};
use hvcmm::geometry::load::{load_mesh, load_mesh_bytes, Format};
use hvcmm::geometry::Units;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const PARTS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/testdata/parts");
const NIST: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/testdata/nist");

/// What SOURCES.md says about a file, and so what loading it must give.
struct Expect {
    file: &'static str,
    format: Format,
    /// The unit SOURCES names for the file (bounding boxes there are in it).
    units: Units,
    triangles: usize,
    /// Distinct vertices, where SOURCES gives them.
    vertices: Option<usize>,
    degenerate: usize,
    boundary: usize,
    non_manifold: usize,
    trailing: u64,
    /// Bounding box in the file's units (SOURCES gives about 6 significant digits).
    bbox: Option<([f64; 3], [f64; 3])>,
}

#[allow(clippy::too_many_arguments)]
const fn ok(
    file: &'static str,
    format: Format,
    units: Units,
    triangles: usize,
    (degenerate, boundary, non_manifold): (usize, usize, usize),
    bbox: Option<([f64; 3], [f64; 3])>,
) -> Expect {
    Expect {
        file,
        format,
        units,
        triangles,
        vertices: None,
        degenerate,
        boundary,
        non_manifold,
        trailing: 0,
        bbox,
    }
}

use Format::{AsciiStl as A, BinaryStl as B, Obj as O};
use Units::{In, Mm, M};

/// Every file of the corpus; all of them load (the failure cases are derived below).
/// `(degenerate, boundary, non-manifold)` is SOURCES' "boundary / non-manifold edges,
/// zero-area tris" column unless a comment says otherwise.
fn table() -> Vec<Expect> {
    let bb = |min: [f64; 3], max: [f64; 3]| Some((min, max));
    vec![
        // Binary with a plain header; inch part.
        ok(
            "featuretype.stl",
            B,
            In,
            3476,
            (0, 0, 0),
            bb([-2.5, -1.25, 0.0], [2.5, 1.25, 1.375]),
        ),
        // Binary whose header starts with "solid": must not be read as ASCII.
        ok(
            "plate_holes.stl",
            B,
            Mm,
            1252,
            (0, 0, 0),
            bb([0.0; 3], [203.2, 304.8, 12.7]),
        ),
        // Binary with "solid idler_riser" header; inch. Has ±1e-17 noise for zero.
        ok(
            "idler_riser.stl",
            B,
            In,
            1572,
            (0, 0, 0),
            bb([-0.078, 0.0, 0.0], [2.578, 2.953, 0.625]),
        ),
        // ASCII, CRLF.
        ok(
            "tray_bottom_1002_ascii.stl",
            A,
            Mm,
            4520,
            (0, 0, 0),
            bb([0.0, 0.0, -355.6], [355.6, 3.175, 0.0]),
        ),
        // Binary with "solid REAR_CASE" header.
        ok(
            "rear_case.stl",
            B,
            Mm,
            18808,
            (0, 0, 0),
            bb([-39.7614, -16.0, -50.5625], [48.2528, 6.3012, 50.4117]),
        ),
        // ASCII with 4 solid blocks that together are one closed body: all blocks load.
        ok(
            "flange_ascii_multisolid.stl",
            A,
            M,
            6468,
            (0, 0, 0),
            bb([-0.026, -0.0275, -0.0238], [0.026, 0.0225, 0.0023]),
        ),
        // 3 zero-area triangles dropped; still closed (slivers count for edges).
        ok(
            "exhaust_manifold_42400-IDGH.stl",
            B,
            Mm,
            11036,
            (3, 0, 0),
            bb([122.379, 80.7816, 220.543], [134.439, 92.2344, 226.431]),
        ),
        // SOURCES counts 5 "zero-area" triangles with an absolute tolerance; they are
        // slivers with area ~1e-9 mm² but height ~1e-6 · their length, above our relative
        // 1e-12 limit, so none is dropped (checked in `gears_slivers_are_kept`).
        ok(
            "gears_ascii_degenerate.stl",
            A,
            Mm,
            19426,
            (0, 0, 0),
            bb([-25.85, -25.85, 0.0], [25.85, 25.85, 15.0]),
        ),
        // 199,034 triangles on the PLY's 99,519 vertices.
        Expect {
            vertices: Some(99519),
            ..ok(
                "turbine_blade_vtkdata.stl",
                B,
                Mm,
                199034,
                (0, 0, 0),
                bb([-10.9293, -5.9674, 106.086], [11.588, 9.0658, 148.86]),
            )
        },
        // Largest real mesh: 20 bodies, 33 non-manifold edges, metres.
        ok(
            "drivaer_fastback_full_car.stl",
            B,
            M,
            417114,
            (0, 0, 33),
            bb([-0.8158, -1.0149, 0.0], [3.7968, 1.0149, 1.4184]),
        ),
        // OBJ with groups, open surfaces.
        Expect {
            vertices: Some(19097),
            ..ok(
                "propeller.obj",
                O,
                M,
                37240,
                (0, 952, 0),
                bb([-0.0975, -0.061, -0.0975], [0.0975, 0.2, 0.0975]),
            )
        },
        // ASCII, zero-thickness blades: open. Has ±1e-17 noise for zero.
        ok(
            "rushton_stirrer_ascii_open.stl",
            A,
            M,
            1196,
            (0, 116, 0),
            bb([-0.175, -0.175, 0.05], [0.175, 0.175, 0.76]),
        ),
        // OBJ (with vn lines), closed. Unit not stated.
        Expect {
            vertices: Some(2877),
            ..ok(
                "fandisk.obj",
                O,
                Mm,
                5750,
                (0, 0, 0),
                bb([-0.8727, -0.4537, -0.7904], [0.8181, 0.4104, 0.7662]),
            )
        },
        // Open bottom holes. Unit not stated.
        ok(
            "stanford_bunny.stl",
            B,
            Mm,
            69451,
            (0, 223, 0),
            bb([-0.0947, -0.0588, 0.033], [0.061, 0.0619, 0.1873]),
        ),
        // 56 zero-area triangles (all with a repeated vertex) are dropped. SOURCES' 20
        // non-manifold edges exist only when those collapsed triangles count as having
        // edges (checked in `spider_non_manifold_edges_come_from_collapsed_triangles`);
        // the kept mesh has none.
        ok(
            "spider_ascii_nonmanifold.stl",
            A,
            Mm,
            1368,
            (56, 72, 0),
            bb([-3.1149, -4.0, -1.6493], [3.1149, 4.0, 1.6493]),
        ),
        ok(
            "spider_binary_nonmanifold.stl",
            B,
            Mm,
            1368,
            (56, 72, 0),
            bb([-3.1149, -4.0, -1.6493], [3.1149, 4.0, 1.6493]),
        ),
        // "solid" header and 1 trailing byte after 288 declared triangles: loads with a warning.
        Expect {
            trailing: 1,
            ..ok(
                "halfdonut_binary_trailing_byte.stl",
                B,
                Mm,
                288,
                (0, 0, 0),
                bb([0.0; 3], [3.0, 0.5, 3.0]),
            )
        },
        // ASCII starting with a space, CRLF: must not be read as binary.
        ok(
            "cube_ascii_crlf_leading_space.stl",
            A,
            Mm,
            12,
            (0, 0, 0),
            bb([0.0; 3], [2.0; 3]),
        ),
        // Upper-case keywords, E-notation; a 100 mm cube in inches.
        ok(
            "block_ascii_uppercase.stl",
            A,
            In,
            12,
            (0, 0, 0),
            bb([-1.9685; 3], [1.9685; 3]),
        ),
        // 100 disconnected triangles: 300 vertices, every edge a boundary edge.
        Expect {
            vertices: Some(300),
            ..ok(
                "soup_disconnected_triangles.stl",
                B,
                Mm,
                100,
                (0, 300, 0),
                bb([0.0024, 0.0025, 0.0061], [0.9998, 0.9991, 0.999]),
            )
        },
        // Planar slivers in 5 solid blocks, nonzero area each.
        ok(
            "multicollapse_slivers_ascii.stl",
            A,
            Mm,
            13,
            (0, 7, 0),
            bb([-25.0, -25.3, 0.0], [22.0, 18.2, 0.0]),
        ),
    ]
}

/// The NIST STLs: counts from nist/SOURCES.md ("both watertight, millimetres"; the simple
/// part is a 100 x 100 x 50 mm block).
fn nist_table() -> Vec<Expect> {
    vec![
        ok(
            "ipp_simple.stl",
            B,
            Mm,
            4282,
            (0, 0, 0),
            Some(([0.0; 3], [100.0, 100.0, 50.0])),
        ),
        ok("dcx_test_part.stl", B, Mm, 158408, (0, 0, 0), None),
    ]
}

fn have(dir: &str) -> bool {
    let ok = Path::new(dir).is_dir();
    if !ok {
        skip::absent(skip::REQUIRE_TESTDATA, &format!("{dir} is missing"));
    }
    ok
}

fn check(dir: &str, e: &Expect) {
    let path = PathBuf::from(dir).join(e.file);
    let m = load_mesh(&path, e.units).unwrap_or_else(|err| panic!("{err}"));
    let f = e.file;
    assert_eq!(m.format, e.format, "{f}");
    assert_eq!(m.source_triangles, e.triangles, "{f}");
    assert_eq!(m.degenerate_dropped, e.degenerate, "{f}");
    assert_eq!(m.mesh.triangles.len(), e.triangles - e.degenerate, "{f}");
    assert_eq!(m.boundary_edges, e.boundary, "{f}");
    assert_eq!(m.non_manifold_edges, e.non_manifold, "{f}");
    if let Some(v) = e.vertices {
        assert_eq!(m.mesh.vertices.len(), v, "{f}");
    }
    let mut want = Vec::new();
    if e.trailing > 0 {
        want.push(LoadWarning::TrailingBytes(e.trailing));
    }
    if e.degenerate > 0 {
        want.push(LoadWarning::DegenerateDropped(e.degenerate));
    }
    if e.boundary > 0 {
        want.push(LoadWarning::OpenMesh {
            boundary_edges: e.boundary,
        });
    }
    if e.non_manifold > 0 {
        want.push(LoadWarning::NonManifold {
            edges: e.non_manifold,
        });
    }
    // A part under a millimetre read in mm is flagged as probably in metres: these of the
    // corpus (a 156 mm bunny, a 195 mm propeller, a 52 mm flange, and the synthetic soup
    // of triangles in a 1 mm box), no other.
    let tiny = m
        .warnings
        .iter()
        .filter(|w| matches!(w, LoadWarning::Tiny { .. }))
        .count();
    let metres = [
        "stanford_bunny.stl",
        "propeller.obj",
        "flange_ascii_multisolid.stl",
        "soup_disconnected_triangles.stl",
    ];
    let expect_tiny = e.units == Units::Mm && metres.contains(&f);
    assert_eq!(tiny, usize::from(expect_tiny), "{f}: {:?}", m.warnings);
    let warnings: Vec<_> = m
        .warnings
        .iter()
        .filter(|w| !matches!(w, LoadWarning::Tiny { .. }))
        .cloned()
        .collect();
    assert_eq!(warnings, want, "{f}");
    if let Some((min, max)) = e.bbox {
        let bb = m.mesh.aabb().expect("non-empty");
        let scale = e.units.to_mm();
        for k in 0..3 {
            for (got, want) in [(bb.min[k], min[k]), (bb.max[k], max[k])] {
                let got = got / scale;
                let tol = (1e-5 * want.abs()).max(6e-5);
                assert!(
                    (got - want).abs() <= tol,
                    "{f}: bbox axis {k}: {got} vs {want}"
                );
            }
        }
    }
    for t in &m.mesh.triangles {
        assert!(
            t.iter().all(|&v| (v as usize) < m.mesh.vertices.len()),
            "{f}"
        );
    }
    let summary = m.summary(&path);
    assert!(summary.contains(e.file) && summary.contains(&format!("{} in file", e.triangles)));
}

#[test]
fn every_part_file_loads_as_sources_md_says() {
    if !have(PARTS) {
        return;
    }
    let table = table();
    let listed: BTreeSet<&str> = table.iter().map(|e| e.file).collect();
    assert_eq!(listed.len(), table.len(), "a file is listed twice");
    for entry in std::fs::read_dir(PARTS).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        if name != "SOURCES.md" {
            assert!(listed.contains(name.as_str()), "{name} is not in the table");
        }
    }
    for e in &table {
        check(PARTS, e);
    }
}

#[test]
fn nist_parts_load_watertight() {
    if !have(NIST) {
        return;
    }
    let table = nist_table();
    for entry in std::fs::read_dir(NIST).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        if name.to_ascii_lowercase().ends_with(".stl") {
            assert!(
                table.iter().any(|e| e.file == name),
                "{name} is not in the table"
            );
        }
    }
    for e in &table {
        check(NIST, e);
    }
}

/// Triangles of a binary STL read directly (independent of the loader), as f32 bits.
fn raw_binary_triangles(bytes: &[u8]) -> Vec<[[u32; 3]; 3]> {
    let n = u32::from_le_bytes(bytes[80..84].try_into().unwrap()) as usize;
    (0..n)
        .map(|i| {
            let at = |v: usize, k: usize| {
                let o = 84 + 50 * i + 12 + 12 * v + 4 * k;
                let x = f32::from_le_bytes(bytes[o..o + 4].try_into().unwrap());
                (x + 0.0).to_bits()
            };
            [0, 1, 2].map(|v| [at(v, 0), at(v, 1), at(v, 2)])
        })
        .collect()
}

/// (boundary, non-manifold) edges by coordinates; `all_edges` counts every triangle's
/// three edges even when corners repeat (the way SOURCES' trimesh analysis does).
fn edge_counts(tris: &[[[u32; 3]; 3]], all_edges: bool) -> (usize, usize) {
    let mut count: BTreeMap<([u32; 3], [u32; 3]), usize> = BTreeMap::new();
    for t in tris {
        let repeated = t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
        if repeated && !all_edges {
            continue;
        }
        for (p, q) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            *count.entry((p.min(q), p.max(q))).or_default() += 1;
        }
    }
    let boundary = count.values().filter(|&&c| c == 1).count();
    (boundary, count.values().filter(|&&c| c > 2).count())
}

#[test]
fn spider_non_manifold_edges_come_from_collapsed_triangles() {
    if !have(PARTS) {
        return;
    }
    let bytes = std::fs::read(Path::new(PARTS).join("spider_binary_nonmanifold.stl")).unwrap();
    let tris = raw_binary_triangles(&bytes);
    // SOURCES: "72 / 20, 56": reproduced when collapsed triangles count their edges...
    assert_eq!(edge_counts(&tris, true), (72, 20));
    // ...and gone when they don't, which is what the loader reports.
    assert_eq!(edge_counts(&tris, false), (72, 0));
}

#[test]
fn gears_slivers_are_kept() {
    if !have(PARTS) {
        return;
    }
    let m = load_mesh(&Path::new(PARTS).join("gears_ascii_degenerate.stl"), Mm).unwrap();
    let tiny = (0..m.mesh.triangles.len())
        .filter(|&i| {
            let [a, b, c] = m.mesh.triangle(i);
            (b - a).cross(&(c - a)).norm() / 2.0 < 1e-8
        })
        .count();
    assert!(
        tiny >= 5,
        "SOURCES' 5 near-zero-area triangles should be kept, found {tiny}"
    );
}

fn expect_byte_error(name: &Path, bytes: &[u8], byte: u64, needles: &[&str]) {
    let e = load_mesh_bytes(name, bytes, Mm).expect_err("should fail");
    assert_eq!(e.location, Location::Byte(byte), "{e}");
    let shown = e.to_string();
    assert!(
        shown.starts_with(&format!("{}: byte {byte}: ", name.display())),
        "{shown}"
    );
    for n in needles {
        assert!(e.message.contains(n), "{shown} lacks {n:?}");
    }
}

#[test]
fn broken_variants_of_a_real_binary_file() {
    if !have(PARTS) {
        return;
    }
    let name = Path::new(PARTS).join("plate_holes.stl");
    let good = std::fs::read(&name).unwrap();
    let n = 1252u64; // SOURCES
    assert_eq!(good.len() as u64, 84 + 50 * n);

    // Truncated inside a triangle, inside the count, and exactly after a triangle.
    for len in [84 + 50 * 100 + 17, 82, 84 + 50 * 1000] {
        let needle = if len < 84 {
            "shorter than the 84-byte"
        } else {
            "truncated"
        };
        expect_byte_error(&name, &good[..len], len as u64, &[needle]);
    }
    // Cut inside the all-text "solid plate_holes   ..." header, it reads as an ASCII
    // solid that never ends: still an error naming the file.
    let e = load_mesh_bytes(&name, &good[..60], Mm).unwrap_err();
    assert!(
        e.to_string().starts_with(&format!("{}: ", name.display())),
        "{e}"
    );
    // Header count too small by 3: the size check reports both numbers.
    let mut miscount = good.clone();
    miscount[80..84].copy_from_slice(&((n - 3) as u32).to_le_bytes());
    expect_byte_error(
        &name,
        &miscount,
        84 + 50 * (n - 3),
        &["1249 triangles", "62684 bytes"],
    );
    // Header count too large by 1: the file is then truncated.
    miscount[80..84].copy_from_slice(&((n + 1) as u32).to_le_bytes());
    expect_byte_error(
        &name,
        &miscount,
        good.len() as u64,
        &["1253 triangles", "truncated"],
    );
    // NaN and infinity patched into triangle 501, vertex 2, y.
    let at = 84 + 50 * 500 + 12 + 12 + 4;
    for bad in [f32::NAN, f32::NEG_INFINITY] {
        let mut patched = good.clone();
        patched[at..at + 4].copy_from_slice(&bad.to_le_bytes());
        expect_byte_error(&name, &patched, at as u64, &["triangle 501, vertex 2: y"]);
    }
    // 49 trailing bytes load with a warning; 50 are one triangle too many.
    let mut longer = good.clone();
    longer.extend([0u8; 49]);
    let m = load_mesh_bytes(&name, &longer, Mm).unwrap();
    assert_eq!(m.warnings, vec![LoadWarning::TrailingBytes(49)]);
    longer.push(0);
    expect_byte_error(
        &name,
        &longer,
        good.len() as u64,
        &["1252 triangles", "62734 bytes"],
    );
}

#[test]
fn broken_variants_of_a_real_ascii_file() {
    if !have(PARTS) {
        return;
    }
    let name = Path::new(PARTS).join("cube_ascii_crlf_leading_space.stl");
    let text = std::fs::read_to_string(&name).unwrap();
    let lines: Vec<&str> = text.split('\n').collect();
    let vertex_line = lines.iter().position(|l| l.contains("vertex")).unwrap();
    let mut patched = lines.clone();
    let nan_line = "      vertex nan 0 0\r";
    patched[vertex_line] = nan_line;
    let e = load_mesh_bytes(&name, patched.join("\n").as_bytes(), Mm).unwrap_err();
    assert_eq!(e.location, Location::Line(vertex_line + 1), "{e}");
    assert!(e.to_string().contains("NaN or infinite"), "{e}");
    // Cut in the middle of the file: unterminated facet at the last line.
    let cut: String = lines[..vertex_line + 2].join("\n");
    let e = load_mesh_bytes(&name, cut.as_bytes(), Mm).unwrap_err();
    assert_eq!(e.location, Location::Line(vertex_line + 2), "{e}");
    assert!(e.message.contains("no 'endfacet'"), "{e}");
}

#[test]
fn turbine_blade_load_time() {
    if !have(PARTS) {
        return;
    }
    let path = Path::new(PARTS).join("turbine_blade_vtkdata.stl");
    let bytes = std::fs::read(&path).unwrap();
    let start = std::time::Instant::now();
    let m = load_mesh_bytes(&path, &bytes, Mm).unwrap();
    let elapsed = start.elapsed();
    eprintln!(
        "turbine blade: {} triangles parsed, merged and edge-counted in {:.3} s (this build profile)",
        m.source_triangles,
        elapsed.as_secs_f64()
    );
    assert_eq!(m.mesh.triangles.len(), 199034);
}
