//! Binary STL load (parse, vertex merging, checks) plus `Part::new` (normals, BVH) of the
//! benchmark parts, from a temporary file. Peak memory is reported by `hvcmm bench`.
//!
//! `cargo bench --bench part_load -- --warm-up-time 1 --measurement-time 5`

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use hvcmm::bench::parts;
use hvcmm::geometry::load::load_mesh;
use hvcmm::geometry::part::Part;
use hvcmm::geometry::stl_write::binary_stl;
use hvcmm::geometry::Units;

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut group = c.benchmark_group("stl_load_and_build");
    group.sample_size(10);
    for (name, mesh) in parts::standard().expect("benchmark parts") {
        let path = dir.path().join(format!("{name}.stl"));
        std::fs::write(&path, binary_stl(&mesh)).expect("write STL");
        drop(mesh);
        group.bench_function(name, |b| {
            b.iter(|| {
                let loaded = load_mesh(&path, Units::Mm).expect("load");
                black_box(Part::new(loaded.mesh))
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
