//! Which probe-assembly component, other than the tip, touches the part or the machine
//! table at a given tip position (the trigger of eq 1). Allocation-free.

use super::scene::HapticScene;
use crate::machine::{Component, ComponentShape, PosedComponent};
use crate::math::Point;

/// What a component touched.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Obstacle {
    Part,
    Table,
}

impl Obstacle {
    pub fn name(self) -> &'static str {
        match self {
            Obstacle::Part => "part",
            Obstacle::Table => "machine table",
        }
    }
}

/// An invalid collision: `component` touches `obstacle`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InvalidContact {
    pub component: Component,
    pub obstacle: Obstacle,
}

/// The first component (from the stylus upwards) other than the tip that touches the part
/// or the table when the tip centre is at `tip` (machine frame).
pub fn invalid_contact(scene: &HapticScene, tip: &Point) -> Option<InvalidContact> {
    let posed = scene.assembly.posed_at(tip);
    for c in posed.components() {
        if c.component == Component::Tip {
            continue;
        }
        if c.lowest_z() < scene.table_top_z {
            return Some(InvalidContact {
                component: c.component,
                obstacle: Obstacle::Table,
            });
        }
        if touches_part(scene, c) {
            return Some(InvalidContact {
                component: c.component,
                obstacle: Obstacle::Part,
            });
        }
    }
    None
}

fn touches_part(scene: &HapticScene, c: &PosedComponent) -> bool {
    let to_part = scene.part_pose_inv * c.pose;
    let part = &scene.part;
    match c.shape {
        ComponentShape::Ball(b) => {
            let center = Point::from(to_part.translation.vector);
            part.intersects_ball(&center, b.radius).is_some()
        }
        ComponentShape::Capsule(cap) => {
            let a = to_part * cap.segment.a;
            let b = to_part * cap.segment.b;
            part.intersects_capsule(&a, &b, cap.radius).is_some()
        }
        ComponentShape::Cuboid(cub) => part
            .intersects_cuboid(&to_part, &cub.half_extents)
            .is_some(),
    }
}
