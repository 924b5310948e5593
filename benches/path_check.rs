//! The swept check of a 100-segment guiding path on a ≥ 500k-triangle freeform part: every
//! segment checked for the whole probe assembly (target: ≤ 20 ms for the whole path).
//! Two paths: one hugging the surface 5 mm off it (all clear: every segment is examined
//! end to end), and the same with every tenth segment cutting through the part (those
//! collide and are bisected to the first contact). The whole-path time of each is printed
//! from a separate timed pass; criterion reports the means.
//!
//! `cargo bench --bench path_check -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;
use std::sync::Arc;
use std::time::Instant;

use criterion::{criterion_group, criterion_main, Criterion};
use hvcmm::geometry::part::Part;
use hvcmm::geometry::shapes::bumpy_sphere;
use hvcmm::haptics::HapticScene;
use hvcmm::machine::{AssemblyTemplate, Catalog, HeadAngles};
use hvcmm::math::{Isometry, Point, Vector};
use hvcmm::path::check::{check_segment, SegmentKind};

const CENTER: Point = Point::new(0.0, 0.0, 120.0);
const RADIUS: f64 = 100.0;
const BUMP: f64 = 0.04;

fn scene() -> HapticScene {
    let mesh = bumpy_sphere(CENTER, RADIUS, BUMP, 800, 376);
    assert!(mesh.triangles.len() >= 500_000);
    let catalog = Catalog::bundled();
    let machine = catalog.machine(None).expect("machine");
    let assembly = AssemblyTemplate::new(
        &catalog.default_assembly(),
        HeadAngles::new(0.0, 0.0).expect("head"),
        &machine,
    );
    let part = Arc::new(Part::new(mesh));
    eprintln!("part: {} triangles", part.triangle_count());
    HapticScene::new(part, Isometry::identity(), 0.0, assembly)
}

/// 101 points on a spiral over the upper part of the blob, `offset` mm outside the surface.
fn path(offset: f64, crossing_every: Option<usize>) -> Vec<Point> {
    (0..=100)
        .map(|k| {
            let s = k as f64 / 100.0;
            let theta = 0.25 + 0.9 * s;
            let phi = 2.0 * std::f64::consts::TAU * s;
            let phi = match crossing_every {
                // Every n-th point jumps to the far side: the chords to and from it cut
                // through the part.
                Some(n) if k % n == n / 2 => phi + std::f64::consts::PI,
                _ => phi,
            };
            let dir = Vector::new(
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            );
            let r = RADIUS * (1.0 + BUMP * (5.0 * theta).sin() * (4.0 * phi).cos());
            CENTER + dir * (r + offset)
        })
        .collect()
}

fn check_path(scene: &HapticScene, pts: &[Point]) -> usize {
    pts.windows(2)
        .filter(|w| check_segment(scene, &w[0], &w[1], SegmentKind::Travel).is_some())
        .count()
}

fn bench(c: &mut Criterion) {
    let scene = scene();
    let clear = path(5.0, None);
    let crossing = path(5.0, Some(10));
    for (name, pts) in [("clear", &clear), ("10 crossing", &crossing)] {
        let runs = 20;
        let start = Instant::now();
        let mut hits = 0;
        for _ in 0..runs {
            hits = check_path(&scene, pts);
        }
        let ms = start.elapsed().as_secs_f64() * 1000.0 / runs as f64;
        eprintln!(
            "100-segment path ({name}): {hits} colliding segments, {ms:.2} ms for the whole path (target <= 20 ms)"
        );
    }
    c.bench_function("path_check_100_segments_clear", |b| {
        b.iter(|| black_box(check_path(&scene, black_box(&clear))))
    });
    c.bench_function("path_check_100_segments_10_crossing", |b| {
        b.iter(|| black_box(check_path(&scene, black_box(&crossing))))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
