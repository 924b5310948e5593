//! What is drawn around the part in one frame: the machine, the probe, the plan's markers,
//! approach lines and guiding path coloured by status, the collision point, the ghost HIP
//! and the force arrow. [`Overlay::build`] turns it into triangles and line segments.

use super::tessellate::{Lines, Solids};
use crate::machine::{Component, MachineFrame, PosedAssembly};
use crate::math::{Isometry, Point, Vector};
use crate::plan::Plan;

/// Colours (linear RGBA), shared with the tests that look for them on screen.
pub mod palette {
    pub const BACKGROUND: [f32; 4] = [0.018, 0.022, 0.03, 1.0];
    pub const PART: [f32; 4] = [0.55, 0.60, 0.68, 1.0];
    pub const TABLE: [f32; 4] = [0.09, 0.09, 0.10, 1.0];
    pub const BRIDGE: [f32; 4] = [0.35, 0.36, 0.38, 1.0];
    pub const PROBE: [f32; 4] = [0.20, 0.28, 0.60, 1.0];
    pub const TIP: [f32; 4] = [0.80, 0.10, 0.45, 1.0];
    pub const INVALID: [f32; 4] = [1.0, 0.0, 0.0, 1.0];
    pub const MP: [f32; 4] = [1.0, 0.35, 0.0, 1.0];
    pub const OP: [f32; 4] = [0.0, 0.55, 1.0, 1.0];
    pub const UNCHECKED: [f32; 4] = [1.0, 0.80, 0.0, 1.0];
    pub const CLEAR: [f32; 4] = [0.0, 0.9, 0.1, 1.0];
    pub const COLLIDING: [f32; 4] = [1.0, 0.0, 0.0, 1.0];
    pub const COLLISION_POINT: [f32; 4] = [1.0, 0.0, 1.0, 1.0];
    pub const GHOST: [f32; 4] = [0.9, 0.9, 1.0, 0.35];
    pub const FORCE: [f32; 4] = [1.0, 0.55, 0.0, 1.0];
}

/// A segment's check status, as drawn. (The plan's own status type maps onto this.)
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SegmentStatus {
    #[default]
    Unchecked,
    Clear,
    Colliding,
}

impl SegmentStatus {
    /// The line colour.
    pub fn color(&self) -> [f32; 4] {
        match self {
            SegmentStatus::Unchecked => palette::UNCHECKED,
            SegmentStatus::Clear => palette::CLEAR,
            SegmentStatus::Colliding => palette::COLLIDING,
        }
    }
}

/// A drawn polyline, part frame.
#[derive(Clone, Debug, PartialEq)]
pub struct PathLine {
    pub points: Vec<Point>,
    pub status: SegmentStatus,
}

/// Everything drawn besides the part itself.
#[derive(Clone, Debug, Default)]
pub struct Overlay {
    /// Part → machine.
    pub part_pose: Isometry,
    /// The table and the bridge (at the probe's y, or the table centre without a probe).
    pub machine: Option<MachineFrame>,
    /// The probe assembly, machine frame.
    pub probe: Option<PosedAssembly>,
    /// The component in invalid collision, drawn red.
    pub invalid: Option<Component>,
    /// Measuring points and offset points, part frame.
    pub mps: Vec<Point>,
    pub ops: Vec<Point>,
    /// OP → MP approach lines and the guiding path, part frame.
    pub approaches: Vec<PathLine>,
    pub path: Vec<PathLine>,
    /// First contact found by a path check, part frame.
    pub collision: Option<Point>,
    /// The haptic interface point when it is inside the part, machine frame.
    pub ghost_hip: Option<Point>,
    /// Force arrow: where it starts (machine frame) and the force (N).
    pub force: Option<(Point, Vector)>,
    /// Marker ball radius, mm.
    pub marker_radius: f64,
    /// Path line width, pixels.
    pub line_width: f32,
}

impl Overlay {
    /// An overlay with markers sized for a part whose bounding box has diagonal `size` mm.
    pub fn new(part_pose: Isometry, size: f64) -> Overlay {
        Overlay {
            part_pose,
            marker_radius: (size * 0.008).clamp(0.3, 10.0),
            line_width: 3.0,
            ..Overlay::default()
        }
    }

    /// Sets markers and lines from a plan: `approach[k]` is MP k's approach status and
    /// `legs[k]` the status of the path from OP k to OP k+1 (missing entries: unchecked).
    pub fn set_plan(&mut self, plan: &Plan, approach: &[SegmentStatus], legs: &[SegmentStatus]) {
        self.mps = plan.points.iter().map(|m| m.point).collect();
        self.ops = plan.points.iter().map(|m| m.offset_point).collect();
        let at = |s: &[SegmentStatus], k: usize| s.get(k).copied().unwrap_or_default();
        self.approaches = plan
            .points
            .iter()
            .enumerate()
            .map(|(k, m)| PathLine {
                points: vec![m.offset_point, m.point],
                status: at(approach, k),
            })
            .collect();
        self.path = plan
            .points
            .windows(2)
            .enumerate()
            .map(|(k, w)| PathLine {
                points: vec![w[0].offset_point, w[1].offset_point],
                status: at(legs, k),
            })
            .collect();
    }

    /// Appends this overlay's triangles to `solids`, its see-through triangles to `xray`
    /// (drawn over everything) and its lines to `lines`; all in the machine frame.
    pub fn build(&self, solids: &mut Solids, xray: &mut Solids, lines: &mut Lines) {
        let to_machine = |p: &Point| self.part_pose * p;
        if let Some(m) = &self.machine {
            let (pose, table) = m.table();
            solids.parry_cuboid(&pose, &table, palette::TABLE);
            let at = self
                .probe
                .as_ref()
                .map(|p| p.pivot())
                .unwrap_or_else(|| Point::new(0.0, m.table_size()[1] * 0.25, 0.0));
            for part in m.bridge_components(&at) {
                solids.parry_cuboid(&part.pose, &part.shape, palette::BRIDGE);
            }
        }
        if let Some(p) = &self.probe {
            for c in p.components() {
                let color = if Some(c.component) == self.invalid {
                    palette::INVALID
                } else if c.component == Component::Tip {
                    palette::TIP
                } else {
                    palette::PROBE
                };
                solids.component(c, color);
            }
        }
        let r = self.marker_radius;
        for p in &self.mps {
            solids.ball(&to_machine(p), r, palette::MP);
        }
        for p in &self.ops {
            solids.ball(&to_machine(p), r * 0.8, palette::OP);
        }
        for l in self.approaches.iter().chain(&self.path) {
            let pts: Vec<Point> = l.points.iter().map(to_machine).collect();
            lines.polyline(&pts, self.line_width, l.status.color());
        }
        if let Some(c) = &self.collision {
            solids.ball(&to_machine(c), r * 1.4, palette::COLLISION_POINT);
        }
        if let Some(h) = &self.ghost_hip {
            let radius = self.probe.as_ref().map_or(r, |_| r.max(1.0));
            xray.ball(h, radius, palette::GHOST);
        }
        if let Some((at, f)) = &self.force {
            // 10 mm per newton, at least visible.
            let to = at + f * 10.0;
            solids.arrow(at, &to, r * 0.3, palette::FORCE);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::tests::sample_plan;

    #[test]
    fn plan_markers_and_lines_follow_the_plan_and_its_statuses() {
        let mut plan = sample_plan(5.0);
        plan.points.clear();
        for k in 0..3 {
            let at = Point::new(10.0 * k as f64, 0.0, 5.0);
            plan.add_measuring_point(at, Vector::new(0.0, 0.1, 1.0))
                .unwrap();
        }
        let n = plan.points.len();
        let mut o = Overlay::new(Isometry::translation(0.0, 0.0, 10.0), 100.0);
        o.set_plan(&plan, &[SegmentStatus::Clear], &[SegmentStatus::Colliding]);
        assert_eq!(o.approaches.len(), n);
        assert_eq!(o.path.len(), n - 1);
        assert_eq!(o.approaches[0].status, SegmentStatus::Clear);
        assert_eq!(o.approaches[1].status, SegmentStatus::Unchecked);
        assert_eq!(o.path[0].status, SegmentStatus::Colliding);
        assert_eq!(o.path[0].points[1], plan.points[1].offset_point);
        let (mut s, mut x, mut l) = (Solids::default(), Solids::default(), Lines::default());
        o.build(&mut s, &mut x, &mut l);
        assert_eq!(l.vertices.len(), 6 * (n + n - 1));
        // Lines are posed into the machine frame.
        let z = l.vertices[0].a[2] as f64;
        assert!((z - (plan.points[0].offset_point.z + 10.0)).abs() < 1e-4);
        let mp = s.vertices.iter().filter(|v| v.color == palette::MP).count();
        assert!(mp > 0 && x.vertices.is_empty());
    }
}
