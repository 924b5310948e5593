//! Autosave and crash recovery. While a plan has unsaved changes, [`Autosave`] writes it
//! to a recovery file every few minutes and on quit (atomically, like every file HVCMM
//! writes); a save of the project or a clean exit removes the recovery file. On start,
//! [`find_recovery`] returns a recovery file newer than the project, for the UI to offer.
//!
//! Where the recovery file lives: next to the project, `.<project file name>.recovery`
//! ([`recovery_path`]); for a plan not yet saved anywhere, `untitled.recovery` in the
//! per-user state folder ([`untitled_recovery_path`]).
//!
//! The owner calls [`Autosave::changed`] when the plan changes and [`Autosave::poll`] now
//! and then (say once a second) from the UI thread; the file work happens in `poll`.

use super::{load_plan, plan_to_string, save_plan, write_atomic, ProjectError};
use crate::plan::Plan;
use std::fs;
use std::io;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime};

/// The default autosave interval: two minutes.
pub const DEFAULT_INTERVAL: Duration = Duration::from_secs(120);

/// The recovery file of the project at `project`: `.<name>.recovery` in its folder.
pub fn recovery_path(project: &Path) -> PathBuf {
    let name = project
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "project".into());
    let dir = match project.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    dir.join(format!(".{name}.recovery"))
}

/// The per-user state folder: `$XDG_STATE_HOME/hvcmm`, else `$HOME/.local/state/hvcmm`
/// (Unix), `%LOCALAPPDATA%\hvcmm` (Windows); `None` when none of these is set.
pub fn state_dir() -> Option<PathBuf> {
    let env = |k: &str| {
        std::env::var_os(k)
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
    };
    if let Some(d) = env("XDG_STATE_HOME") {
        return Some(d.join("hvcmm"));
    }
    if cfg!(windows) {
        return env("LOCALAPPDATA").map(|d| d.join("hvcmm"));
    }
    env("HOME").map(|h| h.join(".local/state/hvcmm"))
}

/// The recovery file of a plan that has no project file yet.
pub fn untitled_recovery_path() -> Option<PathBuf> {
    state_dir().map(|d| d.join("untitled.recovery"))
}

/// A recovered plan, newer than its project file.
#[derive(Clone, Debug, PartialEq)]
pub struct Recovered {
    pub plan: Plan,
    /// The recovery file it was read from (pass it to [`discard_recovery`] once the
    /// operator has decided).
    pub path: PathBuf,
    /// When the recovery file was written.
    pub written: SystemTime,
}

/// Looks for a recovery file for `project` (`None`: the untitled plan, whose recovery file
/// is `recovery`). Returns the recovered plan when the recovery file is newer than the
/// project (or the project does not exist) and differs from it. A recovery file older than
/// the project, or equal to it, is stale and is removed. An unreadable recovery file is an
/// error naming it (it is left in place).
pub fn find_recovery(
    project: Option<&Path>,
    recovery: &Path,
) -> Result<Option<Recovered>, ProjectError> {
    let written = match fs::metadata(recovery).and_then(|m| m.modified()) {
        Ok(t) => t,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(None),
        Err(err) => {
            return Err(ProjectError::Io {
                path: recovery.to_path_buf(),
                err,
            })
        }
    };
    let plan = load_plan(recovery)?;
    if let Some(project) = project {
        if let Ok(saved) = fs::metadata(project).and_then(|m| m.modified()) {
            let same = load_plan(project).is_ok_and(|p| p == plan);
            if saved >= written || same {
                discard_recovery(recovery)?;
                return Ok(None);
            }
        }
    }
    Ok(Some(Recovered {
        plan,
        path: recovery.to_path_buf(),
        written,
    }))
}

/// Removes a recovery file; a missing one is not an error.
pub fn discard_recovery(recovery: &Path) -> Result<(), ProjectError> {
    match fs::remove_file(recovery) {
        Err(e) if e.kind() != io::ErrorKind::NotFound => Err(ProjectError::Io {
            path: recovery.to_path_buf(),
            err: e,
        }),
        _ => Ok(()),
    }
}

/// Autosave state of one open plan.
#[derive(Debug)]
pub struct Autosave {
    project: Option<PathBuf>,
    recovery: PathBuf,
    interval: Duration,
    /// When the plan first changed after the last save or autosave.
    dirty_since: Option<Instant>,
    /// Changes since the last save of the project (held by the recovery file or not).
    unsaved: bool,
}

impl Autosave {
    /// Autosave for the project file `project`, every `interval`.
    pub fn for_project(project: &Path, interval: Duration) -> Autosave {
        Autosave {
            project: Some(project.to_path_buf()),
            recovery: recovery_path(project),
            interval,
            dirty_since: None,
            unsaved: false,
        }
    }

    /// Autosave for a plan with no project file yet, to `recovery`
    /// (normally [`untitled_recovery_path`]).
    pub fn untitled(recovery: PathBuf, interval: Duration) -> Autosave {
        Autosave {
            project: None,
            recovery,
            interval,
            dirty_since: None,
            unsaved: false,
        }
    }

    /// The project file, if the plan has one.
    pub fn project(&self) -> Option<&Path> {
        self.project.as_deref()
    }

    /// The recovery file this autosave writes.
    pub fn recovery(&self) -> &Path {
        &self.recovery
    }

    /// True while the project file does not hold the plan's latest changes.
    pub fn has_unsaved_changes(&self) -> bool {
        self.unsaved
    }

    /// True while there are changes that not even the recovery file holds.
    pub fn needs_autosave(&self) -> bool {
        self.dirty_since.is_some()
    }

    /// The plan changed at `now`.
    pub fn changed(&mut self, now: Instant) {
        self.dirty_since.get_or_insert(now);
        self.unsaved = true;
    }

    /// Writes the recovery file if the plan has changed and `interval` has passed since
    /// the first unsaved change; returns whether it wrote.
    pub fn poll(&mut self, now: Instant, plan: &Plan) -> Result<bool, ProjectError> {
        match self.dirty_since {
            Some(t) if now.saturating_duration_since(t) >= self.interval => {
                self.write_recovery(plan)?;
                Ok(true)
            }
            _ => Ok(false),
        }
    }

    /// Saves the plan to the project file (which becomes `path`: "save as") and removes
    /// the recovery file, which the save makes stale.
    pub fn save(&mut self, path: &Path, plan: &Plan) -> Result<(), ProjectError> {
        save_plan(path, plan)?;
        let old_recovery = std::mem::replace(&mut self.recovery, recovery_path(path));
        self.project = Some(path.to_path_buf());
        self.dirty_since = None;
        self.unsaved = false;
        discard_recovery(&old_recovery)?;
        discard_recovery(&self.recovery)
    }

    /// On quit: unsaved changes go to the recovery file (so they are offered on the next
    /// start); with none, the recovery file is removed (a clean exit).
    pub fn quit(&mut self, plan: &Plan) -> Result<(), ProjectError> {
        if self.dirty_since.is_some() {
            self.write_recovery(plan)
        } else if self.unsaved {
            Ok(()) // the recovery file already holds the latest changes
        } else {
            discard_recovery(&self.recovery)
        }
    }

    /// The operator threw the changes away (or quit without keeping them): no recovery.
    pub fn discard(&mut self) -> Result<(), ProjectError> {
        self.dirty_since = None;
        self.unsaved = false;
        discard_recovery(&self.recovery)
    }

    fn write_recovery(&mut self, plan: &Plan) -> Result<(), ProjectError> {
        let text = plan_to_string(plan).map_err(|e| ProjectError::Serialize {
            path: self.recovery.clone(),
            message: e.to_string(),
        })?;
        if let Some(dir) = self.recovery.parent() {
            if !dir.as_os_str().is_empty() {
                fs::create_dir_all(dir).map_err(|err| ProjectError::Io {
                    path: dir.to_path_buf(),
                    err,
                })?;
            }
        }
        write_atomic(&self.recovery, text.as_bytes()).map_err(|err| ProjectError::Io {
            path: self.recovery.clone(),
            err,
        })?;
        self.dirty_since = None;
        Ok(())
    }
}
