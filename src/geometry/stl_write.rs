//! Binary STL writer (for generated parts: benchmarks and fixtures).

use super::mesh::Mesh;

/// The mesh as a binary STL: an 80-byte header, the triangle count, and per triangle the
/// facet normal (from the winding), three f32 corners and a zero attribute.
pub fn binary_stl(mesh: &Mesh) -> Vec<u8> {
    let n = mesh.triangles.len();
    let mut out = Vec::with_capacity(84 + 50 * n);
    let mut header = [b' '; 80];
    header[..13].copy_from_slice(b"hvcmm mesh   ");
    out.extend_from_slice(&header);
    out.extend_from_slice(&(n as u32).to_le_bytes());
    for i in 0..n {
        let corners = mesh.triangle(i);
        let normal = mesh
            .facet_normal(i)
            .unwrap_or_else(crate::math::Vector::zeros);
        let rows = [
            [normal.x, normal.y, normal.z],
            [corners[0].x, corners[0].y, corners[0].z],
            [corners[1].x, corners[1].y, corners[1].z],
            [corners[2].x, corners[2].y, corners[2].z],
        ];
        for v in rows {
            for c in v {
                out.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
        out.extend_from_slice(&[0, 0]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::load::load_mesh_bytes;
    use crate::geometry::shapes::bumpy_sphere;
    use crate::geometry::Units;
    use crate::math::Point;
    use std::path::Path;

    #[test]
    fn written_stl_loads_back_to_the_same_mesh_in_f32() {
        let m = bumpy_sphere(Point::new(0.0, 0.0, 10.0), 8.0, 0.05, 24, 12);
        let bytes = binary_stl(&m);
        assert_eq!(bytes.len(), 84 + 50 * m.triangles.len());
        let back = load_mesh_bytes(Path::new("x.stl"), &bytes, Units::Mm).unwrap();
        assert_eq!(back.mesh.triangles.len(), m.triangles.len());
        assert_eq!(back.mesh.vertices.len(), m.vertices.len());
        assert!(back.warnings.is_empty(), "{:?}", back.warnings);
        for i in 0..m.triangles.len() {
            for (a, b) in m.triangle(i).iter().zip(back.mesh.triangle(i).iter()) {
                assert!((a - b).norm() < 1e-5);
            }
        }
    }
}
