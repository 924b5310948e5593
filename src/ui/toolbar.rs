//! The toolbar over the viewport (the path and file actions a session runs most: link,
//! check, bypass, undo/redo, save, open, export DMIS), the file list that opens a part or
//! plan with one click (no typing), and [`tracked`]: named buttons whose centres the
//! window reports with `--report-ui`, so a test can drive it with a real mouse.

use std::path::{Path, PathBuf};

use egui::{Response, Ui};

use crate::app::editor::Editor;
use crate::path::Action;

/// Records a visible widget's centre under `name` (egui points) and returns it.
pub fn tracked(ui: &Ui, ed: &mut Editor, name: &str, r: Response) -> Response {
    let c = r.rect.center();
    if ui.clip_rect().contains(c) {
        ed.widgets.insert(name.to_string(), [c.x, c.y]);
    }
    r
}

fn button(ui: &mut Ui, ed: &mut Editor, name: &str, enabled: bool) -> bool {
    let r = ui.add_enabled(enabled, egui::Button::new(name));
    tracked(ui, ed, name, r).clicked()
}

/// The toolbar.
pub fn toolbar(ui: &mut Ui, ed: &mut Editor) {
    let busy = ed.busy.is_some();
    let (n, can_undo, can_redo) = match &ed.session {
        Some(s) => (
            s.plan.points.len(),
            s.workspace.history.can_undo(),
            s.workspace.history.can_redo(),
        ),
        None => (0, false, false),
    };
    let mut action = None;
    ui.horizontal(|ui| {
        if button(ui, ed, "Link", !busy && n > 1) {
            action = Some(Action::LinkPath);
        }
        if button(ui, ed, "Check path", !busy && n > 0) {
            action = Some(Action::CheckPath);
        }
        if button(ui, ed, "Auto bypass", !busy && n > 1) {
            action = Some(Action::AutoBypass);
        }
        ui.separator();
        if button(ui, ed, "Undo", !busy && can_undo) {
            action = Some(Action::Undo);
        }
        if button(ui, ed, "Redo", !busy && can_redo) {
            action = Some(Action::Redo);
        }
        ui.separator();
        if button(ui, ed, "Save plan", n > 0 || ed.session.is_some()) {
            let path = PathBuf::from(ed.save_field.trim());
            ed.save(&path);
        }
        if button(ui, ed, "Open saved plan", !busy) {
            let path = PathBuf::from(ed.save_field.trim());
            ed.open_in_background(&path);
        }
        if button(ui, ed, "Export DMIS", ed.session.is_some()) {
            let path = PathBuf::from(ed.dmis_field.trim());
            ed.export_dmis(&path);
        }
    });
    if let Some(a) = action {
        ed.action(a);
    }
}

/// The entries of `dir`: sub-folders first, then files, each sorted by name.
pub fn list_dir(dir: &Path) -> Vec<(String, bool)> {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut v: Vec<(String, bool)> = rd
        .filter_map(Result::ok)
        .filter_map(|e| {
            let name = e.file_name().to_str()?.to_string();
            let is_dir = e.file_type().ok()?.is_dir();
            (!name.starts_with('.')).then_some((name, is_dir))
        })
        .collect();
    v.sort_by(|a, b| b.1.cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
    v
}

/// The file list of `ed.browse_dir`: a folder opens it, a file opens as part or plan.
pub fn file_list(ui: &mut Ui, ed: &mut Editor) {
    let busy = ed.busy.is_some();
    ui.label(format!("folder {}", ed.browse_dir.display()));
    let mut go: Option<PathBuf> = None;
    let mut open: Option<PathBuf> = None;
    let up = ui.add_enabled(!busy, egui::Button::new("..").small());
    if tracked(ui, ed, "file:..", up).clicked() {
        go = Some(ed.browse_dir.join(".."));
    }
    for (name, is_dir) in list_dir(&ed.browse_dir) {
        let text = if is_dir {
            format!("file:{name}/")
        } else {
            format!("file:{name}")
        };
        let r = ui.add_enabled(!busy, egui::Button::new(&text[5..]).small());
        if tracked(ui, ed, &text, r).clicked() {
            let p = ed.browse_dir.join(&name);
            if is_dir {
                go = Some(p);
            } else {
                open = Some(p);
            }
        }
    }
    if let Some(d) = go {
        ed.browse_dir = d.canonicalize().unwrap_or(d);
    }
    if let Some(p) = open {
        ed.open_field = p.display().to_string();
        ed.open_in_background(&p);
    }
}
