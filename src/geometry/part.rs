//! A part ready for queries: its mesh, unit facet normals and BVH.
//!
//! The queries themselves live in [`crate::geometry::query`].

use super::bvh::{node_disks, Bvh, BvhNode, NodeDisk, PARALLEL_BUILD_MIN};
use super::mesh::{Aabb, Mesh};
use super::parallel::{join, two_cores};
use super::step::BrepFaces;
use crate::math::{Point, Vector};
use std::sync::Arc;

/// A part mesh with everything the servo-rate queries need, built once.
#[derive(Clone, Debug)]
pub struct Part {
    mesh: Mesh,
    normals: Vec<Vector>,
    bvh: Bvh,
    /// Triangle corners in BVH leaf order, so a leaf's triangles are read from one
    /// contiguous run of memory: leaf position `k < ordered_split` is `ordered[0][k]`, the
    /// others `ordered[1][k - ordered_split]` (triangle `bvh.order()[k]` either way). The
    /// split is a leaf boundary (the end of the root's left subtree), so two threads fill
    /// the halves of this copy, the largest part of a big part's memory, whose first
    /// page touches cost more than the writes.
    ordered: [Vec<[Point; 3]>; 2],
    ordered_split: usize,
    /// Each node's thick disk (parallel to the tree's nodes): the oriented bound the
    /// closest-point and sphere-cast walks take beside the box.
    disks: Vec<NodeDisk>,
    aabb: Aabb,
    /// Unique per built part (clones share it): lets cached neighbourhoods tell parts apart.
    id: u64,
    /// A STEP part's B-rep faces and each triangle's face (`None` for STL / OBJ).
    faces: Option<Arc<BrepFaces>>,
    /// Triangles per mm² of surface, typically: the inverse of the median triangle area
    /// (of an evenly strided sample; slivers and a few huge faces do not move it). Sizes
    /// the servo's neighbourhood (see [`crate::geometry::query::local::near_radii`]).
    density: f64,
}

/// Triangles sampled for [`Part::density`].
const DENSITY_SAMPLE: usize = 4096;

/// [`Part::density`] from an evenly strided sample of the mesh's triangles.
fn fine_density(mesh: &Mesh) -> f64 {
    let n = mesh.triangles.len();
    let step = n.div_ceil(DENSITY_SAMPLE).max(1);
    let mut areas: Vec<f64> = (0..n)
        .step_by(step)
        .map(|i| {
            let [a, b, c] = mesh.triangle(i);
            0.5 * (b - a).cross(&(c - a)).norm()
        })
        .filter(|a| *a > 0.0 && a.is_finite())
        .collect();
    if areas.is_empty() {
        return 0.0;
    }
    let k = areas.len() / 2;
    let (_, q, _) = areas.select_nth_unstable_by(k, f64::total_cmp);
    1.0 / *q
}

/// Unit facet normals from the triangles' winding (zero for a degenerate one).
fn facet_normals(mesh: &Mesh) -> Vec<Vector> {
    (0..mesh.triangles.len())
        .map(|i| {
            let [a, b, c] = mesh.triangle(i);
            (b - a)
                .cross(&(c - a))
                .try_normalize(0.0)
                .unwrap_or_else(Vector::zeros)
        })
        .collect()
}

/// The corners of the tree's triangles in leaf order, in two halves split where the
/// root's left subtree ends (all in the first for a leaf root or an empty tree); from
/// [`PARALLEL_BUILD_MIN`] triangles two threads gather them.
fn leaf_ordered(mesh: &Mesh, bvh: &Bvh) -> ([Vec<[Point; 3]>; 2], usize) {
    let nodes = bvh.nodes();
    // Down the right edge of the root's left subtree to its last leaf.
    let mut split = bvh.order().len();
    if let Some(root) = nodes.first().filter(|r| !r.is_leaf()) {
        let mut n = &nodes[root.first as usize];
        while !n.is_leaf() {
            n = &nodes[n.first as usize + 1];
        }
        split = (n.first + n.count) as usize;
    }
    let (first, second) = bvh.order().split_at(split);
    let gather = |order: &[u32]| -> Vec<[Point; 3]> {
        order.iter().map(|&t| mesh.triangle(t as usize)).collect()
    };
    let parallel = bvh.order().len() >= PARALLEL_BUILD_MIN && two_cores();
    let (a, b) = join(parallel, || gather(first), || gather(second));
    ([a, b], split)
}

/// The corners of leaf `node`'s triangles in the leaf-ordered copy (see [`Part`]'s
/// `ordered`).
#[inline]
fn leaf_slice<'a>(
    ordered: &'a [Vec<[Point; 3]>; 2],
    split: usize,
    node: &BvhNode,
) -> &'a [[Point; 3]] {
    let s = node.first as usize;
    let e = s + node.count as usize;
    if s < split {
        &ordered[0][s..e]
    } else {
        &ordered[1][s - split..e - split]
    }
}

/// The corners of the triangles at leaf positions `lo..hi` in the leaf-ordered copy
/// (across both halves where the range spans the split).
#[inline]
fn leaf_range(
    ordered: &[Vec<[Point; 3]>; 2],
    split: usize,
    lo: usize,
    hi: usize,
) -> impl Iterator<Item = &[Point; 3]> + Clone {
    let first = &ordered[0][lo.min(split)..hi.min(split)];
    let second = &ordered[1][lo.max(split) - split..hi.max(split) - split];
    first.iter().chain(second)
}

/// Source of [`Part`] ids (0 is never used).
static NEXT_PART_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

impl Part {
    /// Builds the facet normals and the BVH. The mesh must satisfy [`Mesh`]'s invariants
    /// (as the loaders guarantee); an empty mesh gives a part no query ever hits.
    pub fn new(mesh: Mesh) -> Part {
        let n = mesh.triangles.len();
        let side = || (facet_normals(&mesh), fine_density(&mesh));
        let tree = || Bvh::build_by(n, |k| mesh.triangle(k));
        // From the size where the tree's build goes parallel, the normals are computed on
        // a second thread while the tree's root is split.
        let (bvh, (normals, density)) = join(n >= PARALLEL_BUILD_MIN, tree, side);
        let (ordered, ordered_split) = leaf_ordered(&mesh, &bvh);
        let parallel = n >= PARALLEL_BUILD_MIN && two_cores();
        let disks = node_disks(
            bvh.nodes(),
            |lo, hi| leaf_range(&ordered, ordered_split, lo, hi),
            parallel,
        );
        let aabb = mesh.aabb().unwrap_or(Aabb {
            min: Point::origin(),
            max: Point::origin(),
        });
        Part {
            mesh,
            normals,
            bvh,
            ordered,
            ordered_split,
            disks,
            aabb,
            id: NEXT_PART_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            faces: None,
            density,
        }
    }

    /// [`Part::new`] keeping a STEP part's faces (`faces.triangle_face` parallel to the
    /// mesh's triangles; a table of another length is dropped).
    pub fn with_faces(mesh: Mesh, faces: Option<Arc<BrepFaces>>) -> Part {
        let n = mesh.triangles.len();
        let mut part = Part::new(mesh);
        part.faces = faces.filter(|f| f.triangle_face.len() == n);
        part
    }

    /// The B-rep faces of a part read from STEP.
    #[inline]
    pub fn faces(&self) -> Option<&BrepFaces> {
        self.faces.as_deref()
    }

    /// The mesh as given.
    #[inline]
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    /// Unit normal of triangle `tri` from its winding (counter-clockwise = front).
    ///
    /// Panics if `tri >= triangle_count()`, like slice indexing.
    #[inline]
    pub fn facet_normal(&self, tri: u32) -> Vector {
        self.normals[tri as usize]
    }

    /// Bounding box of the mesh (a point at the origin for an empty mesh).
    #[inline]
    pub fn aabb(&self) -> Aabb {
        self.aabb
    }

    /// Triangles per mm², typically (the median triangle area, inverted; 0 for an empty
    /// mesh).
    #[inline]
    pub fn density(&self) -> f64 {
        self.density
    }

    /// Number of triangles.
    #[inline]
    pub fn triangle_count(&self) -> usize {
        self.mesh.triangles.len()
    }

    /// An id unique to this built part (shared by its clones).
    #[inline]
    pub fn id(&self) -> u64 {
        self.id
    }

    /// The acceleration structure.
    #[inline]
    pub fn bvh(&self) -> &Bvh {
        &self.bvh
    }

    /// The triangles of leaf `node`: index and corners, from the leaf-ordered copy.
    #[inline]
    pub(crate) fn leaf(&self, node: &BvhNode) -> impl Iterator<Item = (u32, &[Point; 3])> {
        let s = node.first as usize;
        let e = s + node.count as usize;
        self.bvh.order()[s..e]
            .iter()
            .copied()
            .zip(leaf_slice(&self.ordered, self.ordered_split, node).iter())
    }

    /// The nodes' thick disks, parallel to [`Bvh::nodes`].
    #[inline]
    pub(crate) fn disks(&self) -> &[NodeDisk] {
        &self.disks
    }

    /// Corners of triangle `tri`.
    #[inline]
    pub(crate) fn corners(&self, tri: u32) -> [Point; 3] {
        self.mesh.triangle(tri as usize)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::shapes::{bumpy_sphere, height_field};

    /// Every leaf gives its triangles' own corners, in the tree's order, whichever half of
    /// the copy holds them.
    fn leaves_match_the_mesh(part: &Part) {
        let mut seen = 0;
        for node in part.bvh().nodes().iter().filter(|n| n.is_leaf()) {
            assert_eq!(
                part.leaf(node).map(|(t, _)| t).collect::<Vec<_>>(),
                part.bvh().leaf_triangles(node)
            );
            for (tri, corners) in part.leaf(node) {
                assert_eq!(*corners, part.mesh().triangle(tri as usize));
                seen += 1;
            }
        }
        assert_eq!(seen, part.triangle_count());
        let [a, b] = &part.ordered;
        assert_eq!(a.len() + b.len(), part.triangle_count());
        assert!(part.bvh().nodes().len() < 2 || !a.is_empty() && !b.is_empty());
    }

    #[test]
    fn leaf_corners_come_from_both_halves_of_the_ordered_copy() {
        // Small (one leaf, one thread) and past the two-thread size.
        let one = Part::new(Mesh {
            vertices: vec![
                Point::origin(),
                Point::new(1.0, 0.0, 0.0),
                Point::new(0.0, 1.0, 0.0),
                Point::new(0.0, 0.0, 1.0),
            ],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
        });
        assert_eq!(one.bvh().nodes().len(), 1);
        leaves_match_the_mesh(&one);
        leaves_match_the_mesh(&Part::new(bumpy_sphere(Point::origin(), 5.0, 0.3, 40, 30)));
        let big = height_field(230, 0.5, 2.0);
        assert!(big.triangles.len() >= PARALLEL_BUILD_MIN);
        leaves_match_the_mesh(&Part::new(big));
        leaves_match_the_mesh(&Part::new(Mesh::default()));
    }
}
