//! Nearest surface point of a part to a point.

use super::local::SEEDED_STACK;
use super::triangle::closest_point_on_triangle;
use crate::geometry::bvh::TRAVERSAL_STACK;
use crate::geometry::part::Part;
use crate::math::Point;

/// The feature of a triangle a closest point lies on. Edge `k` joins corner `k` and corner
/// `k + 1 (mod 3)`; vertex `k` is corner `k`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Feature {
    /// The triangle's interior.
    Face,
    /// Edge `k` (excluding its end points).
    Edge(u8),
    /// Corner `k`.
    Vertex(u8),
}

/// Result of [`Part::closest_point`].
#[derive(Clone, Copy, Debug)]
pub struct ClosestPoint {
    /// Index of the triangle the point lies on.
    pub triangle: u32,
    /// The nearest surface point.
    pub point: Point,
    /// Distance from the query point to `point`.
    pub distance: f64,
    /// Where on the triangle `point` lies.
    pub feature: Feature,
}

impl Part {
    /// Nearest surface point to `p` no farther than `max_distance` (`f64::INFINITY`
    /// allowed), or `None` if there is none (or the input is not finite / negative).
    ///
    /// Ties go to the lowest triangle index, so the answer is the same on every call and
    /// the same as a brute-force loop's. Allocation-free.
    pub fn closest_point(&self, p: &Point, max_distance: f64) -> Option<ClosestPoint> {
        self.closest_point_hinted(p, max_distance, None)
    }

    /// [`Part::closest_point`] warm-started from `hint`, a triangle believed to be near
    /// `p` (typically the previous answer along a trajectory): its distance bounds the
    /// search from the start, so far fewer nodes are visited. Same answer as without the
    /// hint. Allocation-free.
    pub fn closest_point_hinted(
        &self,
        p: &Point,
        max_distance: f64,
        hint: Option<u32>,
    ) -> Option<ClosestPoint> {
        self.closest_point_from(p, max_distance, hint, &[0])
    }

    /// The search from the given subtrees (`&[0]`: the whole tree); see
    /// [`super::local::Neighbourhood`] for when a few subtrees hold every candidate.
    pub(crate) fn closest_point_from(
        &self,
        p: &Point,
        max_distance: f64,
        hint: Option<u32>,
        seeds: &[u32],
    ) -> Option<ClosestPoint> {
        if !super::non_negative(max_distance) || !p.coords.iter().all(|c| c.is_finite()) {
            return None;
        }
        let nodes = self.bvh().nodes();
        nodes.first()?;
        let mut best_d2 = max_distance * max_distance;
        let mut best: Option<ClosestPoint> = None;
        if let Some(tri) = hint.filter(|&h| (h as usize) < self.triangle_count()) {
            let (q, feature) = closest_point_on_triangle(p, &self.corners(tri));
            let d2 = (p - q).norm_squared();
            if d2 <= best_d2 {
                best_d2 = d2;
                best = Some(ClosestPoint {
                    triangle: tri,
                    point: q,
                    distance: d2.sqrt(),
                    feature,
                });
            }
        }
        let mut stack = [(0u32, 0.0f64); SEEDED_STACK];
        let mut sp = 0;
        for &s in seeds.iter().rev().take(SEEDED_STACK - TRAVERSAL_STACK) {
            stack[sp] = (s, nodes[s as usize].distance_squared(p));
            sp += 1;
        }
        while sp > 0 {
            sp -= 1;
            let (ni, nd2) = stack[sp];
            if nd2 > best_d2 {
                continue;
            }
            let node = &nodes[ni as usize];
            if node.is_leaf() {
                for (tri, corners) in self.leaf(node) {
                    let (q, feature) = closest_point_on_triangle(p, corners);
                    let d2 = (p - q).norm_squared();
                    let better = match &best {
                        None => d2 <= best_d2,
                        Some(b) => d2 < best_d2 || (d2 == best_d2 && tri < b.triangle),
                    };
                    if better {
                        best_d2 = d2;
                        best = Some(ClosestPoint {
                            triangle: tri,
                            point: q,
                            distance: d2.sqrt(),
                            feature,
                        });
                    }
                }
                continue;
            }
            let (l, r) = (node.first, node.first + 1);
            let dl = nodes[l as usize].distance_squared(p);
            let dr = nodes[r as usize].distance_squared(p);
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
        best
    }
}
