//! One servo tick on a ≥ 500k-triangle freeform part, the tip sliding on and near the
//! surface. Criterion measures the mean; the per-tick median and p99 (what the servo
//! budget is about) are printed from a separate timed pass.
//!
//! `cargo bench --bench servo_tick`

use std::hint::black_box;
use std::sync::Arc;
use std::time::Instant;

use criterion::{criterion_group, criterion_main, Criterion};
use hvcmm::device::DeviceSample;
use hvcmm::geometry::part::Part;
use hvcmm::geometry::shapes::bumpy_sphere;
use hvcmm::haptics::{HapticScene, Servo};
use hvcmm::machine::{AssemblyTemplate, Catalog, HeadAngles};
use hvcmm::math::{Isometry, Point, Vector};

const CENTER: Point = Point::new(0.0, 0.0, 120.0);
const RADIUS: f64 = 100.0;

fn scene() -> HapticScene {
    let mesh = bumpy_sphere(CENTER, RADIUS, 0.04, 800, 376);
    assert!(mesh.triangles.len() >= 500_000);
    let catalog = Catalog::bundled();
    let machine = catalog.machine(None).expect("machine");
    let assembly = AssemblyTemplate::new(
        &catalog.default_assembly(),
        HeadAngles::new(0.0, 0.0).expect("head"),
        &machine,
    );
    let built = Instant::now();
    let part = Arc::new(Part::new(mesh));
    eprintln!(
        "part: {} triangles, BVH built in {:.3} s",
        part.triangle_count(),
        built.elapsed().as_secs_f64()
    );
    HapticScene::new(part, Isometry::identity(), 0.0, assembly)
}

/// A 20 s trajectory over the upper half: sliding 0.3 mm into the surface, lifting off
/// and coming back, at 20–120 mm/s.
fn trajectory(r: f64) -> Vec<DeviceSample> {
    let mut out = Vec::with_capacity(20_000);
    let mut prev = None;
    for k in 0..20_000 {
        let t = k as f64 / 1000.0;
        let theta = 0.15 + 1.0 * (0.5 + 0.5 * (t * 0.31).sin());
        let phi = t * 0.9;
        let dir = Vector::new(
            theta.sin() * phi.cos(),
            theta.sin() * phi.sin(),
            theta.cos(),
        );
        let lift = if (t * 0.5).sin() > 0.7 { 4.0 } else { -0.3 };
        let p = CENTER
            + dir * (RADIUS * (1.0 + 0.04 * (5.0 * theta).sin() * (4.0 * phi).cos()) + r + lift);
        let v = prev.map_or(Vector::zeros(), |q: Point| (p - q) * 1000.0);
        prev = Some(p);
        out.push(DeviceSample {
            t,
            position: p,
            velocity: v,
            buttons: 0,
        });
    }
    out
}

fn percentiles(scene: &HapticScene, samples: &[DeviceSample]) {
    let mut servo = Servo::new();
    let mut times = Vec::with_capacity(samples.len() * 3);
    let mut contacts = 0usize;
    for _ in 0..3 {
        for s in samples {
            let t0 = Instant::now();
            let out = servo.tick(scene, s);
            times.push(t0.elapsed().as_nanos() as f64 / 1000.0);
            contacts += usize::from(!matches!(out.contact, hvcmm::haptics::Contact::None));
            black_box(out);
        }
    }
    times.sort_by(f64::total_cmp);
    let q = |f: f64| times[((times.len() - 1) as f64 * f) as usize];
    eprintln!(
        "servo tick over {} ticks ({} in contact): median {:.2} µs, p99 {:.2} µs, max {:.2} µs",
        times.len(),
        contacts,
        q(0.5),
        q(0.99),
        q(1.0)
    );
}

fn bench(c: &mut Criterion) {
    let scene = scene();
    let samples = trajectory(scene.assembly.tip_radius());
    percentiles(&scene, &samples);
    let mut servo = Servo::new();
    let mut i = 0usize;
    c.bench_function("servo_tick_600k", |b| {
        b.iter(|| {
            let s = &samples[i % samples.len()];
            i += 1;
            black_box(servo.tick(&scene, s))
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
