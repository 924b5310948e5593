//! `hvcmm bench` end to end on a small generated part, and its probe queries against
//! brute-force references over every triangle.

use hvcmm::bench::probe::{ProbeQueries, SHAFT_RADIUS, SHAFT_SPAN, TIP_RADIUS, TOI_TOLERANCE};
use hvcmm::bench::{inputs, parts, run, BenchConfig};
use hvcmm::geometry::part::Part;
use hvcmm::geometry::query::triangle::{
    closest_point_on_triangle, segment_triangle_distance_squared,
};
use hvcmm::geometry::stl_write::binary_stl;
use hvcmm::geometry::Units;
use hvcmm::math::{Point, Vector};

fn shaft(p: &Point) -> (Point, Point) {
    (
        p + Vector::z() * SHAFT_SPAN.0,
        p + Vector::z() * SHAFT_SPAN.1,
    )
}

fn brute_point(part: &Part, p: &Point) -> f64 {
    (0..part.triangle_count())
        .map(|i| (p - closest_point_on_triangle(p, &part.mesh().triangle(i)).0).norm())
        .fold(f64::INFINITY, f64::min)
}

fn brute_shaft(part: &Part, p: &Point) -> f64 {
    let (a, b) = shaft(p);
    (0..part.triangle_count())
        .map(|i| segment_triangle_distance_squared(&a, &b, &part.mesh().triangle(i)).sqrt())
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn probe_queries_match_brute_force_along_the_generated_inputs() {
    let part = Part::new(parts::freeform(4000));
    let points = inputs::sliding_trajectory(&part, TIP_RADIUS, 1500);
    let mut q = ProbeQueries::new(&part);
    for p in points.iter().step_by(7) {
        let d = brute_point(&part, p);
        assert!((q.closest_point(p) - d).abs() < 1e-12);
        assert!((q.tip_distance(p) - (d - TIP_RADIUS).max(0.0)).abs() < 1e-12);
        let s = brute_shaft(&part, p);
        assert!((q.shaft_distance(p) - (s - SHAFT_RADIUS).max(0.0)).abs() < 1e-12);
    }
    let segs = inputs::segments_near(&part, TIP_RADIUS, 100);
    let mut blocked = 0;
    for (a, b) in &segs {
        let clear = q.segment_clear(a, b);
        let toi = q.segment_toi(a, b);
        assert_eq!(clear, toi.is_none(), "{a} {b}");
        if let Some(t) = toi {
            blocked += 1;
            // clear just before the contact (sampled), touching at it
            let at = a + (b - a) * t;
            assert!(brute_shaft(&part, &at) - SHAFT_RADIUS <= TOI_TOLERANCE + 1e-6);
            for k in 0..20 {
                if t == 0.0 {
                    break;
                }
                let p = a + (b - a) * (t * k as f64 / 20.0);
                assert!(brute_shaft(&part, &p) - SHAFT_RADIUS > -1e-9, "{t}");
            }
        }
    }
    assert!(blocked > 10 && blocked < 95, "{blocked}");
}

#[test]
fn bench_run_reports_every_kind() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = parts::freeform(2000);
    let stl = dir.path().join("part.stl");
    std::fs::write(&stl, binary_stl(&mesh)).unwrap();
    let part = Part::new(mesh);
    inputs::write_inputs(&part, dir.path(), TIP_RADIUS, 2500, 20).unwrap();
    let config = BenchConfig {
        part: stl,
        points: dir.path().join("points.csv"),
        segments: Some(dir.path().join("segments.csv")),
        units: Units::Mm,
        repeat: 1,
        load_only: false,
    };
    let r = run(&config).unwrap();
    for t in [
        r.closest_point,
        r.tip_distance,
        r.shaft_distance,
        r.probe_collide,
        r.tick,
    ] {
        assert_eq!(t.n, 2500);
        assert!(t.median_us > 0.0 && t.p99_us >= t.median_us);
    }
    assert_eq!(r.segment_clear.unwrap().n, 20);
    assert_eq!(r.segment_toi.unwrap().n, 20);
    assert!(r.contact_ticks > 100, "{}", r.contact_ticks);
    let json = r.to_json();
    for key in [
        "\"closest_point\": {\"n\": 2500",
        "\"tip_distance\"",
        "\"shaft_distance\"",
        "\"probe_collide\"",
        "\"segment_clear\": {\"n\": 20",
        "\"segment_toi\"",
        "\"tick\"",
        "\"load_s\"",
        "\"build_s\"",
        "\"peak_rss_mb\"",
        "\"tick_tail\": {\"p0_50\": {\"ticks\": 1250, \"mean_us\": ",
        "\"p99_100\": {\"ticks\": 25, ",
    ] {
        assert!(json.contains(key), "{key} missing in {json}");
    }
    // The tail's bands hold every tick, slower band by band; what the cache did in them
    // adds up to its counts over the pass.
    let tail = &r.tick_tail;
    assert_eq!(tail.iter().map(|b| b.ticks).sum::<usize>(), 2500);
    assert!(tail.windows(2).all(|w| w[0].mean_us <= w[1].mean_us));
    let total = |k: usize| {
        tail.iter()
            .map(|b| b.per_tick[k] * b.ticks as f64)
            .sum::<f64>()
    };
    assert!((total(0) - r.near.refills as f64).abs() < 1e-6);
    assert!((total(1) - r.near.scanned as f64).abs() < 1e-6);
    assert!((total(3) - r.near.tree as f64).abs() < 1e-6);
    assert!((total(4) - r.near.touched as f64).abs() < 1e-6);
    // Repeated, the tick pass runs from a fresh servo each time: the same contacts, twice
    // the ticks and the cache's counts.
    let twice = run(&BenchConfig {
        repeat: 2,
        ..config.clone()
    })
    .unwrap();
    assert_eq!(twice.tick.n, 5000);
    assert_eq!(twice.contact_ticks, 2 * r.contact_ticks);
    assert_eq!(twice.near.ensures, 2 * r.near.ensures);
    assert_eq!(twice.near.refills, 2 * r.near.refills);
    let bad = BenchConfig {
        points: dir.path().join("missing.csv"),
        ..config.clone()
    };
    assert!(run(&bad).unwrap_err().to_string().contains("missing.csv"));
    // --load-only: the part is loaded and built, no query timed.
    let only = run(&BenchConfig {
        load_only: true,
        ..config
    })
    .unwrap();
    assert_eq!(only.triangles, r.triangles);
    assert!(only.load_s > 0.0 && only.build_s > 0.0);
    assert_eq!((only.closest_point.n, only.tick.n), (0, 0));
}
