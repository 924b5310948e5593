//! `hvcmm bench`: per-query timings against one part, in the shapes of issue 6, so that a
//! peer's benchmark on the same point and segment files is one run apart.
//!
//! The part is loaded and built once (timed: `load_s`, `build_s`); then every query kind
//! runs over every point (or segment) in file order, each call timed on its own, and the
//! JSON report gives count, median and p99 µs per kind plus the peak resident memory.
//! The `tick` kind is the real [`Servo::tick`] along the points at 1 kHz, on a scene with
//! the part (identity pose) resting on the table and the bundled default probe upright.

pub mod inputs;
pub mod parts;
pub mod probe;
pub mod stats;
pub mod tail;

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use anyhow::{bail, Context, Result};

use crate::device::DeviceSample;
use crate::geometry::load::load_mesh;
use crate::geometry::part::Part;
use crate::geometry::query::NearStats;
use crate::geometry::Units;
use crate::haptics::{Contact, HapticScene, Servo};
use crate::machine::{AssemblyTemplate, Catalog, HeadAngles};
use crate::math::{Isometry, Point, Vector};
use probe::ProbeQueries;
use stats::{peak_rss_mb, time_each, Timing};

/// What to benchmark.
#[derive(Clone, Debug)]
pub struct BenchConfig {
    pub part: PathBuf,
    pub points: PathBuf,
    pub segments: Option<PathBuf>,
    pub units: Units,
    /// Times the tick pass runs over the points, each from a fresh servo (more ticks for
    /// the p99 and for a profiler; the other query kinds run once).
    pub repeat: usize,
    /// Stop after the load and the build (no query is timed).
    pub load_only: bool,
}

/// The figures of one run.
#[derive(Clone, Debug, Default)]
pub struct BenchReport {
    pub triangles: usize,
    pub closest_point: Timing,
    /// The closest point answered from a neighbourhood kept along the points.
    pub closest_point_coherent: Timing,
    /// What that neighbourhood did.
    pub coherent_near: NearStats,
    pub tip_distance: Timing,
    pub shaft_distance: Timing,
    pub probe_collide: Timing,
    /// `None` without a segment file.
    pub segment_clear: Option<Timing>,
    pub segment_toi: Option<Timing>,
    pub tick: Timing,
    /// What the servo's neighbourhood cache did along the ticks.
    pub near: NearStats,
    /// The ticks by band of their time, with what the cache did in each ([`tail`]).
    pub tick_tail: Vec<tail::TailBand>,
    pub load_s: f64,
    pub build_s: f64,
    /// The part's tree: its SAH cost ([`crate::geometry::bvh::Bvh::sah_cost`]) and depth.
    pub bvh_sah: f64,
    pub bvh_depth: u32,
    pub peak_rss_mb: f64,
    /// Points at which the probe collides, segments that are not clear, ticks in contact.
    pub colliding_points: usize,
    pub blocked_segments: usize,
    pub contact_ticks: usize,
}

impl BenchReport {
    /// The report as one JSON object (issue 6's shape).
    pub fn to_json(&self) -> String {
        let opt = |t: &Option<Timing>| t.map_or_else(|| "null".to_string(), |t| t.to_json());
        format!(
            "{{\"closest_point\": {}, \"closest_point_coherent\": {}, \"coherent_near\": {}, \
             \"tip_distance\": {}, \"shaft_distance\": {}, \
             \"probe_collide\": {}, \"segment_clear\": {}, \"segment_toi\": {}, \"tick\": {}, \
             \"tick_near\": {}, \"tick_tail\": {}, \"load_s\": {:.4}, \"build_s\": {:.4}, \"bvh_sah\": {:.3}, \"bvh_depth\": {}, \
             \"peak_rss_mb\": {:.1}, \
             \"triangles\": {}}}",
            self.closest_point.to_json(),
            self.closest_point_coherent.to_json(),
            near_json(&self.coherent_near, self.closest_point_coherent.n),
            self.tip_distance.to_json(),
            self.shaft_distance.to_json(),
            self.probe_collide.to_json(),
            opt(&self.segment_clear),
            opt(&self.segment_toi),
            self.tick.to_json(),
            near_json(&self.near, self.tick.n),
            tail::to_json(&self.tick_tail),
            self.load_s,
            self.build_s,
            self.bvh_sah,
            self.bvh_depth,
            self.peak_rss_mb,
            self.triangles,
        )
    }
}

/// A neighbourhood's counts per 1000 ticks (or queries), as JSON: `ensures` (calls), `refills`,
/// `uncovered` (refills after which the tip's reach was still not covered), and the
/// queries answered by the cached triangles (`scanned`), the listed subtrees
/// (`subtrees`) or the whole tree (`tree`; `tree_long`: of those, the ones reaching
/// farther than the neighbourhood's radius), and the sweeps the touch list of the last
/// contact answered (`touched`).
pub fn near_json(s: &NearStats, ticks: usize) -> String {
    let per = |n: u64| 1000.0 * n as f64 / ticks.max(1) as f64;
    format!(
        "{{\"per_1000_ticks\": {{\"ensures\": {:.1}, \"refills\": {:.1}, \"uncovered\": {:.1}, \
         \"scanned\": {:.1}, \"subtrees\": {:.1}, \"tree\": {:.1}, \"tree_long\": {:.1}, \
         \"touched\": {:.1}}}}}",
        per(s.ensures),
        per(s.refills),
        per(s.uncovered),
        per(s.scanned),
        per(s.subtrees),
        per(s.tree),
        per(s.tree_long),
        per(s.touched)
    )
}

/// The scene `tick` runs on: `part` with the identity pose, resting on the table, the
/// bundled default probe at head angles A0 B0 (stylus along +z).
pub fn bench_scene(part: Arc<Part>) -> Result<HapticScene> {
    let catalog = Catalog::bundled();
    let machine = catalog.machine(None).context("bundled machine")?;
    let head = HeadAngles::new(0.0, 0.0).map_err(anyhow::Error::msg)?;
    let assembly = AssemblyTemplate::new(&catalog.default_assembly(), head, &machine);
    let table = part.aabb().min.z;
    Ok(HapticScene::new(
        part,
        Isometry::identity(),
        table,
        assembly,
    ))
}

/// 1 kHz device samples through `points` (velocity by finite differences).
pub fn samples_along(points: &[Point]) -> Vec<DeviceSample> {
    let mut prev: Option<Point> = None;
    points
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let velocity = prev.map_or_else(Vector::zeros, |q| (p - q) * 1000.0);
            prev = Some(*p);
            DeviceSample {
                t: k as f64 / 1000.0,
                position: *p,
                velocity,
                buttons: 0,
            }
        })
        .collect()
}

/// Loads the part and the inputs, and times every query kind.
pub fn run(config: &BenchConfig) -> Result<BenchReport> {
    let points = inputs::read_points(&config.points)?;
    if points.is_empty() {
        bail!("{}: no points", config.points.display());
    }
    let segments = match &config.segments {
        Some(p) => Some(inputs::read_segments(p)?),
        None => None,
    };
    let t0 = Instant::now();
    let loaded = load_mesh(&config.part, config.units)?;
    let load_s = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let part = Arc::new(Part::new(loaded.mesh));
    let build_s = t0.elapsed().as_secs_f64();
    let mut report = BenchReport {
        triangles: part.triangle_count(),
        load_s,
        build_s,
        bvh_sah: part.bvh().sah_cost(),
        bvh_depth: part.bvh().depth(),
        ..BenchReport::default()
    };
    if config.load_only {
        report.peak_rss_mb = peak_rss_mb().unwrap_or(f64::NAN);
        return Ok(report);
    }
    time_queries(&part, &points, segments.as_deref(), &mut report);
    let scene = bench_scene(part.clone())?;
    let samples = samples_along(&points);
    let ticks = samples.len() * config.repeat.max(1);
    let mut ns = Vec::with_capacity(ticks);
    let mut counts = Vec::with_capacity(ticks);
    let mut contacts = 0usize;
    for _ in 0..config.repeat.max(1) {
        let mut servo = Servo::new();
        let mut before = servo.near_stats();
        for s in &samples {
            let t0 = Instant::now();
            let out = std::hint::black_box(servo.tick(&scene, s));
            ns.push(t0.elapsed().as_nanos() as u64);
            let after = servo.near_stats();
            counts.push(tail::delta(&before, &after));
            before = after;
            contacts += usize::from(!matches!(out.contact, Contact::None));
        }
        report.near = report.near.plus(&servo.near_stats());
    }
    report.tick_tail = tail::bands(&ns, &counts);
    report.tick = Timing::from_nanos(ns);
    report.contact_ticks = contacts;
    report.peak_rss_mb = peak_rss_mb().unwrap_or(f64::NAN);
    Ok(report)
}

/// Times the geometric query kinds (all but `tick`) into `report`.
pub fn time_queries(
    part: &Part,
    points: &[Point],
    segments: Option<&[(Point, Point)]>,
    report: &mut BenchReport,
) {
    let mut q = ProbeQueries::new(part);
    report.closest_point = time_each(points, |p| q.closest_point(p)).0;
    report.closest_point_coherent = time_each(points, |p| q.closest_point_coherent(p)).0;
    report.coherent_near = q.coherent_stats();
    report.tip_distance = time_each(points, |p| q.tip_distance(p)).0;
    report.shaft_distance = time_each(points, |p| q.shaft_distance(p)).0;
    let (t, hits) = time_each(points, |p| f64::from(u8::from(q.probe_collide(p))));
    report.probe_collide = t;
    report.colliding_points = hits as usize;
    if let Some(segs) = segments {
        let (t, clear) = time_each(segs, |(a, b)| f64::from(u8::from(q.segment_clear(a, b))));
        report.segment_clear = Some(t);
        report.blocked_segments = segs.len() - clear as usize;
        let (t, _) = time_each(segs, |(a, b)| q.segment_toi(a, b).unwrap_or(-1.0));
        report.segment_toi = Some(t);
    }
}

/// `hvcmm bench`: runs, prints the JSON (and writes it to `json` if given), with a short
/// human summary on stderr.
pub fn cli_bench(config: BenchConfig, json: Option<&std::path::Path>) -> Result<()> {
    let report = run(&config)?;
    let text = report.to_json();
    println!("{text}");
    if let Some(path) = json {
        crate::project::write_atomic(path, format!("{text}\n").as_bytes())
            .with_context(|| format!("{}: cannot write", path.display()))?;
    }
    eprintln!(
        "{} triangles; probe collides at {} of {} points; {} segment(s) blocked; {} ticks in contact",
        report.triangles,
        report.colliding_points,
        report.probe_collide.n,
        report.blocked_segments,
        report.contact_ticks
    );
    Ok(())
}

/// `hvcmm bench-inputs`: writes `points.csv` and `segments.csv` for `part` into `out`.
pub fn cli_inputs(
    part: &std::path::Path,
    units: Units,
    out: &std::path::Path,
    points: usize,
    segments: usize,
) -> Result<()> {
    let p = Part::new(load_mesh(part, units)?.mesh);
    inputs::write_inputs(&p, out, probe::TIP_RADIUS, points, segments)?;
    println!(
        "wrote {0}/points.csv ({points} points) and {0}/segments.csv ({segments} segments)",
        out.display()
    );
    Ok(())
}

/// `hvcmm bench-parts`: writes each standard benchmark part as a binary STL
/// (`DIR/NAME.stl`) with its inputs (`DIR/NAME/points.csv`, `DIR/NAME/segments.csv`).
pub fn cli_parts(out: &std::path::Path, points: usize, segments: usize) -> Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("{}: cannot create", out.display()))?;
    for (name, mesh) in parts::standard()? {
        let stl = out.join(format!("{name}.stl"));
        crate::project::write_atomic(&stl, &crate::geometry::stl_write::binary_stl(&mesh))
            .with_context(|| format!("{}: cannot write", stl.display()))?;
        let part = Part::new(load_mesh(&stl, Units::Mm)?.mesh);
        inputs::write_inputs(&part, &out.join(name), probe::TIP_RADIUS, points, segments)?;
        println!(
            "wrote {} ({} triangles) and its inputs",
            stl.display(),
            part.triangle_count()
        );
    }
    Ok(())
}
