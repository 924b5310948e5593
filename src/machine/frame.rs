//! The machine frame: table, moving bridge and ram sizes of a bridge CMM.
//!
//! The machine frame's origin is the centre of the table top: the table top is the plane
//! z = 0 and the granite table is the box below it. The bridge moves along Y; its beam
//! spans X between two legs standing on the table top; the carriage runs along the beam
//! and the ram (see [`crate::machine::assembly`]) moves vertically in it.

use super::catalog::{BridgeSpec, MachineSpec};
use crate::math::{Isometry, Point, Vector};
use parry3d_f64::shape::Cuboid;

/// One box of the machine structure, posed in the machine frame (for rendering).
#[derive(Clone, Copy, Debug)]
pub struct FramePart {
    /// "left leg", "right leg" or "beam".
    pub name: &'static str,
    pub pose: Isometry,
    pub shape: Cuboid,
}

/// A CMM's fixed geometry, built from a [`MachineSpec`].
#[derive(Clone, Debug, PartialEq)]
pub struct MachineFrame {
    name: String,
    table_size: [f64; 3],
    travel: [f64; 3],
    ram_section: [f64; 2],
    ram_length: f64,
    bridge: BridgeSpec,
}

impl MachineFrame {
    /// The frame of a (validated) machine spec.
    pub fn new(spec: &MachineSpec) -> MachineFrame {
        MachineFrame {
            name: spec.name.clone(),
            table_size: spec.table_size,
            travel: spec.travel,
            ram_section: spec.ram_section,
            ram_length: spec.ram_length,
            bridge: spec.bridge.clone(),
        }
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    /// Height of the table top: 0, the machine frame origin is the table-top centre.
    pub fn table_top_z(&self) -> f64 {
        0.0
    }

    /// (x, y) of the table-top centre: the origin.
    pub fn table_center(&self) -> [f64; 2] {
        [0.0, 0.0]
    }

    /// Table (x, y, thickness), mm.
    pub fn table_size(&self) -> [f64; 3] {
        self.table_size
    }

    /// The granite table as a box whose top face is z = 0.
    pub fn table(&self) -> (Isometry, Cuboid) {
        let [x, y, t] = self.table_size;
        let c = self.table_center();
        (
            Isometry::translation(c[0], c[1], self.table_top_z() - t / 2.0),
            Cuboid::new(Vector::new(x / 2.0, y / 2.0, t / 2.0)),
        )
    }

    /// Axis travel (x, y, z), mm.
    pub fn travel(&self) -> [f64; 3] {
        self.travel
    }

    /// Nominal working volume for the tip centre: x and y centred on the table, z from
    /// the table top up by the Z travel. Returns (min, max) corners.
    pub fn travel_bounds(&self) -> (Point, Point) {
        let [tx, ty, tz] = self.travel;
        let c = self.table_center();
        let z0 = self.table_top_z();
        (
            Point::new(c[0] - tx / 2.0, c[1] - ty / 2.0, z0),
            Point::new(c[0] + tx / 2.0, c[1] + ty / 2.0, z0 + tz),
        )
    }

    /// Ram cross-section (x, y), mm.
    pub fn ram_section(&self) -> [f64; 2] {
        self.ram_section
    }

    /// Ram length, mm.
    pub fn ram_length(&self) -> f64 {
        self.ram_length
    }

    /// The moving bridge posed for rendering: two legs on the table top at
    /// x = ±span/2 and the beam across them, all at the y of `at`, with the beam's
    /// front face just behind (+Y) the ram. Pass the ram axis point (the head pivot,
    /// [`crate::machine::assembly::PosedAssembly::pivot`]) for an exact fit, or the tip
    /// centre where an approximate fit is fine.
    pub fn bridge_components(&self, at: &Point) -> [FramePart; 3] {
        let b = &self.bridge;
        let [beam_depth, beam_height] = b.beam_section;
        let [leg_x, leg_y] = b.leg_section;
        let y = at.y + self.ram_section[1] / 2.0 + beam_depth / 2.0;
        let z0 = self.table_top_z();
        let leg_height = b.beam_bottom_z;
        let leg_half = Cuboid::new(Vector::new(leg_x / 2.0, leg_y / 2.0, leg_height / 2.0));
        let cx = self.table_center()[0];
        let leg = |name, x: f64| FramePart {
            name,
            pose: Isometry::translation(x, y, z0 + leg_height / 2.0),
            shape: leg_half,
        };
        let beam_len = b.span_x + leg_x;
        [
            leg("left leg", cx - b.span_x / 2.0),
            leg("right leg", cx + b.span_x / 2.0),
            FramePart {
                name: "beam",
                pose: Isometry::translation(cx, y, z0 + b.beam_bottom_z + beam_height / 2.0),
                shape: Cuboid::new(Vector::new(
                    beam_len / 2.0,
                    beam_depth / 2.0,
                    beam_height / 2.0,
                )),
            },
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::machine::Catalog;
    use parry3d_f64::bounding_volume::Aabb;
    use parry3d_f64::shape::Shape;

    fn aabb(pose: &Isometry, c: &Cuboid) -> Aabb {
        c.compute_aabb(pose)
    }

    #[test]
    fn table_top_is_z0_and_centred() {
        let m = Catalog::bundled().machine(None).unwrap();
        let (pose, cuboid) = m.table();
        let bb = aabb(&pose, &cuboid);
        let [x, y, t] = m.table_size();
        assert!(bb.maxs.z.abs() < 1e-12);
        assert!((bb.mins.z + t).abs() < 1e-12);
        assert!((bb.maxs.x - x / 2.0).abs() < 1e-12 && (bb.mins.x + x / 2.0).abs() < 1e-12);
        assert!((bb.maxs.y - y / 2.0).abs() < 1e-12 && (bb.mins.y + y / 2.0).abs() < 1e-12);
        let (lo, hi) = m.travel_bounds();
        assert!(lo.z == 0.0 && (hi.z - m.travel()[2]).abs() < 1e-12);
        assert!((hi.x - lo.x - m.travel()[0]).abs() < 1e-12);
    }

    #[test]
    fn bridge_follows_y_and_stands_on_the_table() {
        let m = Catalog::bundled().machine(None).unwrap();
        for y in [-400.0, 0.0, 650.0] {
            let at = Point::new(123.0, y, 300.0);
            let parts = m.bridge_components(&at);
            for p in &parts {
                let bb = aabb(&p.pose, &p.shape);
                // Beam and legs are behind the ram, touching its back face.
                assert!((bb.mins.y - (y + m.ram_section()[1] / 2.0)).abs() < 1e-9);
                assert!(bb.mins.z >= -1e-9, "{} below the table", p.name);
            }
            let legs: Vec<_> = parts[..2].iter().map(|p| aabb(&p.pose, &p.shape)).collect();
            let beam = aabb(&parts[2].pose, &parts[2].shape);
            for l in &legs {
                assert!(l.mins.z.abs() < 1e-9 && (l.maxs.z - beam.mins.z).abs() < 1e-9);
                assert!(l.mins.x >= beam.mins.x - 1e-9 && l.maxs.x <= beam.maxs.x + 1e-9);
            }
        }
    }
}
