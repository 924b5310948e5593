//! The headless harness end to end on the bundled sample part: scripts in, plan, DMIS and
//! trace out; determinism; refusals; script errors with line and column.

mod common;

use std::path::{Path, PathBuf};

use common::brute_closest;
use hvcmm::geometry::load::load_mesh;
use hvcmm::geometry::Units;
use hvcmm::replay::runner::replay_to_dir;

fn assets() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets")
}

fn write_script(dir: &Path, name: &str, body: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, body).unwrap();
    p
}

fn sample_part() -> String {
    assets().join("sample_step_block.stl").display().to_string()
}

#[test]
fn demo_session_captures_six_points_on_the_surface() {
    let dir = tempfile::tempdir().unwrap();
    let report = replay_to_dir(&assets().join("demo_session.ron"), dir.path()).unwrap();
    assert_eq!(report.captured, 6, "{report:?}");
    assert!(
        report.refusals.is_empty() && report.collisions.is_empty(),
        "{report:?}"
    );
    let plan = hvcmm::project::load_plan(&dir.path().join("plan.ron")).unwrap();
    let mesh = load_mesh(&assets().join("sample_step_block.stl"), Units::Mm)
        .unwrap()
        .mesh;
    // Expected faces, from the script: +z, +z, +x, +x, +y, -y
    let normals = [
        (0.0, 0.0, 1.0),
        (0.0, 0.0, 1.0),
        (1.0, 0.0, 0.0),
        (1.0, 0.0, 0.0),
        (0.0, 1.0, 0.0),
        (0.0, -1.0, 0.0),
    ];
    for (mp, n) in plan.points.iter().zip(normals) {
        let (d, _, _) = brute_closest(&mesh, &mp.point);
        assert!(d <= 1e-6, "MP {:?} is {d} mm off the surface", mp.point);
        let n = hvcmm::math::Vector::new(n.0, n.1, n.2);
        assert!(
            mp.normal.dot(&n) > 0.5f64.to_radians().cos(),
            "{:?} vs {n:?}",
            mp.normal
        );
        assert!((mp.offset_point - (mp.point + mp.normal * 5.0)).norm() < 1e-12);
    }
    let dmis = std::fs::read_to_string(dir.path().join("program.dmi")).unwrap();
    assert_eq!(dmis.matches("PTMEAS/CART").count(), 6);
    assert!(dmis.trim_end().ends_with("ENDFIL"));
    let trace = std::fs::read_to_string(dir.path().join("trace.csv")).unwrap();
    let mut lines = trace.lines();
    assert_eq!(
        lines.next(),
        Some("t,hip_x,hip_y,hip_z,proxy_x,proxy_y,proxy_z,fx,fy,fz,contact")
    );
    assert_eq!(lines.count(), report.ticks);
}

#[test]
fn two_runs_give_byte_identical_files() {
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    let script = assets().join("demo_session.ron");
    replay_to_dir(&script, a.path()).unwrap();
    replay_to_dir(&script, b.path()).unwrap();
    for f in ["plan.ron", "program.dmi", "trace.csv"] {
        let x = std::fs::read(a.path().join(f)).unwrap();
        let y = std::fs::read(b.path().join(f)).unwrap();
        assert!(!x.is_empty());
        assert!(x == y, "{f} differs between runs");
    }
}

#[test]
fn click_in_the_air_and_click_with_the_body_touching_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    // A90: the probe body is wider than the tip, so pressing the tip on the top face puts
    // the body into the part.
    let script = write_script(
        dir.path(),
        "refused.ron",
        &format!(
            r#"Script(
    part: "{}",
    units: "mm",
    start: (60.0, 10.0, 60.0),
    head: (a: 90.0, b: 0.0),
    steps: [
        Click,
        Move(to: (60.0, 10.0, 20.7), speed: 50.0),
        Hold(ms: 20),
        Click,
    ],
)"#,
            sample_part()
        ),
    );
    let report = replay_to_dir(&script, &dir.path().join("out")).unwrap();
    assert_eq!(report.captured, 0);
    assert_eq!(report.refusals.len(), 2, "{report:?}");
    assert!(
        report.refusals[0].contains("not touching"),
        "{}",
        report.refusals[0]
    );
    assert!(
        report.refusals[1].contains("probe body") && report.refusals[1].contains("not accessible"),
        "{}",
        report.refusals[1]
    );
    assert!(
        report.collisions.iter().any(|c| c.contains("probe body")),
        "{report:?}"
    );
    let trace = std::fs::read_to_string(dir.path().join("out/trace.csv")).unwrap();
    assert!(trace.lines().last().unwrap().ends_with(",invalid"));
}

#[test]
fn a_bad_script_names_its_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let script = write_script(
        dir.path(),
        "bad.ron",
        "Script(\n    part: \"x.stl\",\n    start: (0.0, 0.0, 1.0),\n    steps: [\n        Mvoe(to: (1.0, 2.0, 3.0), speed: 5.0),\n    ],\n)\n",
    );
    let err = replay_to_dir(&script, &dir.path().join("out")).unwrap_err();
    let msg = format!("{err:#}");
    assert!(msg.contains("bad.ron:5:"), "{msg}");
}

#[test]
fn a_missing_part_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let script = write_script(
        dir.path(),
        "s.ron",
        "Script(part: \"nope.stl\", units: \"mm\", start: (0.0, 0.0, 9.0), steps: [])",
    );
    let msg = format!(
        "{:#}",
        replay_to_dir(&script, &dir.path().join("out")).unwrap_err()
    );
    assert!(msg.contains("nope.stl"), "{msg}");
}
