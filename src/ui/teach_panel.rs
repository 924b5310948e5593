//! The Path panel's Teach and Simulate sections. Teach: the teach pendant of the selected
//! guiding segment driven with the mouse (src/app/teach_drive.rs), its settings, and the
//! force constraint plane (through the segment facing the view, horizontal at the
//! segment's start height, or a typed point and normal; cleared). Simulate: play, pause
//! and stop the simulated CMM run (src/app/simulate.rs) with its speeds, speed factor and
//! a progress bar. Buttons are [`tracked`] for `--report-ui`.

use egui::Ui;

use super::toolbar::tracked;
use crate::app::editor::Editor;
use crate::math::{Point, Vector};
use crate::path::teach::TeachProgress;
use crate::path::Action;

fn button(ui: &mut Ui, ed: &mut Editor, name: &str, enabled: bool) -> bool {
    let r = ui.add_enabled(enabled, egui::Button::new(name));
    tracked(ui, ed, name, r).clicked()
}

fn xyz(ui: &mut Ui, label: &str, v: &mut [f64; 3]) -> bool {
    let mut changed = false;
    ui.horizontal(|ui| {
        ui.label(label);
        for c in v.iter_mut() {
            changed |= ui.add(egui::DragValue::new(c).speed(0.5)).changed();
        }
    });
    changed
}

/// The Teach section.
pub fn teach_section(ui: &mut Ui, ed: &mut Editor) {
    let busy = ed.busy.is_some();
    let has_plane = ed.sync_constraint_fields();
    let Some(s) = &ed.session else { return };
    let mut settings = s.workspace.teach;
    let legs = s.plan.legs.len();
    let to_part = s.scene.part_pose_inv;
    let mut action = None;
    ui.horizontal(|ui| {
        ui.label("end tolerance");
        let mut changed = ui
            .add(
                egui::DragValue::new(&mut settings.tolerance)
                    .range(0.05..=50.0)
                    .speed(0.05)
                    .suffix(" mm"),
            )
            .changed();
        ui.label("simplify");
        changed |= ui
            .add(
                egui::DragValue::new(&mut settings.threshold)
                    .range(0.05..=50.0)
                    .speed(0.05)
                    .suffix(" mm"),
            )
            .changed();
        if changed {
            action = Some(Action::Teach {
                tolerance: settings.tolerance,
                threshold: settings.threshold,
            });
        }
    });
    ui.horizontal(|ui| {
        ui.label("HIP speed");
        ui.add(
            egui::DragValue::new(&mut ed.teach.speed)
                .range(1.0..=1000.0)
                .suffix(" mm/s"),
        );
    });
    let selected = ed.segment.filter(|&k| k >= 1 && k <= legs);
    let status = ed.teach.drive.as_ref().map(|d| {
        let what = match d.progress() {
            TeachProgress::Waiting => "waiting: bring the tip to either end".to_string(),
            TeachProgress::Recording => format!(
                "recording ({} trail points, {} samples skipped in contact)",
                d.trail().len(),
                d.skipped()
            ),
            TeachProgress::Reached => "reached the other end".into(),
        };
        let h = to_part * d.hip();
        format!(
            "teaching segment {}: {what}; HIP ({:.2}, {:.2}, {:.2})",
            d.segment(),
            h.x,
            h.y,
            h.z
        )
    });
    ui.horizontal(|ui| {
        if status.is_none() {
            let label = match selected {
                Some(k) => format!("teach segment {k}"),
                None => "select a segment to teach".into(),
            };
            ui.label(label);
            if button(ui, ed, "Begin teach", !busy && selected.is_some()) {
                ed.begin_teach();
            }
        } else if button(ui, ed, "End teach", !busy) {
            ed.end_teach();
        }
    });
    if let Some(st) = status {
        ui.label(st);
        ui.label(if has_plane {
            "the cursor moves the HIP on the constraint plane"
        } else {
            "the cursor moves the HIP on a plane facing the view; the wheel moves it nearer or further"
        });
    }
    ui.label("constraint plane");
    ui.horizontal(|ui| {
        if button(ui, ed, "Plane facing view", !busy && selected.is_some()) {
            ed.constraint_facing_view();
        }
        if button(ui, ed, "Plane horizontal", !busy && selected.is_some()) {
            ed.constraint_horizontal();
        }
        if button(ui, ed, "Clear plane", !busy && has_plane) {
            action = Some(Action::ClearConstraint);
        }
    });
    let mut p = [
        ed.teach.plane_point.x,
        ed.teach.plane_point.y,
        ed.teach.plane_point.z,
    ];
    let mut n = [
        ed.teach.plane_normal.x,
        ed.teach.plane_normal.y,
        ed.teach.plane_normal.z,
    ];
    xyz(ui, "point", &mut p);
    xyz(ui, "normal", &mut n);
    ed.teach.plane_point = Point::new(p[0], p[1], p[2]);
    ed.teach.plane_normal = Vector::new(n[0], n[1], n[2]);
    ui.horizontal(|ui| {
        ui.label(if has_plane { "active" } else { "none" });
        if button(ui, ed, "Set plane", !busy) {
            let (p, n) = (ed.teach.plane_point, ed.teach.plane_normal);
            ed.set_constraint(p, n);
        }
    });
    if let Some(a) = action {
        ed.action(a);
    }
}

/// The Simulate section.
pub fn simulate_section(ui: &mut Ui, ed: &mut Editor) {
    let Some(s) = &ed.session else { return };
    let n = s.plan.points.len();
    let teaching = ed.teaching();
    ui.horizontal(|ui| {
        ui.label("travel");
        ui.add(
            egui::DragValue::new(&mut ed.sim.speeds.travel)
                .range(0.5..=1000.0)
                .suffix(" mm/s"),
        );
        ui.label("touch");
        ui.add(
            egui::DragValue::new(&mut ed.sim.speeds.touch)
                .range(0.1..=100.0)
                .suffix(" mm/s"),
        );
    });
    ui.horizontal(|ui| {
        ui.label("speed factor");
        ui.add(
            egui::DragValue::new(&mut ed.sim.factor)
                .range(0.1..=50.0)
                .speed(0.05)
                .suffix("x"),
        );
    });
    let playing = ed.sim.run.as_ref().is_some_and(|r| r.is_playing());
    ui.horizontal(|ui| {
        if button(ui, ed, "Play run", !playing && !teaching && n > 0) {
            ed.sim_play();
        }
        if button(ui, ed, "Pause run", playing) {
            ed.sim_pause();
        }
        let has_run = ed.sim.run.is_some();
        if button(ui, ed, "Stop run", has_run) {
            ed.sim_stop();
        }
    });
    let Some(r) = &ed.sim.run else { return };
    let piece = r.piece().map(|p| p.kind.describe()).unwrap_or_default();
    let text = format!(
        "{:.1} / {:.1} s, {} of {n} touches, {piece}",
        r.time(),
        r.path().duration(),
        r.touched()
    );
    ui.add(egui::ProgressBar::new(r.progress() as f32).text(text));
    if let Some(c) = r.crash() {
        ui.colored_label(egui::Color32::RED, c.describe());
    } else if r.finished() {
        ui.colored_label(egui::Color32::GREEN, "the run finished without a collision");
    }
}
