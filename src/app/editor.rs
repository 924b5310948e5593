//! The window's state outside the toolkits: the session, the camera, the mouse stylus'
//! last touch, messages, and the long jobs (opening a part, checking the path) that run on
//! worker threads and report back over a channel, so the UI thread never waits for them.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{channel, Receiver, Sender};

use super::session::{check_plan, Session};
use super::stylus::{cast_tip, click_capture};
use crate::geometry::Units;
use crate::math::{Point, Vector};
use crate::plan::capture::{plan_magnets, ClickOutcome};
use crate::render::part_mesh::PartMeshData;
use crate::render::shot::machine_aabb;
use crate::render::{Camera, SegmentStatus, Shading, ViewPreset};

/// A finished background job.
enum Done {
    Opened(PathBuf, Result<Box<(Session, PartMeshData)>, String>),
    Checked {
        generation: u64,
        result: (Vec<SegmentStatus>, Vec<SegmentStatus>, Option<Point>),
    },
}

/// Everything the panels and the viewport edit.
pub struct Editor {
    pub session: Option<Session>,
    pub camera: Camera,
    pub shading: Shading,
    /// Where the tip would touch under the mouse (machine frame).
    pub hover_tip: Option<Point>,
    /// Where the tip rests when the mouse is off the part (machine frame).
    pub rest_tip: Option<Point>,
    /// The servo's contact state at the last click ("tip", "invalid", "none").
    pub contact: &'static str,
    /// The last message for the status bar.
    pub message: String,
    /// What is running in the background, if anything.
    pub busy: Option<String>,
    /// Part data waiting to be uploaded by the renderer (set when a part opens).
    pub pending_part: Option<PartMeshData>,
    /// Fit the camera to the part at the next frame.
    pub fit_pending: bool,
    /// Units used to open part files.
    pub units: Units,
    /// Text fields of the file panel.
    pub open_field: String,
    pub save_field: String,
    pub dmis_field: String,
    /// Bumped at every plan edit; stale check results are dropped.
    generation: u64,
    tx: Sender<Done>,
    rx: Receiver<Done>,
}

impl Editor {
    /// An editor with nothing open.
    pub fn new() -> Editor {
        let (tx, rx) = channel();
        Editor {
            session: None,
            camera: Camera::default(),
            shading: Shading::Flat,
            hover_tip: None,
            rest_tip: None,
            contact: "none",
            message: String::new(),
            busy: None,
            pending_part: None,
            fit_pending: false,
            units: Units::Mm,
            open_field: String::new(),
            save_field: "plan.ron".into(),
            dmis_field: "program.dmi".into(),
            generation: 0,
            tx,
            rx,
        }
    }

    /// Opens a part or plan on a worker thread (mesh loading, BVH and GPU data).
    pub fn open_in_background(&mut self, path: &Path) {
        let path = path.to_path_buf();
        let units = self.units;
        let tx = self.tx.clone();
        self.busy = Some(format!("opening {}", path.display()));
        std::thread::spawn(move || {
            let opened = if path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("ron"))
            {
                Session::open_plan(&path)
            } else {
                Session::open_part(&path, units)
            };
            let result = opened
                .map(|s| {
                    let data = PartMeshData::from_mesh(s.scene.part.mesh());
                    Box::new((s, data))
                })
                .map_err(|e| format!("{e:#}"));
            let _ = tx.send(Done::Opened(path, result));
        });
    }

    /// Opens synchronously (for tests and the first frame's fallback).
    pub fn open_now(&mut self, path: &Path) -> anyhow::Result<()> {
        let s = Session::open(path)?;
        let data = PartMeshData::from_mesh(s.scene.part.mesh());
        self.install(path, s, data);
        Ok(())
    }

    fn install(&mut self, path: &Path, s: Session, data: PartMeshData) {
        self.message = format!(
            "opened {} ({} triangles{})",
            path.display(),
            s.scene.part.triangle_count(),
            if s.warnings.is_empty() {
                String::new()
            } else {
                format!(", {} warnings", s.warnings.len())
            }
        );
        let bb = machine_aabb(&s.scene);
        self.rest_tip = Some(Point::new(
            bb.center().x,
            bb.center().y,
            bb.max.z + s.scene.assembly.tip_radius() + 30.0,
        ));
        if let Some(p) = &s.plan_path {
            self.save_field = p.display().to_string();
        }
        self.session = Some(s);
        self.pending_part = Some(data);
        self.fit_pending = true;
        self.generation += 1;
    }

    /// Runs the swept path check on a worker thread.
    pub fn check_in_background(&mut self) {
        let Some(s) = &self.session else { return };
        let scene = s.scene.clone();
        let plan = s.plan.clone();
        let generation = self.generation;
        let tx = self.tx.clone();
        self.busy = Some(format!("checking {} points", plan.points.len()));
        std::thread::spawn(move || {
            let result = check_plan(&scene, &plan);
            let _ = tx.send(Done::Checked { generation, result });
        });
    }

    /// Applies finished jobs; call once a frame.
    pub fn poll_jobs(&mut self) {
        while let Ok(done) = self.rx.try_recv() {
            self.busy = None;
            match done {
                Done::Opened(path, Ok(opened)) => {
                    let (s, data) = *opened;
                    self.install(&path, s, data)
                }
                Done::Opened(path, Err(e)) => {
                    self.message = format!("cannot open {}: {e}", path.display())
                }
                Done::Checked { generation, result } if generation == self.generation => {
                    if let Some(s) = &mut self.session {
                        let colliding = result
                            .0
                            .iter()
                            .chain(&result.1)
                            .filter(|x| **x == SegmentStatus::Colliding)
                            .count();
                        (s.approach_status, s.leg_status, s.collision) = result;
                        self.message = format!("path checked: {colliding} colliding segments");
                    }
                }
                Done::Checked { .. } => self.message = "the plan changed during the check".into(),
            }
        }
    }

    /// Call after any edit of the plan's points: statuses reset, magnets refreshed.
    pub fn plan_edited(&mut self) {
        self.generation += 1;
        if let Some(s) = &mut self.session {
            s.reset_status();
            let (points, lines) = plan_magnets(&s.plan, s.scene.assembly.tip_radius());
            s.scene.set_magnets_part_frame(&points, &lines);
        }
    }

    /// Fits the camera to the part for a `width × height` view.
    pub fn fit(&mut self, width: u32, height: u32) {
        if let Some(s) = &self.session {
            self.camera
                .fit(&machine_aabb(&s.scene), width as f64 / height.max(1) as f64);
        }
    }

    /// A view preset, refitted.
    pub fn view(&mut self, preset: ViewPreset, width: u32, height: u32) {
        self.camera.set_preset(preset);
        self.fit(width, height);
    }

    /// The mouse moved over the viewport at pixel (x, y): where would the tip touch?
    pub fn hover(&mut self, x: f64, y: f64, width: u32, height: u32) {
        self.hover_tip = self.session.as_ref().and_then(|s| {
            let (o, d) = self.camera.ray(x, y, width, height);
            cast_tip(&s.scene, &o, &d, 1.0e6).map(|(p, _)| p)
        });
    }

    /// A click in the viewport at pixel (x, y): the mouse stylus touches and captures.
    pub fn click(&mut self, x: f64, y: f64, width: u32, height: u32) {
        let Some(s) = &mut self.session else { return };
        let (o, d): (Point, Vector) = self.camera.ray(x, y, width, height);
        match click_capture(&mut s.scene, &mut s.plan, &o, &d) {
            None => {
                self.contact = "none";
                self.message = "the click missed the part".into();
            }
            Some((outcome, touch)) => {
                self.contact = touch.contact.label();
                self.message = match outcome {
                    ClickOutcome::Captured(seq) => format!("captured {}", crate::plan::label(seq)),
                    ClickOutcome::Refused(why) => format!("click refused: {why}"),
                };
                if let ClickOutcome::Captured(_) = outcome {
                    self.plan_edited();
                }
            }
        }
    }

    /// The tip position drawn this frame.
    pub fn tip(&self) -> Option<Point> {
        self.hover_tip.or(self.rest_tip)
    }
}

impl Default for Editor {
    fn default() -> Editor {
        Editor::new()
    }
}
