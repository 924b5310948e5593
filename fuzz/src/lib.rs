//! The properties each fuzz target checks, as plain functions: they panic when HVCMM
//! misbehaves on the input (a panic inside HVCMM is a crash too). The `fuzz_targets/`
//! binaries feed them libFuzzer's inputs; `tests/reliability_fuzz_regressions.rs` in the
//! main crate replays the crashes found.

pub mod dmis_lines;

use arbitrary::{Arbitrary, Unstructured};
use hvcmm::geometry::error::{LoadError, Location};
use hvcmm::geometry::load::load_mesh_bytes;
use hvcmm::geometry::part::Part;
use hvcmm::geometry::pose::PartPose;
use hvcmm::geometry::Units;
use hvcmm::machine::HeadAngles;
use hvcmm::math::Point;
use hvcmm::plan::{PartRef, Plan, ProbeRef};
use hvcmm::project::{parse_plan, plan_to_string};
use hvcmm::replay::script::Script;
use hvcmm::replay::trajectory::{sample_count, ScriptSamples};
use std::path::Path;

/// A loader error names the file and a place in it (or says why the whole file fails).
fn check_load_error(name: &Path, e: &LoadError) {
    let shown = e.to_string();
    assert!(
        shown.starts_with(&format!("{}: ", name.display())),
        "{shown}"
    );
    assert_eq!(shown.lines().count(), 1, "{shown:?}");
    if e.location == Location::Whole {
        let m = &e.message;
        assert!(
            m.contains("no triangles") || m.contains("degenerate") || m.contains("empty"),
            "{shown}"
        );
    }
}

/// Loads `data` as a part named `name`; a loaded mesh must satisfy `Mesh`'s invariants and
/// give a `Part` with unit normals and a finite bounding box.
pub fn part_file(name: &str, data: &[u8]) {
    let name = Path::new(name);
    match load_mesh_bytes(name, data, Units::Mm) {
        Err(e) => check_load_error(name, &e),
        Ok(m) => {
            let mesh = m.mesh;
            assert!(!mesh.triangles.is_empty());
            for t in &mesh.triangles {
                assert!(t.iter().all(|&v| (v as usize) < mesh.vertices.len()));
                assert!(t[0] != t[1] && t[1] != t[2] && t[0] != t[2], "{t:?}");
            }
            for p in &mesh.vertices {
                assert!(p.coords.iter().all(|c| c.is_finite()), "{p:?}");
            }
            let part = Part::new(mesh);
            for i in 0..part.triangle_count() {
                let n = part.facet_normal(i as u32);
                assert!(
                    (n.norm() - 1.0).abs() < 1e-9,
                    "triangle {i}: normal {n:?} is not a unit vector"
                );
            }
            let bb = part.aabb();
            assert!(bb
                .min
                .coords
                .iter()
                .chain(bb.max.coords.iter())
                .all(|c| c.is_finite()));
        }
    }
}

/// A script that parses writes back as text that parses to the same script, and its
/// samples (the first few thousand) are finite.
pub fn script_text(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let file = Path::new("fuzz.ron");
    let script = match Script::parse(text, file) {
        Err(e) => {
            let shown = e.to_string();
            assert!(shown.starts_with("fuzz.ron:"), "{shown}");
            return;
        }
        Ok(s) => s,
    };
    let again = script.to_text().expect("a parsed script serialises");
    let back = Script::parse(&again, file)
        .unwrap_or_else(|e| panic!("written script does not parse: {e}\n{again}"));
    assert_eq!(back, script, "{again}");
    let count = sample_count(&script);
    assert!(count >= 1);
    for (i, s) in ScriptSamples::new(&script).take(5000).enumerate() {
        assert_eq!(s.tick, i as u64);
        assert!(s.position.coords.iter().all(|c| c.is_finite()), "{s:?}");
        assert!(s.velocity.iter().all(|c| c.is_finite()), "{s:?}");
    }
}

/// A plan that parses writes back as the same text, and exports a DMIS program without
/// non-numbers in it.
pub fn project_text(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let file = Path::new("fuzz.hvcmm.ron");
    let plan = match parse_plan(text, file) {
        Err(e) => {
            let shown = e.to_string();
            assert!(shown.starts_with("fuzz.hvcmm.ron:"), "{shown}");
            return;
        }
        Ok(p) => p,
    };
    let written = plan_to_string(&plan).expect("a parsed plan serialises");
    let back = parse_plan(&written, file)
        .unwrap_or_else(|e| panic!("written plan does not parse: {e}\n{written}"));
    assert_eq!(plan_to_string(&back).unwrap(), written);
    let program = hvcmm::dmis::write_program(&plan);
    let statements = dmis_lines::parse(&program).unwrap_or_else(|e| panic!("{e}\n{program}"));
    for s in &statements {
        for p in &s.params {
            let l = p.to_ascii_lowercase();
            assert!(
                !(l.contains("nan") || l.contains("inf")) || s.word == "DMISMN",
                "non-number in DMIS: {p}\n{program}"
            );
        }
    }
}

/// A finite number in `[-limit, limit]`, varied in magnitude.
fn coordinate(u: &mut Unstructured, limit: f64) -> arbitrary::Result<f64> {
    let raw = f64::arbitrary(u)?;
    let v = if raw.is_finite() { raw } else { 0.0 };
    let v = if v.abs() > limit { v % limit } else { v };
    Ok(match u8::arbitrary(u)? % 4 {
        0 => v,
        1 => (v * 1e4).round() / 1e4,
        2 => v * 1e-6,
        _ => (v % 1000.0).round(),
    })
}

fn point(u: &mut Unstructured, limit: f64) -> arbitrary::Result<Point> {
    Ok(Point::new(
        coordinate(u, limit)?,
        coordinate(u, limit)?,
        coordinate(u, limit)?,
    ))
}

/// A random valid plan: coordinates within the machine's reach (±1e6 mm, the device
/// sanity limit), positive approach, head angles on the index grid, any names.
pub fn arbitrary_plan(u: &mut Unstructured) -> arbitrary::Result<Plan> {
    let head = HeadAngles::new(
        7.5 * f64::from(u.int_in_range(0..=14u8)?),
        7.5 * f64::from(u.int_in_range(0..=48u8)?) - 180.0,
    )
    .expect("grid angles are valid");
    let units = *u.choose(&[Units::Mm, Units::Cm, Units::M, Units::In])?;
    let part = PartRef {
        path: String::arbitrary(u)?,
        units,
        pose: PartPose {
            translation: point(u, 1e4)?.coords,
            rotation: point(u, 360.0)?.coords,
        },
    };
    let probe = ProbeRef {
        probe: String::arbitrary(u)?,
        stylus: String::arbitrary(u)?,
        extension: Option::<String>::arbitrary(u)?,
        head,
        tip_diameter: 0.1 + coordinate(u, 50.0)?.abs(),
        stylus_length: coordinate(u, 500.0)?.abs(),
    };
    let approach = 1e-3 + coordinate(u, 1e3)?.abs();
    let mut plan = Plan::new(&String::arbitrary(u)?, part, probe, approach);
    let n = u.int_in_range(0..=40u8)?;
    for _ in 0..n {
        let p = point(u, 1e6)?;
        let normal = point(u, 1e3)?.coords;
        // A zero normal is refused (that is the plan's own check, not the writer's).
        let _ = plan.add_measuring_point(p, normal);
    }
    Ok(plan)
}

/// DMIS writer round trip: every number in the program reads back within the four-decimal
/// rounding of the plan's value, and the statements come in the documented order.
pub fn dmis_roundtrip(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let Ok(plan) = arbitrary_plan(&mut u) else {
        return;
    };
    dmis_lines::check_program(&plan, &hvcmm::dmis::write_program(&plan));
}

/// The DMIS check on a plan built from plain values (for regression tests).
pub fn dmis_check_plan(plan: &Plan) {
    dmis_lines::check_program(plan, &hvcmm::dmis::write_program(plan));
}
