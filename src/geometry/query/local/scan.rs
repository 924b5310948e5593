//! The linear scans over a [`Neighbourhood`]'s cached triangles: the sweep and the
//! closest point, with the tree's per-triangle arithmetic and tie break.

use super::touch::TouchCollector;
use super::{Neighbourhood, TRIANGLE_CAPACITY, WIDE_SCAN};
#[cfg(doc)]
use crate::geometry::part::Part;
use crate::geometry::query::closest_point::ClosestPoint;
use crate::geometry::query::scan_bounds::Sweep;
#[cfg(doc)]
use crate::geometry::query::scan_bounds::TriangleBounds;
use crate::geometry::query::sphere_cast::{cast_sphere_prepared, SphereHit, CONTACT_SLACK};
use crate::geometry::query::triangle::closest_point_on_triangle;
use crate::math::{Point, Vector};

impl Neighbourhood {
    /// Whether a scan of `reach` (mm from its point or start) takes the branch-free pass
    /// over all cached triangles: many of them, most within its reach.
    #[inline]
    pub(crate) fn wide_scan(&self, reach: f64) -> bool {
        self.n_tris >= WIDE_SCAN && 2.0 * reach >= self.radius
    }

    /// Whether cached triangle `k`'s box meets the box `sb` (`[lo, hi]` per axis).
    #[inline]
    pub(super) fn box_meets(&self, k: usize, sb: &[[f64; 3]; 2]) -> bool {
        let tb = &self.tri_boxes[k];
        !(tb[1][0] < sb[0][0]
            || tb[0][0] > sb[1][0]
            || tb[1][1] < sb[0][1]
            || tb[0][1] > sb[1][1]
            || tb[1][2] < sb[0][2]
            || tb[0][2] > sb[1][2])
    }

    /// Slot of triangle `hint` among the cached ones.
    #[inline]
    pub(super) fn slot_of(&self, hint: Option<u32>) -> Option<usize> {
        let h = hint?;
        self.tri_ids[..self.n_tris].iter().position(|&t| t == h)
    }

    /// The cast over the cached triangles (covering the cast up to `t_max` of its
    /// motion), its first hit at `t <= t_max`: the rules and the tie break of
    /// [`Part::cast_sphere`]. The hint's triangle goes first; the others only
    /// where [`TriangleBounds::may_touch`] (up to the best hit so far) keeps them.
    pub(super) fn scan_cast_sphere(
        &self,
        start: &Point,
        motion: &Vector,
        radius: f64,
        hint: Option<u32>,
        t_max: f64,
    ) -> Option<SphereHit> {
        let finite = |v: &Vector| v.iter().all(|c| c.is_finite());
        if !crate::geometry::query::non_negative(radius)
            || !finite(&start.coords)
            || !finite(motion)
            || motion.norm_squared() == 0.0
        {
            return None;
        }
        let touch = radius + CONTACT_SLACK;
        let sweep_box = |t_max: f64| {
            // As in `sphere_cast::swept_box_overlaps`.
            let end = start + motion * t_max;
            let mut b = [[0.0; 3]; 2];
            for i in 0..3 {
                b[0][i] = start[i].min(end[i]) - touch;
                b[1][i] = start[i].max(end[i]) + touch;
            }
            b
        };
        let mut best: Option<SphereHit> = None;
        let mut best_t = t_max;
        let mut sb = sweep_box(best_t);
        let try_slot = |k: usize, best: &mut Option<SphereHit>, best_t: &mut f64| {
            let Some(h) = cast_sphere_prepared(start, motion, radius, &self.tri_prep[k], *best_t)
            else {
                return;
            };
            let tri = self.tri_ids[k];
            if SphereHit::beats(h.t, tri, best) {
                *best_t = h.t;
                *best = Some(SphereHit::of(tri, &h));
            }
        };
        let hint_slot = self.slot_of(hint);
        if let Some(k) = hint_slot.filter(|&k| self.box_meets(k, &sb)) {
            try_slot(k, &mut best, &mut best_t);
            sb = sweep_box(best_t);
        }
        if self.wide_scan(radius + motion.norm()) {
            // Up to the hint's hit, the branch-free bounds exclude most of the rest at once.
            let mut margin = [0.0; TRIANGLE_CAPACITY];
            self.tri_bounds
                .sweep_margins(self.n_tris, start, motion, best_t, radius, &mut margin);
            for (k, &m) in margin[..self.n_tris].iter().enumerate() {
                if m > 0.0 || Some(k) == hint_slot || !self.box_meets(k, &sb) {
                    continue;
                }
                let before = best_t;
                try_slot(k, &mut best, &mut best_t);
                if best_t != before {
                    sb = sweep_box(best_t);
                }
            }
            return best;
        }
        // Few triangles: the box test first, the bounds of the sweep up to the best hit so
        // far (made when first needed) only for those it keeps.
        let mut bounds: Option<(f64, Sweep)> = None;
        for k in 0..self.n_tris {
            if Some(k) == hint_slot || !self.box_meets(k, &sb) {
                continue;
            }
            let b = match bounds {
                Some((t, b)) if t == best_t => b,
                _ => {
                    let b = self.tri_bounds.sweep(start, motion, best_t, radius);
                    bounds = Some((best_t, b));
                    b
                }
            };
            if !self.tri_bounds.may_touch(k, &b) {
                continue;
            }
            let before = best_t;
            try_slot(k, &mut best, &mut best_t);
            if best_t != before {
                sb = sweep_box(best_t);
            }
        }
        best
    }

    /// The closest point over the cached triangles (covering the ball): the rules and the
    /// tie break of [`Part::closest_point`]. The hint's triangle goes first, then every
    /// other whose [`TriangleBounds::point_bounds`] is not already farther than the best
    /// so far (with room for rounding), so the winner is the brute-force one. With a
    /// `collect` radius (at most `max_distance`), every triangle within it is noted too.
    pub(super) fn scan_closest_point(
        &self,
        p: &Point,
        max_distance: f64,
        hint: Option<u32>,
        collect: &mut TouchCollector,
    ) -> Option<ClosestPoint> {
        if !crate::geometry::query::non_negative(max_distance)
            || !p.coords.iter().all(|c| c.is_finite())
        {
            return None;
        }
        let mut best_d2 = max_distance * max_distance;
        let mut best: Option<ClosestPoint> = None;
        let collect_d2 = collect.r2;
        let mut try_slot = |k: usize, best: &mut Option<ClosestPoint>, best_d2: &mut f64| {
            let (q, feature) = closest_point_on_triangle(p, &self.tri_prep[k].corners);
            let d2 = (p - q).norm_squared();
            let tri = self.tri_ids[k];
            collect.note(tri, d2);
            let better = match best {
                None => d2 <= *best_d2,
                Some(b) => d2 < *best_d2 || (d2 == *best_d2 && tri < b.triangle),
            };
            if better {
                *best_d2 = d2;
                *best = Some(ClosestPoint {
                    triangle: tri,
                    point: q,
                    distance: d2.sqrt(),
                    feature,
                });
            }
        };
        let hint_slot = self.slot_of(hint);
        if let Some(k) = hint_slot {
            try_slot(k, &mut best, &mut best_d2);
        }
        let eps = self.tri_bounds.slack_at(p);
        // A bound beyond the best distance (or the collection's radius) plus the slack
        // excludes the triangle.
        let limit = |d2: f64| {
            let d = d2.max(collect_d2).sqrt() + eps;
            d * d
        };
        let mut skip_beyond = limit(best_d2);
        if self.wide_scan(max_distance) {
            let mut lower = [0.0; TRIANGLE_CAPACITY];
            self.tri_bounds.point_bounds(self.n_tris, p, &mut lower);
            for (k, &lb) in lower[..self.n_tris].iter().enumerate() {
                if lb > skip_beyond || Some(k) == hint_slot {
                    continue;
                }
                let before = best_d2;
                try_slot(k, &mut best, &mut best_d2);
                if best_d2 != before {
                    skip_beyond = limit(best_d2);
                }
            }
            return best;
        }
        for k in 0..self.n_tris {
            if Some(k) == hint_slot {
                continue;
            }
            let tb = &self.tri_boxes[k];
            let mut box_d2 = 0.0;
            for i in 0..3 {
                let e = (tb[0][i] - p[i]).max(p[i] - tb[1][i]).max(0.0);
                box_d2 += e * e;
            }
            if box_d2 > best_d2.max(collect_d2) * (1.0 + 1e-9)
                || self.tri_bounds.point_bound(k, p) > skip_beyond
            {
                continue;
            }
            let before = best_d2;
            try_slot(k, &mut best, &mut best_d2);
            if best_d2 != before {
                skip_beyond = limit(best_d2);
            }
        }
        best
    }
}
