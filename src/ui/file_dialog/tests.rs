//! The dialog's rules on real folders (a temporary tree).

use super::*;
use std::fs;

/// root/
///   b_sub/ (inner.stl)    A_sub/    .hidden/
///   part.STL (3 B)  model.obj (2000 B)  plan.ron  notes.txt  prog.dmi  .secret.stl
fn tree() -> tempfile::TempDir {
    let t = tempfile::tempdir().unwrap();
    let r = t.path();
    for d in ["b_sub", "A_sub", ".hidden"] {
        fs::create_dir(r.join(d)).unwrap();
    }
    fs::write(r.join("b_sub/inner.stl"), "x").unwrap();
    fs::write(r.join("part.STL"), "abc").unwrap();
    fs::write(r.join("model.obj"), vec![b'v'; 2000]).unwrap();
    for f in ["plan.ron", "notes.txt", "prog.dmi", ".secret.stl"] {
        fs::write(r.join(f), f).unwrap();
    }
    t
}

fn names(d: &FileDialog) -> Vec<String> {
    d.entries().iter().map(|e| e.name.clone()).collect()
}

fn canon(p: &Path) -> PathBuf {
    p.canonicalize().unwrap()
}

#[test]
fn the_listing_is_folders_then_matching_files_sorted_hidden_left_out() {
    let t = tree();
    let mut d = FileDialog::new(DialogMode::Open, t.path(), "");
    assert_eq!(d.folder(), canon(t.path()));
    assert_eq!(
        names(&d),
        ["A_sub", "b_sub", "model.obj", "part.STL", "plan.ron"]
    );
    let e = d.entries();
    assert!(e[0].is_dir && e[1].is_dir && !e[2].is_dir);
    assert_eq!(e[2].size, Some(2000));
    assert_eq!(e[3].size, Some(3));
    assert!(e[0].size.is_none() && e[3].modified.is_some());
    d.all_files = true;
    assert_eq!(
        names(&d),
        [
            "A_sub",
            "b_sub",
            "model.obj",
            "notes.txt",
            "part.STL",
            "plan.ron",
            "prog.dmi"
        ]
    );
    d.sort = SortBy::Size;
    assert_eq!(names(&d)[2], "model.obj");
    assert_eq!(*names(&d).last().unwrap(), "part.STL");
    let save = FileDialog::new(DialogMode::SavePlan, t.path(), "");
    assert_eq!(names(&save), ["A_sub", "b_sub", "plan.ron"]);
    let export = FileDialog::new(DialogMode::ExportDmis, t.path(), "");
    assert_eq!(names(&export), ["A_sub", "b_sub", "prog.dmi"]);
}

#[test]
fn folders_open_parent_goes_up_and_typed_folders_work() {
    let t = tree();
    let mut d = FileDialog::new(DialogMode::Open, t.path(), "");
    d.click("b_sub");
    assert_eq!(
        d.folder(),
        canon(t.path()),
        "one click only selects a folder"
    );
    assert_eq!(d.activate("b_sub"), Outcome::Stay);
    assert_eq!(d.folder(), canon(&t.path().join("b_sub")));
    assert_eq!(names(&d), ["inner.stl"]);
    assert!(d.up());
    assert_eq!(d.folder(), canon(t.path()));
    d.folder_field = "A_sub".into();
    assert!(d.go_to_typed_folder());
    assert_eq!(d.folder(), canon(&t.path().join("A_sub")));
    assert_eq!(
        d.folder_field,
        canon(&t.path().join("A_sub")).display().to_string()
    );
    // A folder selected, then OK: it opens.
    d.up();
    d.click("b_sub");
    assert_eq!(d.accept(), Outcome::Stay);
    assert_eq!(d.folder(), canon(&t.path().join("b_sub")));
    // A folder typed as the file name opens too.
    d.up();
    d.file_name = "A_sub".into();
    assert_eq!(d.accept(), Outcome::Stay);
    assert_eq!(d.folder(), canon(&t.path().join("A_sub")));
    assert_eq!(d.file_name, "");
}

#[test]
fn unreadable_or_missing_folders_show_an_error_and_the_dialog_stays() {
    let t = tree();
    let mut d = FileDialog::new(DialogMode::Open, t.path(), "");
    let before = names(&d);
    assert!(!d.navigate(&t.path().join("no such folder")));
    assert!(
        d.error.as_deref().unwrap().contains("no such folder"),
        "{:?}",
        d.error
    );
    assert_eq!(d.folder(), canon(t.path()));
    assert_eq!(names(&d), before);
    // A file is not a folder.
    d.folder_field = t.path().join("notes.txt").display().to_string();
    assert!(!d.go_to_typed_folder());
    assert!(d.error.is_some());
    assert_eq!(d.folder_field, canon(t.path()).display().to_string());
    // Moving somewhere readable clears the error.
    assert!(d.activate("A_sub") == Outcome::Stay && d.error.is_none());
    // A dialog started in a missing folder opens in the working directory and says why.
    let d = FileDialog::new(DialogMode::Open, &t.path().join("gone"), "");
    assert_eq!(d.folder(), canon(&std::env::current_dir().unwrap()));
    assert!(d.error.as_deref().unwrap().contains("gone"));
}

#[test]
fn open_chooses_existing_files_by_click_and_ok_double_click_or_typed_path() {
    let t = tree();
    let mut d = FileDialog::new(DialogMode::Open, t.path(), "");
    d.click("part.STL");
    assert_eq!(d.file_name, "part.STL");
    assert_eq!(d.selected.as_deref(), Some("part.STL"));
    assert_eq!(
        d.accept(),
        Outcome::Chosen(canon(t.path()).join("part.STL"))
    );
    assert_eq!(
        d.activate("model.obj"),
        Outcome::Chosen(canon(t.path()).join("model.obj"))
    );
    d.selected = None;
    d.file_name = "b_sub/inner.stl".into();
    assert_eq!(
        d.accept(),
        Outcome::Chosen(canon(t.path()).join("b_sub/inner.stl"))
    );
    let abs = t.path().join("plan.ron");
    d.file_name = abs.display().to_string();
    assert_eq!(d.accept(), Outcome::Chosen(abs));
    d.file_name = "missing.stl".into();
    assert_eq!(d.accept(), Outcome::Stay);
    assert!(d.error.as_deref().unwrap().contains("missing.stl"));
    d.file_name = "  ".into();
    assert_eq!(d.accept(), Outcome::Stay);
    assert!(d.error.as_deref().unwrap().contains("file name"));
}

#[test]
fn save_adds_the_extension_and_asks_before_overwriting() {
    let t = tree();
    let root = canon(t.path());
    let mut d = FileDialog::new(DialogMode::SavePlan, t.path(), "new plan");
    assert_eq!(d.resolve().unwrap(), root.join("new plan.ron"));
    assert_eq!(d.accept(), Outcome::Chosen(root.join("new plan.ron")));
    d.file_name = "draft.RON".into();
    assert_eq!(d.accept(), Outcome::Chosen(root.join("draft.RON")));
    // An existing file: the question, then the answer.
    d.click("plan.ron");
    assert_eq!(d.accept(), Outcome::AskOverwrite);
    assert_eq!(
        d.overwrite.as_deref(),
        Some(root.join("plan.ron").as_path())
    );
    assert_eq!(d.answer_overwrite(false), Outcome::Stay);
    assert!(d.overwrite.is_none());
    assert_eq!(d.accept(), Outcome::AskOverwrite);
    assert_eq!(
        d.answer_overwrite(true),
        Outcome::Chosen(root.join("plan.ron"))
    );
    // "plan" also names the existing plan.ron.
    d.file_name = "plan".into();
    assert_eq!(d.accept(), Outcome::AskOverwrite);
    // Into a folder that does not exist: refused with the reason.
    d.overwrite = None;
    d.file_name = "nowhere/plan.ron".into();
    assert_eq!(d.accept(), Outcome::Stay);
    assert!(d.error.as_deref().unwrap().contains("does not exist"));
    // DMIS: .dmi or .dms kept, anything else gets .dmi.
    let mut x = FileDialog::new(DialogMode::ExportDmis, t.path(), "run.dms");
    assert_eq!(x.accept(), Outcome::Chosen(root.join("run.dms")));
    x.file_name = "run.txt".into();
    assert_eq!(x.accept(), Outcome::Chosen(root.join("run.txt.dmi")));
    x.file_name = "prog".into();
    assert_eq!(x.accept(), Outcome::AskOverwrite);
}

#[test]
fn arrow_keys_walk_the_listing_and_recent_folders_keep_the_latest_first() {
    let t = tree();
    let mut d = FileDialog::new(DialogMode::Open, t.path(), "");
    d.move_selection(1);
    assert_eq!(d.selected.as_deref(), Some("A_sub"));
    d.move_selection(3);
    assert_eq!(d.selected.as_deref(), Some("part.STL"));
    assert_eq!(d.file_name, "part.STL");
    d.move_selection(10);
    assert_eq!(d.selected.as_deref(), Some("plan.ron"));
    d.move_selection(-1);
    assert_eq!(d.selected.as_deref(), Some("part.STL"));
    let mut r = RecentFolders::default();
    for k in 0..10 {
        r.push(Path::new(&format!("/f{k}")));
    }
    r.push(Path::new("/f5"));
    assert_eq!(r.list().len(), RecentFolders::MAX);
    assert_eq!(r.list()[0], Path::new("/f5"));
    assert_eq!(r.list()[1], Path::new("/f9"));
    assert_eq!(
        r.list().iter().filter(|f| *f == Path::new("/f5")).count(),
        1
    );
}

#[test]
fn sizes_and_dates_read_as_people_write_them() {
    assert_eq!(format_size(0), "0 B");
    assert_eq!(format_size(1023), "1023 B");
    assert_eq!(format_size(1536), "1.5 KB");
    assert_eq!(format_size(5 * 1024 * 1024), "5.0 MB");
    let at = |s: u64| UNIX_EPOCH + std::time::Duration::from_secs(s);
    assert_eq!(format_time(at(0)), "1970-01-01 00:00");
    // 2000-02-29 12:34 UTC (a leap day) and 2024-12-31 23:59.
    assert_eq!(format_time(at(951_827_640)), "2000-02-29 12:34");
    assert_eq!(format_time(at(1_735_689_540)), "2024-12-31 23:59");
}

#[test]
fn recent_folders_are_kept_between_runs_and_gone_folders_dropped() {
    let root = tempfile::tempdir().unwrap();
    let (a, b, gone) = (
        root.path().join("a"),
        root.path().join("b"),
        root.path().join("gone"),
    );
    for d in [&a, &b, &gone] {
        std::fs::create_dir(d).unwrap();
    }
    let mut r = RecentFolders::default();
    r.push(&gone);
    r.push(&a);
    r.push(&b); // most recent first: b, a, gone
    let file = root.path().join("state/hvcmm/recent_folders.txt");
    r.save(&file).unwrap();
    assert_eq!(RecentFolders::load(&file), r);
    // A folder removed since, a relative path and a blank line are left out; the order
    // stays most recent first.
    std::fs::remove_dir(&gone).unwrap();
    let text = std::fs::read_to_string(&file).unwrap() + "\nrelative/dir\n\n";
    std::fs::write(&file, text).unwrap();
    let back = RecentFolders::load(&file);
    assert_eq!(back.list(), &[b.clone(), a.clone()]);
    // A missing or non-UTF-8 file is an empty list, never an error.
    assert!(RecentFolders::load(&root.path().join("none.txt"))
        .list()
        .is_empty());
    std::fs::write(&file, [0xff, 0xfe, b'\n']).unwrap();
    assert!(RecentFolders::load(&file).list().is_empty());
}
