//! The part's vertex and index data for the GPU, built once per part: positions in the
//! part frame and area-weighted smooth vertex normals. Flat shading needs no extra data:
//! the fragment shader takes the facet normal from screen-space derivatives, so one
//! indexed buffer serves both modes (24 bytes a vertex, 12 a triangle: a 1M-triangle part
//! is about 24 MB on the GPU).

use crate::geometry::Mesh;
use bytemuck::{Pod, Zeroable};

/// One part vertex.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct PartVertex {
    pub position: [f32; 3],
    /// Unit smooth normal (zero for a vertex of only degenerate triangles).
    pub normal: [f32; 3],
}

/// The part's GPU data.
#[derive(Clone, Debug, Default)]
pub struct PartMeshData {
    pub vertices: Vec<PartVertex>,
    pub indices: Vec<u32>,
}

impl PartMeshData {
    /// Vertices with smooth normals (sum of adjacent face normals weighted by area) and the
    /// triangle indices as they are.
    pub fn from_mesh(mesh: &Mesh) -> PartMeshData {
        let mut normals = vec![crate::math::Vector::zeros(); mesh.vertices.len()];
        for t in &mesh.triangles {
            let [a, b, c] = t.map(|i| mesh.vertices[i as usize]);
            // |cross| = 2·area, so the unnormalised cross is the area weighting.
            let n = (b - a).cross(&(c - a));
            for &i in t {
                normals[i as usize] += n;
            }
        }
        let vertices = mesh
            .vertices
            .iter()
            .zip(&normals)
            .map(|(p, n)| {
                let n = n
                    .try_normalize(0.0)
                    .unwrap_or_else(crate::math::Vector::zeros);
                PartVertex {
                    position: [p.x as f32, p.y as f32, p.z as f32],
                    normal: [n.x as f32, n.y as f32, n.z as f32],
                }
            })
            .collect();
        let indices = mesh.triangles.iter().flatten().copied().collect();
        PartMeshData { vertices, indices }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::shapes::{box_mesh, bumpy_sphere};
    use crate::math::{Point, Vector};

    #[test]
    fn sphere_normals_are_nearly_radial_and_box_corners_point_diagonally() {
        let m = bumpy_sphere(Point::origin(), 10.0, 0.0, 48, 24);
        let d = PartMeshData::from_mesh(&m);
        assert_eq!(d.indices.len(), m.triangles.len() * 3);
        for v in &d.vertices {
            let p = Vector::new(
                v.position[0] as f64,
                v.position[1] as f64,
                v.position[2] as f64,
            );
            let n = Vector::new(v.normal[0] as f64, v.normal[1] as f64, v.normal[2] as f64);
            assert!((n.norm() - 1.0).abs() < 1e-5);
            assert!(n.dot(&p.normalize()) > 0.99, "normal {n:?} at {p:?}");
        }
        let b = PartMeshData::from_mesh(&box_mesh(Point::origin(), Point::new(1.0, 1.0, 1.0)));
        for v in &b.vertices {
            // Each corner's normal points away from the box centre, into its octant.
            for k in 0..3 {
                let outward = if v.position[k] > 0.5 { 1.0 } else { -1.0 };
                assert!(v.normal[k] * outward > 0.1, "{v:?}");
            }
        }
    }
}
