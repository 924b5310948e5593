//! Distance from a segment (a capsule's axis) to the part's surface: the exact, allocation-free
//! query behind "how far is the stylus shaft from the part".

use super::triangle::segment_triangle_distance_squared;
use crate::geometry::bvh::TRAVERSAL_STACK;
use crate::geometry::part::Part;
use crate::math::Point;

/// Result of [`Part::segment_distance`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentNearest {
    /// The nearest triangle (lowest index among equally near ones).
    pub triangle: u32,
    /// Distance from the segment to that triangle (0 where they cross).
    pub distance: f64,
}

impl Part {
    /// Distance from the segment `a b` to the surface, if some triangle lies within
    /// `max_distance` (`f64::INFINITY` allowed). The distance of a capsule of radius `r`
    /// on that segment is `max(distance − r, 0)`. Allocation-free; `None` for non-finite
    /// input or a negative bound.
    pub fn segment_distance(
        &self,
        a: &Point,
        b: &Point,
        max_distance: f64,
    ) -> Option<SegmentNearest> {
        self.segment_distance_hinted(a, b, max_distance, None)
    }

    /// [`Part::segment_distance`] warm-started from `hint`, a triangle believed to be near
    /// (typically the previous answer along a trajectory): its distance bounds the search
    /// from the start. Same answer as without the hint.
    pub fn segment_distance_hinted(
        &self,
        a: &Point,
        b: &Point,
        max_distance: f64,
        hint: Option<u32>,
    ) -> Option<SegmentNearest> {
        if !super::non_negative(max_distance) {
            return None;
        }
        let bound_d2 = max_distance * max_distance;
        if !(a
            .coords
            .iter()
            .chain(b.coords.iter())
            .all(|c| c.is_finite()))
            || bound_d2.is_nan()
        {
            return None;
        }
        let nodes = self.bvh().nodes();
        let root = nodes.first()?;
        let lo = [a.x.min(b.x), a.y.min(b.y), a.z.min(b.z)];
        let hi = [a.x.max(b.x), a.y.max(b.y), a.z.max(b.z)];
        let mut best_d2 = bound_d2;
        let mut best: Option<(u32, f64)> = None;
        if let Some(h) = hint.filter(|&h| (h as usize) < self.triangle_count()) {
            let d2 = segment_triangle_distance_squared(a, b, &self.corners(h));
            if d2 <= best_d2 {
                best_d2 = d2;
                best = Some((h, d2));
            }
        }
        let mut stack = [(0u32, 0.0f64); TRAVERSAL_STACK];
        stack[0] = (0, root.box_distance_squared(&lo, &hi));
        let mut sp = 1;
        while sp > 0 {
            sp -= 1;
            let (ni, nd2) = stack[sp];
            if nd2 > best_d2 {
                continue;
            }
            let node = &nodes[ni as usize];
            if node.is_leaf() {
                for (tri, corners) in self.leaf(node) {
                    let d2 = segment_triangle_distance_squared(a, b, corners);
                    let better = match best {
                        None => d2 <= best_d2,
                        Some((bt, _)) => d2 < best_d2 || (d2 == best_d2 && tri < bt),
                    };
                    if better {
                        best_d2 = d2;
                        best = Some((tri, d2));
                    }
                }
                continue;
            }
            let (l, r) = (node.first, node.first + 1);
            let dl = nodes[l as usize].box_distance_squared(&lo, &hi);
            let dr = nodes[r as usize].box_distance_squared(&lo, &hi);
            let (near, far) = if dl <= dr {
                ((l, dl), (r, dr))
            } else {
                ((r, dr), (l, dl))
            };
            for (ni, d2) in [far, near] {
                if d2 <= best_d2 {
                    stack[sp] = (ni, d2);
                    sp += 1;
                }
            }
        }
        best.map(|(triangle, d2)| SegmentNearest {
            triangle,
            distance: d2.sqrt(),
        })
    }
}
