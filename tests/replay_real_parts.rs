//! Scripted touches on real parts from ../shared/testdata: every captured MP lies on the
//! mesh (≤ 1 µm, by brute force over all triangles), its normal is within 0.5° of the
//! touched facet's, and its OP is offset exactly along it.

mod common;

use std::fmt::Write as _;
use std::path::Path;

use common::{brute_closest, testdata, Rng};
use hvcmm::geometry::load::load_mesh;
use hvcmm::geometry::{Mesh, Units};
use hvcmm::machine::{to_parry, AssemblyTemplate, Catalog, Component, HeadAngles};
use hvcmm::math::{Isometry, Point, Vector};
use hvcmm::replay::runner::replay;
use hvcmm::replay::Script;
use parry3d_f64::query::{cast_shapes, intersection_test, ShapeCastOptions};
use parry3d_f64::shape::{Ball, TriMesh};

const TIP_RADIUS: f64 = 1.0; // the default stylus, M2-2x20

/// Whether the tip can reach `touch` (tip centre) from `high` via `above` and the whole
/// assembly is clear of the part at those three poses — judged by parry, independently of
/// HVCMM's own queries.
fn reachable(
    tm: &TriMesh,
    assembly: &AssemblyTemplate,
    high: Point,
    above: Point,
    touch: Point,
) -> bool {
    let id = Isometry::identity();
    let ball = Ball::new(TIP_RADIUS);
    let opts = ShapeCastOptions::with_max_time_of_impact(1.0);
    for (a, b) in [(high, above), (above, touch)] {
        let hit = cast_shapes(
            &Isometry::translation(a.x, a.y, a.z),
            &(b - a),
            &ball,
            &id,
            &Vector::zeros(),
            tm,
            opts,
        )
        .unwrap();
        if hit.is_some_and(|h| (b - a).norm() * (1.0 - h.time_of_impact) > 1e-3) {
            return false;
        }
    }
    [high, above, touch].iter().all(|p| {
        assembly
            .posed_at(p)
            .components()
            .iter()
            .filter(|c| c.component != Component::Tip)
            .all(|c| {
                let (iso, shape) = to_parry(c);
                !intersection_test(&iso, shape.as_ref(), &id, tm).unwrap()
            })
    })
}

/// Writes a script that touches `count` random upward-facing facets of `mesh` head-on,
/// choosing facets parry says the probe can reach.
fn touch_script(part: &Path, units: Units, mesh: &Mesh, count: usize, seed: u64) -> String {
    let bb = mesh.aabb().unwrap();
    let tm = TriMesh::new(mesh.vertices.clone(), mesh.triangles.clone()).unwrap();
    let catalog = Catalog::bundled();
    let machine = catalog.machine(None).unwrap();
    let assembly =
        AssemblyTemplate::new(&catalog.default_assembly(), HeadAngles::default(), &machine);
    let safe = bb.max.z + 40.0;
    let mut rng = Rng(seed);
    let mut steps = String::new();
    let mut start = None;
    let mut made = 0;
    let min_area = 1.0; // mm²: big enough for a face-interior contact of the r = 1 mm tip, mostly
    for _ in 0..100_000 {
        if made == count {
            break;
        }
        let i = (rng.next_u64() % mesh.triangles.len() as u64) as usize;
        let [a, b, c] = mesh.triangle(i);
        let cross = (b - a).cross(&(c - a));
        if cross.norm() / 2.0 < min_area {
            continue;
        }
        let n = cross.normalize();
        if n.z < 0.3 {
            continue;
        }
        let centroid = Point::from((a.coords + b.coords + c.coords) / 3.0);
        let above = centroid + n * (TIP_RADIUS + 8.0);
        let press = centroid + n * (TIP_RADIUS - 0.4);
        let high = Point::new(above.x, above.y, safe);
        if !reachable(&tm, &assembly, high, above, centroid + n * TIP_RADIUS) {
            continue;
        }
        start.get_or_insert(high);
        let p = |q: Point| format!("({:.9}, {:.9}, {:.9})", q.x, q.y, q.z);
        let _ = writeln!(
            steps,
            "Move(to: {h}, speed: 300.0), Move(to: {a}, speed: 200.0), Move(to: {p}, speed: 20.0), Hold(ms: 30), Click, Move(to: {a}, speed: 100.0), Move(to: {h}, speed: 300.0),",
            h = p(high),
            a = p(above),
            p = p(press)
        );
        made += 1;
    }
    let s = start.unwrap();
    format!(
        "Script(part: {:?}, units: {:?}, start: ({}, {}, {}), steps: [\n{}])",
        part.display().to_string(),
        units.name(),
        s.x,
        s.y,
        s.z,
        steps
    )
}

fn check_part(rel: &str, units: Units, count: usize) {
    let Some(path) = testdata(rel) else { return };
    let mesh = load_mesh(&path, units).unwrap().mesh;
    let text = touch_script(&path, units, &mesh, count, 7 + count as u64);
    let script_path = std::env::temp_dir().join("hvcmm_touch_script.ron");
    let script = Script::parse(&text, &script_path).unwrap();
    let (plan, _trace, report) = replay(&script, &script_path).unwrap();
    assert!(
        plan.points.len() * 10 >= count * 9,
        "{rel}: only {} of {count} touches captured: {:?}",
        plan.points.len(),
        report.refusals
    );
    let mut interior = 0;
    for (k, mp) in plan.points.iter().enumerate() {
        let (d, tri, bary) = brute_closest(&mesh, &mp.point);
        assert!(d <= 1e-6, "{rel} MP{}: {d} mm from the surface", k + 1);
        assert!((mp.normal.norm() - 1.0).abs() < 1e-12);
        let expected = mp.point + mp.normal * plan.approach;
        assert!(
            (mp.offset_point - expected).norm() < 1e-9,
            "{rel} MP{}: OP not offset",
            k + 1
        );
        if bary.iter().all(|&w| w > 1e-6) {
            interior += 1;
            let facet: Vector = mesh.facet_normal(tri).unwrap();
            let angle = mp.normal.dot(&facet).abs().min(1.0).acos().to_degrees();
            assert!(
                angle <= 0.5,
                "{rel} MP{}: normal {angle}° off its facet",
                k + 1
            );
        }
    }
    assert!(
        interior * 10 >= plan.points.len() * 7,
        "{rel}: {interior} interior contacts of {}",
        plan.points.len()
    );
}

#[test]
fn nist_simple_part() {
    check_part("nist/ipp_simple.stl", Units::Mm, 20);
}

#[test]
fn rear_case_housing() {
    check_part("parts/rear_case.stl", Units::Mm, 20);
}

#[test]
fn feature_block_in_inches() {
    check_part("parts/featuretype.stl", Units::In, 15);
}
