//! Project files over time: autosave and crash recovery (`project::autosave`), plans of
//! other format versions, and plan values RON's types cannot check.

mod bin_support;
use bin_support::test_plan;

use std::fs;
use std::path::Path;
use std::time::{Duration, Instant, SystemTime};

use hvcmm::machine::HeadAngles;
use hvcmm::math::{Point, Vector};
use hvcmm::plan::{Plan, PLAN_FORMAT_VERSION};
use hvcmm::project::autosave::{
    discard_recovery, find_recovery, recovery_path, Autosave, DEFAULT_INTERVAL,
};
use hvcmm::project::{load_plan, parse_plan, plan_to_string, save_plan, ProjectError};

fn plan(points: usize) -> Plan {
    let mut p = test_plan("autosave test", HeadAngles::new(30.0, -90.0).unwrap());
    for i in 0..points {
        p.add_measuring_point(Point::new(i as f64, 2.0, 3.0), Vector::new(0.0, 0.0, 1.0))
            .unwrap();
    }
    p
}

fn set_mtime(path: &Path, t: SystemTime) {
    fs::File::options()
        .write(true)
        .open(path)
        .unwrap()
        .set_modified(t)
        .unwrap();
}

#[test]
fn autosave_writes_after_the_interval_and_a_save_removes_it() {
    let dir = tempfile::tempdir().unwrap();
    let project = dir.path().join("bracket.hvcmm.ron");
    let mut p = plan(1);
    let mut auto = Autosave::for_project(&project, Duration::from_secs(60));
    auto.save(&project, &p).unwrap();
    let recovery = recovery_path(&project);
    assert_eq!(auto.recovery(), recovery);
    assert_eq!(recovery, dir.path().join(".bracket.hvcmm.ron.recovery"));

    let t0 = Instant::now();
    // Nothing changed: nothing to write however long it waits.
    assert!(!auto.poll(t0 + Duration::from_secs(600), &p).unwrap());
    p.add_measuring_point(Point::new(9.0, 9.0, 9.0), Vector::x())
        .unwrap();
    auto.changed(t0);
    assert!(auto.has_unsaved_changes() && auto.needs_autosave());
    assert!(!auto.poll(t0 + Duration::from_secs(59), &p).unwrap());
    assert!(!recovery.exists());
    assert!(auto.poll(t0 + Duration::from_secs(60), &p).unwrap());
    assert_eq!(load_plan(&recovery).unwrap(), p);
    assert!(auto.has_unsaved_changes() && !auto.needs_autosave());
    // Written once per change, not at every poll.
    assert!(!auto.poll(t0 + Duration::from_secs(200), &p).unwrap());
    // The start after a crash (no quit) finds it: newer than the project, different.
    let found = find_recovery(Some(&project), &recovery)
        .unwrap()
        .expect("recovery");
    assert_eq!(found.plan, p);
    assert_eq!(found.path, recovery);
    // A save makes it stale and removes it.
    auto.save(&project, &p).unwrap();
    assert!(!recovery.exists() && !auto.has_unsaved_changes());
    assert_eq!(find_recovery(Some(&project), &recovery).unwrap(), None);
    assert_eq!(load_plan(&project).unwrap(), p);
}

#[test]
fn quit_keeps_unsaved_work_and_a_clean_exit_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let project = dir.path().join("p.ron");
    let mut p = plan(2);
    save_plan(&project, &p).unwrap();
    let mut auto = Autosave::for_project(&project, DEFAULT_INTERVAL);
    let t0 = Instant::now();
    p.remove_measuring_point(1).unwrap();
    auto.changed(t0);
    auto.quit(&p).unwrap();
    let recovery = auto.recovery().to_path_buf();
    let found = find_recovery(Some(&project), &recovery)
        .unwrap()
        .expect("offered");
    assert_eq!(found.plan, p);
    assert_ne!(load_plan(&project).unwrap(), p);

    // After an autosave with nothing changed since, quitting keeps the recovery file.
    let mut auto = Autosave::for_project(&project, Duration::ZERO);
    p.remove_measuring_point(1).unwrap();
    auto.changed(t0);
    assert!(auto.poll(t0, &p).unwrap());
    auto.quit(&p).unwrap();
    assert_eq!(
        find_recovery(Some(&project), &recovery)
            .unwrap()
            .unwrap()
            .plan,
        p
    );

    // The operator declines the recovery: it is gone.
    discard_recovery(&recovery).unwrap();
    discard_recovery(&recovery).unwrap(); // twice is fine
    assert_eq!(find_recovery(Some(&project), &recovery).unwrap(), None);

    // A session without changes removes any recovery file on quit.
    fs::write(&recovery, plan_to_string(&p).unwrap()).unwrap();
    let mut auto = Autosave::for_project(&project, DEFAULT_INTERVAL);
    auto.quit(&p).unwrap();
    assert!(!recovery.exists());
    // Discarding changes: no recovery either.
    let mut auto = Autosave::for_project(&project, DEFAULT_INTERVAL);
    auto.changed(t0);
    auto.discard().unwrap();
    auto.quit(&p).unwrap();
    assert!(!recovery.exists());
}

#[test]
fn stale_or_identical_recovery_files_are_not_offered() {
    let dir = tempfile::tempdir().unwrap();
    let project = dir.path().join("p.ron");
    let recovery = recovery_path(&project);
    let old = plan(1);
    let new = plan(3);
    save_plan(&project, &new).unwrap();
    // Older than the project: stale, removed.
    fs::write(&recovery, plan_to_string(&old).unwrap()).unwrap();
    set_mtime(&recovery, SystemTime::now() - Duration::from_secs(3600));
    assert_eq!(find_recovery(Some(&project), &recovery).unwrap(), None);
    assert!(!recovery.exists());
    // Newer but the same plan: nothing to recover.
    fs::write(&recovery, plan_to_string(&new).unwrap()).unwrap();
    set_mtime(&recovery, SystemTime::now() + Duration::from_secs(3600));
    assert_eq!(find_recovery(Some(&project), &recovery).unwrap(), None);
    // A project that no longer exists: the recovery is offered.
    fs::write(&recovery, plan_to_string(&old).unwrap()).unwrap();
    fs::remove_file(&project).unwrap();
    assert_eq!(
        find_recovery(Some(&project), &recovery)
            .unwrap()
            .unwrap()
            .plan,
        old
    );
    // A damaged recovery file is an error naming it, and is kept.
    fs::write(&recovery, "Plan(version: 1, name: ").unwrap();
    let e = find_recovery(Some(&project), &recovery).unwrap_err();
    assert!(e.to_string().contains(".p.ron.recovery"), "{e}");
    assert!(recovery.exists());
}

#[test]
fn untitled_plans_recover_from_the_state_folder() {
    let dir = tempfile::tempdir().unwrap();
    let recovery = dir.path().join("state/hvcmm/untitled.recovery");
    let mut auto = Autosave::untitled(recovery.clone(), Duration::ZERO);
    assert_eq!(auto.project(), None);
    let p = plan(4);
    let t0 = Instant::now();
    auto.changed(t0);
    assert!(auto.poll(t0, &p).unwrap()); // creates the folder
    assert_eq!(find_recovery(None, &recovery).unwrap().unwrap().plan, p);
    // "Save as" moves it to a project; the untitled recovery goes.
    let project = dir.path().join("named.ron");
    auto.save(&project, &p).unwrap();
    assert!(!recovery.exists());
    assert_eq!(auto.recovery(), recovery_path(&project));
    assert_eq!(auto.project(), Some(project.as_path()));
}

fn current_text() -> String {
    plan_to_string(&plan(2)).unwrap()
}

#[test]
fn plans_of_other_versions_say_which_version() {
    assert_eq!(PLAN_FORMAT_VERSION, 1);
    let path = Path::new("old.hvcmm.ron");
    for v in [0u32, 2, 99, u32::MAX] {
        let text = current_text().replace("version: 1,", &format!("version: {v},"));
        let e = parse_plan(&text, path).unwrap_err();
        assert!(
            matches!(e, ProjectError::Version { found, expected: 1, .. } if found == v),
            "{e}"
        );
        let shown = e.to_string();
        assert!(shown.contains(&format!("version {v}")) && shown.contains("old.hvcmm.ron"));
    }
    // A plan from before the version field: a parse error naming the missing field.
    let text = current_text().replace("    version: 1,\n", "");
    let e = parse_plan(&text, path).unwrap_err();
    assert!(matches!(e, ProjectError::Parse { .. }), "{e}");
    assert!(e.to_string().contains("version"), "{e}");
    // Version 1 files written before the optional fields existed still load.
    let minimal = "Plan(version: 1, name: \"old\", part: (path: \"a.stl\", units: mm),\n\
                   probe: (probe: \"TP20\", stylus: \"M2-2x20\", tip_diameter: 2.0),\n\
                   approach: 4.0)\n";
    let p = parse_plan(minimal, path).unwrap();
    assert_eq!(p.points.len(), 0);
    assert_eq!(p.probe.head, HeadAngles::default());
    assert_eq!(p.probe.extension, None);
}

#[test]
fn values_no_plan_can_have_are_refused_with_the_field() {
    let path = Path::new("bad.ron");
    let text = current_text();
    let cases = [
        ("approach: 5.0", "approach: NaN", "approach"),
        ("approach: 5.0", "approach: -1.0", "approach"),
        ("tip_diameter: 2.0", "tip_diameter: inf", "tip_diameter"),
        ("a: 30.0", "a: 31.0", "head"),
        ("(0.0, 0.0, 1.0)", "(0.0, 0.0, 2.0)", "unit vector"),
        (
            "(0.0, 2.0, 3.0)",
            "(NaN, 2.0, 3.0)",
            "measuring point 1: point",
        ),
        (
            "(1.0, 2.0, 8.0)",
            "(1.0, -inf, 8.0)",
            "measuring point 2: offset_point",
        ),
    ];
    for (from, to, needle) in cases {
        assert!(text.contains(from), "{from} not in\n{text}");
        let bad = text.replacen(from, to, 1);
        let e = parse_plan(&bad, path).unwrap_err();
        assert!(matches!(e, ProjectError::Invalid { .. }), "{to}: {e}");
        let shown = e.to_string();
        assert!(
            shown.starts_with("bad.ron: ") && shown.contains(needle),
            "{shown}"
        );
    }
    assert!(parse_plan(&text, path).is_ok());
}
