//! The `hvcmm` binary: exit codes and messages a user sees.

mod bin_support;
use bin_support::{hvcmm, RunOk};

use std::path::PathBuf;

fn sample() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/sample_step_block.stl")
}

#[test]
fn info_prints_triangles_box_and_units() {
    let out = hvcmm().arg("info").arg(sample()).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("20"), "{text}");
    assert!(
        text.contains("80") && text.contains("60") && text.contains("35"),
        "{text}"
    );
    assert!(text.to_lowercase().contains("mm"), "{text}");
}

#[test]
fn a_truncated_part_fails_with_one_line_naming_file_and_offset() {
    let dir = tempfile::tempdir().unwrap();
    let bytes = std::fs::read(sample()).unwrap();
    let cut = dir.path().join("cut.stl");
    std::fs::write(&cut, &bytes[..bytes.len() - 7]).unwrap();
    let out = hvcmm().arg("info").arg(&cut).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("cut.stl") && err.contains("byte"), "{err}");
}

#[test]
fn replay_then_export_round_trips_the_program() {
    let dir = tempfile::tempdir().unwrap();
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/demo_session.ron");
    let out = hvcmm()
        .arg("replay")
        .arg(&script)
        .arg("--out")
        .arg(dir.path())
        .ok();
    assert!(String::from_utf8_lossy(&out.stdout).contains("6 measuring points"));
    let exported = dir.path().join("again.dmi");
    hvcmm()
        .arg("export")
        .arg(dir.path().join("plan.ron"))
        .arg("--dmis")
        .arg(&exported)
        .ok();
    assert_eq!(
        std::fs::read(&exported).unwrap(),
        std::fs::read(dir.path().join("program.dmi")).unwrap()
    );
}

#[test]
fn export_of_a_broken_plan_names_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let plan = dir.path().join("p.ron");
    std::fs::write(&plan, "(\n  version: 1,\n  name: \"x\"\n  part: ()\n)\n").unwrap();
    let out = hvcmm()
        .arg("export")
        .arg(&plan)
        .arg("--dmis")
        .arg(dir.path().join("o.dmi"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("p.ron:"), "{err}");
    assert!(!dir.path().join("o.dmi").exists());
}
