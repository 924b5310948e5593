//! The swept whole-assembly check of a 100-segment path (`path::check::check_segment` over
//! each segment, bisecting to the first contact where one collides) on the benchmark parts.
//!
//! `cargo bench --bench swept_check -- --warm-up-time 1 --measurement-time 5`

use std::hint::black_box;
use std::sync::Arc;

use criterion::{criterion_group, criterion_main, Criterion};
use hvcmm::bench::{bench_scene, inputs, parts};
use hvcmm::geometry::part::Part;
use hvcmm::path::check::{check_segment, SegmentKind};

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("swept_check_100_segments");
    group.sample_size(20);
    for (name, mesh) in parts::standard().expect("benchmark parts") {
        let part = Arc::new(Part::new(mesh));
        let scene = bench_scene(part.clone()).expect("scene");
        let segments = inputs::segments_near(&part, scene.assembly.tip_radius(), 100);
        let blocked = segments
            .iter()
            .filter(|(a, b)| check_segment(&scene, a, b, SegmentKind::Travel).is_some())
            .count();
        eprintln!("{name}: {blocked} of 100 segments collide");
        group.bench_function(name, |b| {
            b.iter(|| {
                for (a, b) in &segments {
                    black_box(check_segment(&scene, a, b, SegmentKind::Travel));
                }
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
