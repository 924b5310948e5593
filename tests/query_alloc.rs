//! The servo-rate queries must not touch the heap: count allocations made by this thread
//! while they run.

use hvcmm::geometry::part::Part;
use hvcmm::geometry::Mesh;
use hvcmm::math::{Isometry, Point, Vector};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

fn bump() {
    let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        bump();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        bump();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        bump();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCS.with(|c| c.get())
}

/// A wavy sheet of `n × n` quads, enough triangles for a multi-level BVH.
fn sheet(n: usize) -> Mesh {
    let mut m = Mesh::default();
    for i in 0..=n {
        for j in 0..=n {
            let (x, y) = (i as f64, j as f64);
            m.vertices
                .push(Point::new(x, y, (x * 0.3).sin() + (y * 0.2).cos()));
        }
    }
    let id = |i: usize, j: usize| (i * (n + 1) + j) as u32;
    for i in 0..n {
        for j in 0..n {
            m.triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            m.triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    m
}

#[test]
fn queries_do_not_allocate() {
    let part = Part::new(sheet(60));
    let before = allocations();
    let mut hits = [0usize; 6];
    for k in 0..500 {
        let f = k as f64 * 0.37;
        let p = Point::new(f % 60.0, (f * 1.7) % 60.0, (f * 0.9) % 6.0 - 2.0);
        let d = Vector::new(f.sin(), f.cos(), -1.0) * 2.0;
        let pose = Isometry::new(p.coords, Vector::new(f, 0.5 * f, 0.1));
        let found = [
            part.closest_point(&p, f64::INFINITY).is_some(),
            part.closest_point(&p, 0.5).is_some(),
            part.cast_sphere(&p, &d, 0.5).is_some(),
            part.intersects_ball(&p, 0.8).is_some(),
            part.intersects_capsule(&p, &(p + d), 0.3).is_some(),
            part.intersects_cuboid(&pose, &Vector::new(0.5, 1.0, 0.2))
                .is_some(),
        ];
        for (h, f) in hits.iter_mut().zip(found) {
            *h += f as usize;
        }
    }
    let after = allocations();
    // The unbounded closest point always finds one; every other query must both hit and
    // miss sometimes, or this proves little.
    assert_eq!(hits[0], 500);
    assert!(hits[1..].iter().all(|&h| h > 20 && h < 500), "{hits:?}");
    assert_eq!(
        after - before,
        0,
        "queries allocated {} times",
        after - before
    );
}

#[test]
fn counter_sees_allocations() {
    let before = allocations();
    let v: Vec<u64> = std::hint::black_box((0..100).collect());
    assert!(allocations() > before);
    drop(v);
}
