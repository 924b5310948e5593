//! The part's pose on the CMM table: by default resting with its bounding-box bottom on
//! the table top, centred; an operator pose rotates it (about its own origin) and then
//! moves it from that resting place.

use super::mesh::{Aabb, Mesh};
use crate::math::{tuple3, Isometry, Point, Vector};
use crate::na::{Rotation3, Translation3, UnitQuaternion};
use serde::{Deserialize, Serialize};

/// Operator pose of the part: a rotation (degrees, applied X then Y then Z, about the
/// part's own origin) and a translation (mm, machine frame) added after the rotated part
/// has been set down on the table, centred.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PartPose {
    #[serde(default, with = "tuple3")]
    pub translation: Vector,
    #[serde(default, with = "tuple3")]
    pub rotation: Vector,
}

impl PartPose {
    pub fn rotation_quaternion(&self) -> UnitQuaternion<f64> {
        let r = self.rotation.map(f64::to_radians);
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_euler_angles(r.x, r.y, r.z))
    }

    /// The part → machine transform: rotate, rest on the table top at `table_top_z`
    /// centred on `table_center` (x, y), then translate.
    pub fn resting_isometry(
        &self,
        mesh: &Mesh,
        table_top_z: f64,
        table_center: [f64; 2],
    ) -> Isometry {
        let rot = self.rotation_quaternion();
        let bb = Aabb::from_points(
            mesh.vertices
                .iter()
                .map(|v| rot * v)
                .collect::<Vec<Point>>()
                .iter(),
        )
        .unwrap_or(Aabb {
            min: Point::origin(),
            max: Point::origin(),
        });
        let c = bb.center();
        let t = Vector::new(
            table_center[0] - c.x,
            table_center[1] - c.y,
            table_top_z - bb.min.z,
        ) + self.translation;
        Isometry::from_parts(Translation3::from(t), rot)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube() -> Mesh {
        let mut m = Mesh::default();
        for z in [0.0, 2.0] {
            for y in [5.0, 9.0] {
                for x in [-1.0, 3.0] {
                    m.vertices.push(Point::new(x, y, z));
                }
            }
        }
        m.triangles.push([0, 1, 2]);
        m
    }

    #[test]
    fn default_pose_rests_centred_on_the_table() {
        let iso = PartPose::default().resting_isometry(&cube(), -10.0, [100.0, 200.0]);
        let moved: Vec<Point> = cube().vertices.iter().map(|v| iso * v).collect();
        let bb = Aabb::from_points(moved.iter()).unwrap();
        assert!((bb.min.z + 10.0).abs() < 1e-12);
        assert!((bb.center().x - 100.0).abs() < 1e-12);
        assert!((bb.center().y - 200.0).abs() < 1e-12);
    }

    #[test]
    fn rotated_pose_still_rests_and_translation_applies() {
        let pose = PartPose {
            translation: Vector::new(1.0, 2.0, 3.0),
            rotation: Vector::new(90.0, 0.0, 0.0),
        };
        let iso = pose.resting_isometry(&cube(), 0.0, [0.0, 0.0]);
        let moved: Vec<Point> = cube().vertices.iter().map(|v| iso * v).collect();
        let bb = Aabb::from_points(moved.iter()).unwrap();
        assert!((bb.min.z - 3.0).abs() < 1e-9);
        // 90° about X turns the 4 mm Y extent into the Z extent.
        assert!((bb.extents().z - 4.0).abs() < 1e-9);
        assert!((bb.center().x - 1.0).abs() < 1e-9 && (bb.center().y - 2.0).abs() < 1e-9);
    }
}
