//! Build and query timings on a large mesh (ignored by default; run with
//! `cargo test --lib tests_perf -- --ignored --nocapture`).

use super::test_support::*;
use crate::geometry::part::Part;
use crate::math::Point;
use std::time::Instant;

#[test]
#[ignore]
fn timings_on_a_large_mesh() {
    let mut rng = Rng::new(1);
    // ≈ 200k triangles on a bumpy ball of radius ≈ 80 mm (edges ≈ 2.5 mm); set
    // HVCMM_PERF_RINGS=708 for ≈ 1M (edges ≈ 1 mm).
    let rings = std::env::var("HVCMM_PERF_RINGS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(317);
    let mut mesh = bumpy_sphere(&mut rng, rings, rings);
    for v in &mut mesh.vertices {
        *v = Point::from(v.coords * 10.0);
    }
    let n = mesh.triangles.len();
    let corners: Vec<_> = (0..n).map(|i| mesh.triangle(i)).collect();
    let t = Instant::now();
    let bvh = crate::geometry::bvh::Bvh::build(&corners);
    println!(
        "Bvh::build alone {:.3} s ({} nodes)",
        t.elapsed().as_secs_f64(),
        bvh.nodes().len()
    );
    let t = Instant::now();
    let part = Part::new(mesh);
    let build = t.elapsed();
    println!(
        "{n} triangles: Part::new {:.3} s, {} nodes, depth {}",
        build.as_secs_f64(),
        part.bvh().nodes().len(),
        part.bvh().depth()
    );
    let queries = 20_000;
    // Servo-like queries: within 3 mm of the surface.
    let pts: Vec<_> = (0..queries)
        .map(|_| {
            let t = part.mesh().triangle((rng.next_u64() % n as u64) as usize);
            Point::from((t[0].coords + t[1].coords + t[2].coords) / 3.0)
                + rng.direction() * rng.range(0.0, 3.0)
        })
        .collect();
    let dirs: Vec<_> = (0..queries).map(|_| rng.direction()).collect();
    let t = Instant::now();
    let mut found = 0;
    for p in &pts {
        found += part.closest_point(p, f64::INFINITY).is_some() as usize;
    }
    let cp = t.elapsed().as_secs_f64() / queries as f64;
    let t = Instant::now();
    for (p, d) in pts.iter().zip(&dirs) {
        found += part.cast_sphere(p, &(d * 1.0), 1.0).is_some() as usize;
    }
    let cs = t.elapsed().as_secs_f64() / queries as f64;
    println!(
        "closest_point {:.2} µs, cast_sphere (1 mm) {:.2} µs; {found}",
        cp * 1e6,
        cs * 1e6
    );
    assert!(found >= queries);
}
