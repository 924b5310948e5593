//! The triangles around the tip where the servo's last contact query left it: every
//! triangle within a small radius of that point, collected by the closest-point walk that
//! found the contact (it opens nearly every node they lie under anyway). The next tick's
//! first sweep starts at that point (the proxy does not move between ticks): while the
//! ball stays within the radius, only these triangles can be hit, so a hit among them is
//! the sweep's answer without another walk of the tree.

use super::cover_time;
use crate::geometry::part::Part;
use crate::geometry::query::sphere_cast::{
    cast_sphere_prepared, PreparedTriangle, SphereHit, CONTACT_SLACK,
};
use crate::math::{Point, Vector};

/// Most triangles a touch list holds (more: none is kept).
pub const TOUCH_CAPACITY: usize = 32;

/// Room beyond the tip's radius a contact query collects its touch list in, mm: far more
/// than the proxy's skin (its distance from the surface beyond the tip radius once
/// stopped), so that a sweep into the surface from there ends inside the list's ball.
pub const TOUCH_ROOM: f64 = 1.0e-4;

/// Every triangle of a part within `radius` of `centre` (see the module docs), or none
/// (`radius < 0`). `Copy`, fixed size.
#[derive(Clone, Copy, Debug)]
pub struct TouchList {
    pub(crate) part_id: u64,
    pub(crate) centre: Point,
    pub(crate) radius: f64,
    pub(crate) n: usize,
    pub(crate) tris: [u32; TOUCH_CAPACITY],
}

impl Default for TouchList {
    fn default() -> Self {
        TouchList {
            part_id: 0,
            centre: Point::origin(),
            radius: -1.0,
            n: 0,
            tris: [0; TOUCH_CAPACITY],
        }
    }
}

impl TouchList {
    /// The list's triangles.
    pub fn triangles(&self) -> &[u32] {
        if self.radius < 0.0 {
            &[]
        } else {
            &self.tris[..self.n]
        }
    }

    /// The sweep of a ball of `radius` from `start` by `motion`, for a hit at
    /// `t <= t_max`, where the list settles it: `Some(hit)` (the hit of
    /// [`Part::cast_sphere`], cut at `t_max`), `None` where the ball leaves the list's
    /// ball before anything in it is hit. The same per-triangle arithmetic and tie break
    /// as the tree's, so the same answer.
    pub(crate) fn cast_sphere(
        &self,
        part: &Part,
        start: &Point,
        motion: &Vector,
        radius: f64,
        t_max: f64,
    ) -> Option<Option<SphereHit>> {
        if self.radius < 0.0 || self.part_id != part.id() {
            return None;
        }
        // Up to t_cover the ball stays inside: anything it touches lies in the list.
        let touch = radius + 2.0 * CONTACT_SLACK;
        let t_cover = cover_time(&self.centre, self.radius, start, motion, touch)?;
        let t_lim = t_cover.min(t_max);
        let mut best: Option<SphereHit> = None;
        let mut best_t = t_lim;
        for &tri in self.triangles() {
            let prep = PreparedTriangle::new(&part.corners(tri));
            let Some(h) = cast_sphere_prepared(start, motion, radius, &prep, best_t) else {
                continue;
            };
            if SphereHit::beats(h.t, tri, &best) {
                best_t = h.t;
                best = Some(SphereHit::of(tri, &h));
            }
        }
        match best {
            Some(h) => Some(Some(h)),
            None if t_cover >= t_max => Some(None),
            None => None,
        }
    }
}

/// A touch list being collected by a walk or a scan (inside the closest-point search).
#[derive(Clone, Copy, Debug)]
pub(crate) struct TouchCollector {
    /// The collection radius (negative: not collecting) and its square.
    pub(crate) radius: f64,
    pub(crate) r2: f64,
    pub(crate) n: usize,
    pub(crate) tris: [u32; TOUCH_CAPACITY],
    pub(crate) overflow: bool,
}

impl TouchCollector {
    /// Not collecting.
    pub(crate) const OFF: TouchCollector = TouchCollector {
        radius: -1.0,
        r2: -1.0,
        n: 0,
        tris: [0; TOUCH_CAPACITY],
        overflow: false,
    };

    /// Collecting within `radius` (not collecting for a negative or NaN one).
    pub(crate) fn within(radius: f64) -> TouchCollector {
        if radius.is_nan() || radius < 0.0 {
            return TouchCollector::OFF;
        }
        TouchCollector {
            radius,
            r2: radius * radius,
            ..TouchCollector::OFF
        }
    }

    /// Collects no farther than `max` (a search sees every triangle within its bound
    /// only).
    pub(crate) fn limit(&mut self, max: f64) {
        if self.radius > max {
            *self = TouchCollector::within(max);
        }
    }

    /// Notes triangle `tri` at squared distance `d2`.
    #[inline]
    pub(crate) fn note(&mut self, tri: u32, d2: f64) {
        if d2 <= self.r2 {
            if self.n == TOUCH_CAPACITY {
                self.overflow = true;
            } else {
                self.tris[self.n] = tri;
                self.n += 1;
            }
        }
    }

    /// The list of a search around `centre` that saw every triangle within the
    /// collector's radius; none if they did not fit.
    pub(crate) fn finish(&self, part: &Part, centre: &Point) -> TouchList {
        if self.overflow || self.radius < 0.0 {
            return TouchList::default();
        }
        TouchList {
            part_id: part.id(),
            centre: *centre,
            radius: self.radius,
            n: self.n,
            tris: self.tris,
        }
    }
}
