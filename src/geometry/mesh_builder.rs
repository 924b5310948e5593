//! The loaders' common sink: triangles in, exactly equal vertices merged, degenerate
//! triangles dropped (and counted), in file order; and the merge of two builders that
//! read two halves of one file on two threads.

use super::load::{MAX_COORDINATE_MM, SNAP_TO_ZERO_MM};
use super::parallel::{join, two_cores};
use super::vertex_table::VertexTable;
use crate::math::Point;

/// Marks a vertex of the later builder not found in this one, in [`MeshBuilder::merge`].
const NEW: u32 = u32::MAX;
/// From this many vertices in the later builder, [`MeshBuilder::merge`] looks them up on
/// two threads.
const PARALLEL_MERGE_MIN: usize = 100_000;

/// Relative area threshold: a triangle is degenerate when |cross| < this · (longest edge)².
const DEGENERATE_RELATIVE_AREA: f64 = 1e-12;

/// Collects triangles, merging exactly equal vertices and dropping degenerate triangles.
pub(crate) struct MeshBuilder {
    scale: f64,
    pub(super) vertices: Vec<Point>,
    lookup: VertexTable,
    /// Set by [`Self::merge`], which leaves `lookup` empty: rebuilt before the next vertex.
    stale_lookup: bool,
    pub(super) triangles: Vec<[u32; 3]>,
    /// Dropped zero-area triangles with three distinct corners (counted for edges only).
    pub(super) slivers: Vec<[u32; 3]>,
    pub(super) source_triangles: usize,
    pub(super) degenerate: usize,
    /// Per kept triangle, the tag [`Self::push_tagged`] gave it (STEP: the face index).
    tags: Vec<u32>,
}

impl MeshBuilder {
    /// A builder for coordinates in a unit of `scale` mm, with room for about `triangles`
    /// triangles. Callers pass a count the input size bounds, never an unchecked header.
    pub(crate) fn new(scale: f64, triangles: usize) -> Self {
        let vertices = triangles / 2 + 16;
        let lookup = VertexTable::with_capacity(vertices);
        MeshBuilder {
            scale,
            vertices: Vec::with_capacity(vertices),
            lookup,
            stale_lookup: false,
            triangles: Vec::with_capacity(triangles),
            slivers: Vec::new(),
            source_triangles: 0,
            degenerate: 0,
            tags: Vec::new(),
        }
    }

    /// The tags of the kept triangles, in triangle order (taken out of the builder).
    pub(crate) fn take_tags(&mut self) -> Vec<u32> {
        std::mem::take(&mut self.tags)
    }

    /// [`Self::push_triangle`] that also records `tag` for the triangle if it is kept.
    pub(crate) fn push_tagged(&mut self, corners: [[f64; 3]; 3], tag: u32) -> Result<(), String> {
        let kept = self.triangles.len();
        self.push_triangle(corners)?;
        if self.triangles.len() > kept {
            self.tags.push(tag);
        }
        Ok(())
    }

    /// A file coordinate converted to mm, or `None` if it is (or becomes) NaN, infinite or
    /// beyond [`MAX_COORDINATE_MM`]. Negative zero and values within [`SNAP_TO_ZERO_MM`]
    /// of zero become `0.0`, so that such vertices merge.
    #[inline]
    pub(crate) fn to_mm(&self, raw: f64) -> Option<f64> {
        let v = raw * self.scale;
        if v.abs() < SNAP_TO_ZERO_MM {
            Some(0.0)
        } else {
            // Also false for NaN.
            (v.abs() <= MAX_COORDINATE_MM).then_some(v)
        }
    }

    /// Adds one triangle whose corners are finite and in mm (from [`Self::to_mm`]).
    /// Degenerate triangles are counted and dropped.
    pub(crate) fn push_triangle(&mut self, corners: [[f64; 3]; 3]) -> Result<(), String> {
        self.source_triangles += 1;
        let [p, q, r] = corners;
        if p == q || q == r || r == p {
            // `to_mm` output is never -0.0 or NaN, so `==` here is bitwise equality.
            self.degenerate += 1;
            return Ok(());
        }
        let tri = [self.vertex(p)?, self.vertex(q)?, self.vertex(r)?];
        if is_zero_area(&corners) {
            self.degenerate += 1;
            self.slivers.push(tri);
        } else {
            self.triangles.push(tri);
        }
        Ok(())
    }

    /// Appends what `later` read from the part of the file after this builder's: its
    /// vertices are merged into this one's in their first-occurrence order, so the result
    /// is what one builder reading both parts in turn would hold.
    ///
    /// `later`'s vertices are distinct, so each is either one of this builder's (a lookup
    /// that only reads the table: two threads share them for a big mesh) or new, appended
    /// in `later`'s order. The table is then rebuilt only if a triangle is pushed after.
    pub(crate) fn merge(&mut self, later: MeshBuilder) -> Result<(), String> {
        self.merge_with(later, PARALLEL_MERGE_MIN)
    }

    /// [`Self::merge`], looking up on two threads from `parallel_min` vertices.
    fn merge_with(&mut self, later: MeshBuilder, parallel_min: usize) -> Result<(), String> {
        let (table, mine) = (&self.lookup, &self.vertices[..]);
        let find = |ps: &[Point]| -> Vec<u32> {
            ps.iter()
                .map(|p| table.find([p.x, p.y, p.z], mine).unwrap_or(NEW))
                .collect()
        };
        let mut index = if later.vertices.len() >= parallel_min.max(2) && two_cores() {
            let (front, back) = later.vertices.split_at(later.vertices.len() / 2);
            let (mut a, b) = join(true, || find(front), || find(back));
            a.extend(b);
            a
        } else {
            find(&later.vertices)
        };
        let new = index.iter().filter(|&&k| k == NEW).count();
        if self.vertices.len() + new > NEW as usize {
            return Err("more than 4294967294 distinct vertices".to_string());
        }
        self.vertices.reserve_exact(new);
        for (k, p) in index.iter_mut().zip(&later.vertices) {
            if *k == NEW {
                *k = self.vertices.len() as u32;
                self.vertices.push(*p);
            }
        }
        self.lookup = VertexTable::with_capacity(0);
        self.stale_lookup = true;
        let renumber = |t: &[u32; 3]| t.map(|v| index[v as usize]);
        self.triangles.extend(later.triangles.iter().map(renumber));
        self.slivers.extend(later.slivers.iter().map(renumber));
        self.source_triangles += later.source_triangles;
        self.degenerate += later.degenerate;
        self.tags.extend(later.tags);
        Ok(())
    }

    /// Removes vertices that only dropped slivers used, renumbering the triangles.
    pub(super) fn drop_unused_vertices(&mut self) {
        if self.slivers.is_empty() {
            return;
        }
        let mut new_index = vec![u32::MAX; self.vertices.len()];
        for t in &self.triangles {
            for &v in t {
                if let Some(slot) = new_index.get_mut(v as usize) {
                    *slot = 0;
                }
            }
        }
        let mut next = 0u32;
        let mut kept = Vec::with_capacity(self.vertices.len());
        for (slot, p) in new_index.iter_mut().zip(&self.vertices) {
            if *slot == 0 {
                *slot = next;
                next += 1;
                kept.push(*p);
            }
        }
        if kept.len() == self.vertices.len() {
            return;
        }
        for t in &mut self.triangles {
            for v in t.iter_mut() {
                *v = new_index.get(*v as usize).copied().unwrap_or(*v);
            }
        }
        self.vertices = kept;
    }

    #[inline]
    fn vertex(&mut self, p: [f64; 3]) -> Result<u32, String> {
        if self.stale_lookup {
            self.lookup = VertexTable::of(&self.vertices);
            self.stale_lookup = false;
        }
        self.lookup.index_of(p, &mut self.vertices)
    }
}

/// True for a triangle with zero area, or area negligible next to its longest edge.
#[inline]
pub(super) fn is_zero_area([a, b, c]: &[[f64; 3]; 3]) -> bool {
    let sub = |p: &[f64; 3], q: &[f64; 3]| [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
    let dot = |u: &[f64; 3]| u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
    let (e1, e2, e3) = (sub(b, a), sub(c, a), sub(c, b));
    let cross = [
        e1[1] * e2[2] - e1[2] * e2[1],
        e1[2] * e2[0] - e1[0] * e2[2],
        e1[0] * e2[1] - e1[1] * e2[0],
    ];
    let cross2 = dot(&cross);
    let longest2 = dot(&e1).max(dot(&e2)).max(dot(&e3));
    let limit = DEGENERATE_RELATIVE_AREA * longest2;
    cross2 == 0.0 || cross2 < limit * limit
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Triangles of a fan around the origin, corners on a circle of `n` points.
    fn fan(range: std::ops::Range<usize>, n: usize) -> Vec<[[f64; 3]; 3]> {
        let at = |k: usize| {
            let a = (k % n) as f64 * std::f64::consts::TAU / n as f64;
            [a.cos(), a.sin(), 0.5]
        };
        range.map(|k| [[0.0; 3], at(k), at(k + 1)]).collect()
    }

    fn read(tris: &[[[f64; 3]; 3]]) -> MeshBuilder {
        let mut b = MeshBuilder::new(1.0, tris.len());
        for t in tris {
            b.push_triangle(*t).unwrap();
        }
        b
    }

    #[test]
    fn merged_halves_are_the_one_pass_builder_and_take_more_triangles() {
        // A big fan and one of 3 triangles (a table so small that only the rebuild after
        // the merge knows the vertices).
        for (n, cut) in [(300, 120), (3, 1)] {
            let all = fan(0..n, n);
            for parallel_min in [1, usize::MAX] {
                // The halves share the centre and the corner between them; the last
                // triangle closes the fan onto the first half's first corner.
                let mut first = read(&all[..cut]);
                first.merge_with(read(&all[cut..]), parallel_min).unwrap();
                let one = read(&all);
                assert_eq!(first.vertices, one.vertices);
                assert_eq!(first.triangles, one.triangles);
                assert_eq!(first.vertices.len(), n + 1);
                // Pushed after the merge: the old corners are found, a new one appended.
                let again = all[0];
                first.push_triangle(again).unwrap();
                first
                    .push_triangle([[0.0; 3], again[1], [9.0, 9.0, 9.0]])
                    .unwrap();
                assert_eq!(first.triangles[n], one.triangles[0]);
                assert_eq!(first.triangles[n + 1], [0, 1, n as u32 + 1]);
                assert_eq!(first.vertices.len(), n + 2);
            }
        }
    }
}
