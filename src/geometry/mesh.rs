//! The indexed triangle mesh every other module works on.

use crate::math::{Point, Vector};

/// An indexed triangle mesh in the part's own frame, in millimetres.
///
/// Invariants (established by the loaders): every index is `< vertices.len()`, every
/// coordinate is finite, no triangle is degenerate (zero area or repeated vertex).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    pub vertices: Vec<Point>,
    pub triangles: Vec<[u32; 3]>,
}

impl Mesh {
    /// The three corners of triangle `i`.
    #[inline]
    pub fn triangle(&self, i: usize) -> [Point; 3] {
        let [a, b, c] = self.triangles[i];
        [
            self.vertices[a as usize],
            self.vertices[b as usize],
            self.vertices[c as usize],
        ]
    }

    /// Unit normal of triangle `i` from its winding (counter-clockwise = front), or `None`
    /// for a degenerate triangle.
    pub fn facet_normal(&self, i: usize) -> Option<Vector> {
        let [a, b, c] = self.triangle(i);
        (b - a).cross(&(c - a)).try_normalize(0.0)
    }

    /// Axis-aligned bounding box of all vertices (`None` for an empty mesh).
    pub fn aabb(&self) -> Option<Aabb> {
        Aabb::from_points(self.vertices.iter())
    }
}

/// Axis-aligned bounding box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: Point,
    pub max: Point,
}

impl Aabb {
    pub fn from_points<'a>(points: impl IntoIterator<Item = &'a Point>) -> Option<Aabb> {
        let mut it = points.into_iter();
        let first = *it.next()?;
        let mut bb = Aabb {
            min: first,
            max: first,
        };
        for p in it {
            bb.min = bb.min.inf(p);
            bb.max = bb.max.sup(p);
        }
        Some(bb)
    }

    pub fn center(&self) -> Point {
        na::center(&self.min, &self.max)
    }

    pub fn extents(&self) -> Vector {
        self.max - self.min
    }
}

use crate::na;
