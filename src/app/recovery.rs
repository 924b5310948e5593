//! The window's side of autosave and crash recovery (issue 7): one [`Autosave`] per open
//! plan, fed by comparing the plan with the last one it saw (so every kind of edit counts,
//! whoever made it), polled about once a second from the UI loop, written on quit; and at
//! start the recovery file newer than the project, offered to the operator.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use super::editor::Editor;
use super::session::Session;
use crate::path::workspace::{refresh_magnets, ActionError};
use crate::plan::Plan;
use crate::project::autosave::{
    discard_recovery, find_recovery, untitled_recovery_path, Autosave, Recovered, DEFAULT_INTERVAL,
};
use crate::render::part_mesh::PartMeshData;

/// How often the UI loop looks at the plan for autosave.
pub const POLL_EVERY: Duration = Duration::from_secs(1);

/// Autosave settings of the window.
#[derive(Clone, Debug)]
pub struct AutosaveConfig {
    /// Time from the first unsaved change to the recovery write.
    pub interval: Duration,
    /// Recovery file of untitled plans (default: [`untitled_recovery_path`]; `None` there
    /// too: untitled plans are not autosaved).
    pub untitled: Option<PathBuf>,
}

impl Default for AutosaveConfig {
    fn default() -> AutosaveConfig {
        AutosaveConfig {
            interval: DEFAULT_INTERVAL,
            untitled: untitled_recovery_path(),
        }
    }
}

/// Autosave of the plan open in the window.
#[derive(Debug)]
pub struct PlanAutosave {
    pub autosave: Autosave,
    /// The plan as last seen; a different plan means it changed.
    seen: Plan,
    last_poll: Option<Instant>,
}

impl PlanAutosave {
    /// Autosave for a plan just opened (`project`: its file, `None` for an untitled plan),
    /// and the recovered plan to offer, if a recovery file is newer than the project.
    /// `Err` carries a message for the status bar (an unreadable recovery file).
    pub fn start(
        config: &AutosaveConfig,
        project: Option<&Path>,
        plan: &Plan,
    ) -> (Option<PlanAutosave>, Result<Option<Recovered>, String>) {
        let autosave = match (project, &config.untitled) {
            (Some(p), _) => Autosave::for_project(p, config.interval),
            (None, Some(r)) => Autosave::untitled(r.clone(), config.interval),
            (None, None) => return (None, Ok(None)),
        };
        let found = find_recovery(project, autosave.recovery()).map_err(|e| e.to_string());
        let me = PlanAutosave {
            autosave,
            seen: plan.clone(),
            last_poll: None,
        };
        (Some(me), found)
    }

    /// Notes a change if `plan` differs from the last plan seen, and writes the recovery
    /// file once the interval has passed; at most once per [`POLL_EVERY`] unless `force`.
    /// Returns whether it wrote.
    pub fn poll(&mut self, now: Instant, plan: &Plan, force: bool) -> Result<bool, String> {
        if !force
            && self
                .last_poll
                .is_some_and(|t| now.saturating_duration_since(t) < POLL_EVERY)
        {
            return Ok(false);
        }
        self.last_poll = Some(now);
        self.observe(now, plan);
        self.autosave.poll(now, plan).map_err(|e| e.to_string())
    }

    /// Notes a change if `plan` differs from the last plan seen.
    pub fn observe(&mut self, now: Instant, plan: &Plan) {
        if *plan != self.seen {
            self.autosave.changed(now);
            self.seen = plan.clone();
        }
    }

    /// Saves the project to `path` (atomically) and drops the recovery file.
    pub fn save(&mut self, path: &Path, plan: &Plan) -> Result<(), String> {
        self.autosave.save(path, plan).map_err(|e| e.to_string())?;
        self.seen = plan.clone();
        Ok(())
    }

    /// On quit: unsaved changes go to the recovery file, a clean plan removes it.
    pub fn quit(&mut self, now: Instant, plan: &Plan) -> Result<(), String> {
        self.observe(now, plan);
        self.autosave.quit(plan).map_err(|e| e.to_string())
    }
}

/// The operator declined a recovered plan: its file goes.
pub fn decline(recovered: &Recovered) -> Result<(), String> {
    discard_recovery(&recovered.path).map_err(|e| e.to_string())
}

/// The editor's autosave and recovery commands.
impl Editor {
    /// Writes the recovery file when due (`force`: skip the once-a-second limit).
    /// Returns whether it wrote.
    pub fn poll_autosave(&mut self, now: Instant, force: bool) -> bool {
        if self.recovery_offer.is_some() {
            return false; // the operator has not answered yet: keep that file as it is
        }
        let (Some(a), Some(s)) = (&mut self.autosave, &self.session) else {
            return false;
        };
        match a.poll(now, &s.plan, force) {
            Ok(wrote) => wrote,
            Err(e) => {
                self.message = format!("autosave: {e}");
                false
            }
        }
    }

    /// On exit: unsaved changes go to the recovery file.
    pub fn quit_autosave(&mut self) {
        if self.recovery_offer.is_some() {
            return;
        }
        if let (Some(a), Some(s)) = (&mut self.autosave, &self.session) {
            if let Err(e) = a.quit(Instant::now(), &s.plan) {
                self.message = format!("autosave on quit: {e}");
            }
        }
    }

    /// Takes the offered recovered plan (an undoable edit when it is on the same part;
    /// on another part its scene is built first).
    pub fn accept_recovery(&mut self) {
        let Some(rec) = self.recovery_offer.take() else {
            return;
        };
        let Some(s) = &mut self.session else { return };
        if rec.plan.part == s.plan.part {
            let plan = rec.plan.clone();
            let _ = s.workspace.history.edit(&mut s.plan, |p| {
                *p = plan;
                p.normalize_legs();
                Ok::<_, ActionError>(())
            });
            refresh_magnets(&s.plan, &mut s.scene);
        } else {
            let anchor = s.plan_path.clone().unwrap_or_else(|| rec.path.clone());
            match Session::with_plan(rec.plan.clone(), &anchor) {
                Ok(mut n) => {
                    n.plan_path = s.plan_path.clone();
                    let data = PartMeshData::with_crease(n.scene.part.mesh(), self.crease_deg);
                    *s = n;
                    self.remesh = None;
                    self.pending_part = Some(data);
                    self.fit_pending = true;
                }
                Err(e) => {
                    self.message = format!("cannot restore the recovered plan: {e:#}");
                    self.recovery_offer = Some(rec);
                    return;
                }
            }
        }
        self.scene_changed();
        self.message = format!("restored the plan recovered from {}", rec.path.display());
    }

    /// Declines the offered recovered plan; its file is removed.
    pub fn decline_recovery(&mut self) {
        if let Some(rec) = self.recovery_offer.take() {
            self.message = match decline(&rec) {
                Ok(()) => "discarded the recovered plan".into(),
                Err(e) => format!("cannot remove the recovery file: {e}"),
            };
        }
    }
}
