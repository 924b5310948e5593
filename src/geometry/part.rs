//! A part ready for queries: its mesh, unit facet normals and BVH.
//!
//! The queries themselves live in [`crate::geometry::query`].

use super::bvh::{Bvh, BvhNode, PARALLEL_BUILD_MIN};
use super::mesh::{Aabb, Mesh};
use super::step::BrepFaces;
use crate::math::{Point, Vector};
use std::sync::Arc;

/// A part mesh with everything the servo-rate queries need, built once.
#[derive(Clone, Debug)]
pub struct Part {
    mesh: Mesh,
    normals: Vec<Vector>,
    bvh: Bvh,
    /// Triangle corners in BVH leaf order (`ordered[k]` is triangle `bvh.order()[k]`), so a
    /// leaf's triangles are read from one contiguous run of memory. Plain arrays, so the
    /// copy starts as a zeroed allocation whose halves two threads fill (see
    /// [`leaf_ordered`]).
    ordered: Vec<[[f64; 3]; 3]>,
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

/// The corners of `order`'s triangles, in that order. The copy is most of a big part's
/// memory, and first touching its pages costs more than writing them, so it is allocated
/// zeroed (pages mapped on first write) and, from [`PARALLEL_BUILD_MIN`] triangles, two
/// threads fill its two halves.
fn leaf_ordered(mesh: &Mesh, order: &[u32]) -> Vec<[[f64; 3]; 3]> {
    let mut out = vec![[[0.0; 3]; 3]; order.len()];
    let fill = |dst: &mut [[[f64; 3]; 3]], src: &[u32]| {
        for (d, &t) in dst.iter_mut().zip(src) {
            *d = mesh.triangle(t as usize).map(|p| [p.x, p.y, p.z]);
        }
    };
    let two_cores = std::thread::available_parallelism().is_ok_and(|n| n.get() > 1);
    if order.len() >= PARALLEL_BUILD_MIN && two_cores {
        let half = order.len() / 2;
        let (front, back) = out.split_at_mut(half);
        let (first, second) = order.split_at(half);
        std::thread::scope(|sc| {
            sc.spawn(|| fill(back, second));
            fill(front, first);
        });
    } else {
        fill(&mut out, order);
    }
    out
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
        let ((normals, density), bvh) = if n >= PARALLEL_BUILD_MIN {
            std::thread::scope(|sc| {
                let job = sc.spawn(side);
                let bvh = tree();
                let side = job.join().unwrap_or_else(|e| std::panic::resume_unwind(e));
                (side, bvh)
            })
        } else {
            (side(), tree())
        };
        let ordered = leaf_ordered(&mesh, bvh.order());
        let aabb = mesh.aabb().unwrap_or(Aabb {
            min: Point::origin(),
            max: Point::origin(),
        });
        Part {
            mesh,
            normals,
            bvh,
            ordered,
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
    pub(crate) fn leaf(&self, node: &BvhNode) -> impl Iterator<Item = (u32, [Point; 3])> + '_ {
        let s = node.first as usize;
        let e = s + node.count as usize;
        self.bvh.order()[s..e]
            .iter()
            .copied()
            .zip(self.ordered[s..e].iter().map(|c| c.map(Point::from)))
    }

    /// Corners of triangle `tri`.
    #[inline]
    pub(crate) fn corners(&self, tri: u32) -> [Point; 3] {
        self.mesh.triangle(tri as usize)
    }
}
