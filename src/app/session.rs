//! The editing session behind the window and `hvcmm render`: the plan, the haptic scene
//! built for it (through the replay harness's [`prepare`], so a plan, a script and the
//! window build scenes the same way), the machine, and each segment's check status.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use crate::geometry::pose::PartPose;
use crate::geometry::Units;
use crate::haptics::HapticScene;
use crate::machine::{AssemblyTemplate, Catalog, HeadAngles, MachineFrame, ProbeAssemblySpec};
use crate::math::Point;
use crate::path::check::{check_segment, SegmentKind};
use crate::plan::Plan;
use crate::render::{Overlay, SegmentStatus};
use crate::replay::runner::prepare;
use crate::replay::script::{Script, DEFAULT_OFFSET};

/// The bundled sample part.
pub fn sample_part_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/sample_step_block.stl")
}

/// A plan being edited and the scene it is felt and checked in.
pub struct Session {
    pub plan: Plan,
    /// Where the plan was opened from or last saved to.
    pub plan_path: Option<PathBuf>,
    pub scene: HapticScene,
    pub machine: MachineFrame,
    pub spec: ProbeAssemblySpec,
    /// Loader warnings of the part.
    pub warnings: Vec<String>,
    /// Check status of MP k's approach line OP → touch.
    pub approach_status: Vec<SegmentStatus>,
    /// Check status of the guiding segment OP k → OP k+1.
    pub leg_status: Vec<SegmentStatus>,
    /// First contact of the first colliding segment, part frame.
    pub collision: Option<Point>,
}

/// The script the harness would need to build this scene (no steps).
fn scene_script(part: &str, units: Units, pose: PartPose, plan: Option<&Plan>) -> Script {
    Script {
        part: part.to_string(),
        units,
        start: Point::origin(),
        steps: Vec::new(),
        probe: plan.map(|p| p.probe.probe.clone()),
        stylus: plan.map(|p| p.probe.stylus.clone()),
        extension: plan.and_then(|p| p.probe.extension.clone()),
        head: plan.map(|p| p.probe.head).unwrap_or_default(),
        offset: plan.map(|p| p.approach).unwrap_or(DEFAULT_OFFSET),
        pose,
    }
}

impl Session {
    fn from_script(script: &Script, anchor: &Path, plan: Option<Plan>) -> Result<Session> {
        let built = prepare(script, anchor)?;
        let catalog = Catalog::bundled();
        let spec = catalog.assembly(
            &built.plan.probe.probe,
            &built.plan.probe.stylus,
            built.plan.probe.extension.as_deref(),
        )?;
        let machine = catalog.machine(None)?;
        let mut s = Session {
            plan: plan.unwrap_or(built.plan),
            plan_path: None,
            scene: built.scene,
            machine,
            spec,
            warnings: built.loaded_warnings,
            approach_status: Vec::new(),
            leg_status: Vec::new(),
            collision: None,
        };
        s.reset_status();
        Ok(s)
    }

    /// A new, empty plan on a part file.
    pub fn open_part(path: &Path, units: Units) -> Result<Session> {
        let script = scene_script(
            &path.display().to_string(),
            units,
            PartPose::default(),
            None,
        );
        Session::from_script(&script, path, None)
    }

    /// A saved plan and its part (`plan.part.path`, relative to the plan's folder).
    pub fn open_plan(path: &Path) -> Result<Session> {
        let plan = crate::project::load_plan(path)?;
        let script = scene_script(
            &plan.part.path,
            plan.part.units,
            plan.part.pose,
            Some(&plan),
        );
        let mut s = Session::from_script(&script, path, Some(plan))
            .with_context(|| format!("{}: cannot build the plan's scene", path.display()))?;
        s.plan_path = Some(path.to_path_buf());
        Ok(s)
    }

    /// A plan (`.ron`) or a part (anything else).
    pub fn open(path: &Path) -> Result<Session> {
        let is_plan = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("ron"));
        if is_plan {
            Session::open_plan(path)
        } else {
            Session::open_part(path, Units::Mm)
        }
    }

    /// Saves the plan as RON (atomically) and remembers the path.
    pub fn save(&mut self, path: &Path) -> Result<()> {
        crate::project::save_plan(path, &self.plan)?;
        self.plan_path = Some(path.to_path_buf());
        Ok(())
    }

    /// Writes the plan as a DMIS program (atomically).
    pub fn export_dmis(&self, path: &Path) -> Result<()> {
        let text = crate::dmis::write_program(&self.plan);
        crate::project::write_atomic(path, text.as_bytes())
            .with_context(|| format!("{}: cannot write", path.display()))
    }

    /// Marks every segment unchecked (after any edit of the points or the probe).
    pub fn reset_status(&mut self) {
        let n = self.plan.points.len();
        self.approach_status = vec![SegmentStatus::Unchecked; n];
        self.leg_status = vec![SegmentStatus::Unchecked; n.saturating_sub(1)];
        self.collision = None;
    }

    /// Re-poses the part on the table (keeps the mesh; no reload).
    pub fn set_pose(&mut self, pose: PartPose) {
        let iso = pose.resting_isometry(
            self.scene.part.mesh(),
            self.machine.table_top_z(),
            self.machine.table_center(),
        );
        self.plan.part.pose = pose;
        self.scene.part_pose = iso;
        self.scene.part_pose_inv = iso.inverse();
        self.reset_status();
    }

    /// Changes the probe (catalog names) and head angles; rebuilds the assembly only.
    pub fn set_probe(
        &mut self,
        probe: &str,
        stylus: &str,
        extension: Option<&str>,
        head: HeadAngles,
    ) -> Result<()> {
        head.validate().map_err(anyhow::Error::msg)?;
        let spec = Catalog::bundled().assembly(probe, stylus, extension)?;
        let assembly = AssemblyTemplate::new(&spec, head, &self.machine);
        let mut scene = HapticScene::new(
            self.scene.part.clone(),
            self.scene.part_pose,
            self.machine.table_top_z(),
            assembly,
        );
        scene.magnetic_points = std::mem::take(&mut self.scene.magnetic_points);
        scene.magnetic_lines = std::mem::take(&mut self.scene.magnetic_lines);
        self.scene = scene;
        let p = &mut self.plan.probe;
        p.probe = spec.probe.name.clone();
        p.stylus = spec.stylus.name.clone();
        p.extension = spec.extension.as_ref().map(|e| e.name.clone());
        p.head = head;
        p.tip_diameter = spec.stylus.tip_diameter;
        p.stylus_length = spec.stylus.length;
        self.spec = spec;
        self.reset_status();
        Ok(())
    }

    /// Checks every approach line and guiding segment with the whole assembly (swept),
    /// sets their statuses and the first collision point.
    pub fn check_path(&mut self) {
        let (approach, legs, collision) = check_plan(&self.scene, &self.plan);
        self.approach_status = approach;
        self.leg_status = legs;
        self.collision = collision;
    }

    /// The overlay for this session with the probe's tip at `tip` (machine frame).
    pub fn overlay(&self, tip: Option<Point>) -> Overlay {
        let bb = self.scene.part.aabb();
        let mut o = Overlay::new(self.scene.part_pose, bb.extents().norm());
        o.machine = Some(self.machine.clone());
        o.probe = tip.map(|t| self.scene.assembly.posed_at(&t));
        o.set_plan(&self.plan, &self.approach_status, &self.leg_status);
        o.collision = self.collision;
        o
    }

    /// A resting tip position for pictures: above the first OP, else above the part.
    pub fn default_tip(&self) -> Point {
        let lift = self.scene.assembly.tip_radius() * 2.0 + 20.0;
        match self.plan.points.first() {
            Some(m) => self.scene.part_pose * m.offset_point + crate::math::Vector::z() * lift,
            None => {
                let bb = crate::render::shot::machine_aabb(&self.scene);
                Point::new(bb.center().x, bb.center().y, bb.max.z + lift)
            }
        }
    }
}

/// Statuses of a plan's approach lines and guiding segments, and the first collision.
pub fn check_plan(
    scene: &HapticScene,
    plan: &Plan,
) -> (Vec<SegmentStatus>, Vec<SegmentStatus>, Option<Point>) {
    let r = scene.assembly.tip_radius();
    let mut first = None;
    let mut status = |from: &Point, to: &Point, kind| match check_segment(scene, from, to, kind) {
        Some(c) => {
            first.get_or_insert(c.tip_center);
            SegmentStatus::Colliding
        }
        None => SegmentStatus::Clear,
    };
    let mut approach = Vec::with_capacity(plan.points.len());
    let mut legs = Vec::with_capacity(plan.points.len());
    for (k, m) in plan.points.iter().enumerate() {
        let touch = m.point + m.normal * r;
        approach.push(status(&m.offset_point, &touch, SegmentKind::Approach));
        if let Some(next) = plan.points.get(k + 1) {
            legs.push(status(
                &m.offset_point,
                &next.offset_point,
                SegmentKind::Travel,
            ));
        }
    }
    (approach, legs, first)
}
