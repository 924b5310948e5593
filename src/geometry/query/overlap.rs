//! Boolean overlap tests of simple solids against the part's surface: ball, capsule,
//! oriented box. Each returns one triangle that the solid touches (touching counts), or
//! `None`. They test the surface only: a solid wholly inside a closed part does not
//! intersect it.

use super::triangle::{
    closest_point_on_triangle, segment_triangle_distance_squared, triangle_box_overlap,
};
use crate::geometry::bvh::{BvhNode, TRAVERSAL_STACK};
use crate::geometry::part::Part;
use crate::math::{Isometry, Point, Vector};

impl Part {
    /// A triangle within `radius` of `center`, if any. Allocation-free.
    pub fn intersects_ball(&self, center: &Point, radius: f64) -> Option<u32> {
        if !super::non_negative(radius) || !is_finite(&center.coords) {
            return None;
        }
        let r2 = radius * radius;
        self.first_overlap(
            |n| n.distance_squared(center) <= r2,
            |tri| {
                let (q, _) = closest_point_on_triangle(center, tri);
                (center - q).norm_squared() <= r2
            },
        )
    }

    /// A triangle within `radius` of the segment `a b` (a capsule), if any.
    /// Allocation-free.
    pub fn intersects_capsule(&self, a: &Point, b: &Point, radius: f64) -> Option<u32> {
        if !super::non_negative(radius) || !is_finite(&a.coords) || !is_finite(&b.coords) {
            return None;
        }
        let r2 = radius * radius;
        let d = b - a;
        let d = [d.x, d.y, d.z];
        let scale = a.coords.amax().max(b.coords.amax()) + radius;
        let margin = radius + 1e-12 * scale + f64::MIN_POSITIVE;
        let lo = [a.x.min(b.x), a.y.min(b.y), a.z.min(b.z)];
        let hi = [a.x.max(b.x), a.y.max(b.y), a.z.max(b.z)];
        let margin2 = margin * margin;
        self.first_overlap(
            |n| {
                n.box_distance_squared(&lo, &hi) <= margin2
                    && n.segment_entry(a, &d, margin, 1.0).is_some()
            },
            |tri| segment_triangle_distance_squared(a, b, tri) <= r2,
        )
    }

    /// A triangle overlapping the box with the given `half_extents` centred at `pose`
    /// (separating-axis test on 13 axes), if any. Allocation-free.
    pub fn intersects_cuboid(&self, pose: &Isometry, half_extents: &Vector) -> Option<u32> {
        if !half_extents.iter().all(|h| *h >= 0.0 && h.is_finite())
            || !is_finite(&pose.translation.vector)
            || !pose.rotation.coords.iter().all(|c| c.is_finite())
        {
            return None;
        }
        // World box of the oriented box, to prune nodes.
        let rot = pose.rotation.to_rotation_matrix();
        let m = rot.matrix();
        let c = pose.translation.vector;
        let mut lo = [0.0; 3];
        let mut hi = [0.0; 3];
        for i in 0..3 {
            let e = (0..3)
                .map(|j| m[(i, j)].abs() * half_extents[j])
                .sum::<f64>();
            let e = e * (1.0 + 1e-12);
            lo[i] = c[i] - e;
            hi[i] = c[i] + e;
        }
        self.first_overlap(
            |n| n.overlaps(&lo, &hi),
            |tri| {
                let local = tri.map(|p| pose.inverse_transform_point(&p));
                triangle_box_overlap(&local, half_extents)
            },
        )
    }

    /// Depth-first search for the first triangle passing `hit` under nodes passing `node_ok`.
    pub(crate) fn first_overlap(
        &self,
        node_ok: impl Fn(&BvhNode) -> bool,
        hit: impl Fn(&[Point; 3]) -> bool,
    ) -> Option<u32> {
        let nodes = self.bvh().nodes();
        if !node_ok(nodes.first()?) {
            return None;
        }
        let mut stack = [0u32; TRAVERSAL_STACK];
        let mut sp = 1;
        while sp > 0 {
            sp -= 1;
            let node = &nodes[stack[sp] as usize];
            if node.is_leaf() {
                for (tri, corners) in self.leaf(node) {
                    if hit(corners) {
                        return Some(tri);
                    }
                }
                continue;
            }
            for child in [node.first + 1, node.first] {
                if node_ok(&nodes[child as usize]) {
                    stack[sp] = child;
                    sp += 1;
                }
            }
        }
        None
    }
}

fn is_finite(v: &Vector) -> bool {
    v.iter().all(|c| c.is_finite())
}
