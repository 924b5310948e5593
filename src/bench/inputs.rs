//! Benchmark inputs: a coherent 1 kHz tip trajectory that slides on and near a part's
//! surface, straight path segments near it, and their CSV files (`x,y,z` and
//! `x0,y0,z0,x1,y1,z1`). Everything here is deterministic.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{bail, Context, Result};

use crate::geometry::part::Part;
use crate::geometry::query::Feature;
use crate::math::{Point, Vector};

/// Header of a point file.
pub const POINTS_HEADER: &str = "x,y,z";
/// Header of a segment file.
pub const SEGMENTS_HEADER: &str = "x0,y0,z0,x1,y1,z1";

/// Nearest surface point to `p` and the outward unit normal there (the facet normal on a
/// face, else the direction from the surface point to `p`).
fn surface_near(part: &Part, p: &Point) -> Option<(Point, Vector)> {
    let cp = part.closest_point(p, f64::INFINITY)?;
    let facet = part.facet_normal(cp.triangle);
    let n = match cp.feature {
        Feature::Face => facet,
        _ => (p - cp.point).try_normalize(1e-12).unwrap_or(facet),
    };
    Some((cp.point, n))
}

/// Any unit vector perpendicular to `n`.
fn perpendicular(n: &Vector) -> Vector {
    let other = if n.x.abs() < 0.9 {
        Vector::x()
    } else {
        Vector::y()
    };
    n.cross(&other).normalize()
}

/// Steepest surface (z of the outward normal) the trajectory walks on before it turns uphill.
const MIN_FACING_UP: f64 = 0.35;

/// `n` tip-centre positions at 1 kHz: the tip (radius `tip_radius`) walks over the surface
/// from near the top of the part at 20–120 mm/s, turning slowly and back uphill where the
/// surface gets steep (the probe is upright), lifted 3 mm off it at the start and now and
/// then, pressed 0.3 mm into it most of the time. Empty for an empty part.
pub fn sliding_trajectory(part: &Part, tip_radius: f64, n: usize) -> Vec<Point> {
    let bb = part.aabb();
    let top = Point::new(
        0.5 * (bb.min.x + bb.max.x) + 0.2 * (bb.max.x - bb.min.x),
        0.5 * (bb.min.y + bb.max.y),
        bb.max.z + 10.0,
    );
    let Some((mut q, mut normal)) = surface_near(part, &top) else {
        return Vec::new();
    };
    let mut heading = perpendicular(&normal);
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        let t = k as f64 / 1000.0;
        let speed = 20.0 + 100.0 * (0.5 + 0.5 * (t * 1.3).sin());
        let turn = 0.8 * (t * 0.7).sin() / 1000.0;
        let side = normal.cross(&heading);
        heading = (heading * turn.cos() + side * turn.sin()).normalize();
        // An upright stylus touches surfaces that face up: steer back uphill on steep ones.
        if normal.z < MIN_FACING_UP {
            let uphill = Vector::z() - normal * normal.z;
            heading = (heading + uphill * (MIN_FACING_UP - normal.z) * 0.05)
                .try_normalize(1e-12)
                .unwrap_or(heading);
        }
        let probe = q + heading * (speed / 1000.0) + normal * tip_radius;
        if let Some((q1, n1)) = surface_near(part, &probe) {
            q = q1;
            normal = n1;
        }
        heading = (heading - normal * heading.dot(&normal))
            .try_normalize(1e-9)
            .unwrap_or_else(|| perpendicular(&normal));
        // Lifted at the start (the proxy begins in free space), then pressed most of the time.
        let lift_phase = ((t * std::f64::consts::TAU / 8.0).cos() - 0.5) * 4.0;
        let lift = -0.3 + 3.3 * lift_phase.clamp(0.0, 1.0);
        out.push(q + normal * (tip_radius + lift));
    }
    out
}

/// A small deterministic generator (xorshift64*).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }

    fn direction(&mut self) -> Vector {
        loop {
            let v = Vector::new(
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
            );
            let n2 = v.norm_squared();
            if n2 > 1e-6 && n2 <= 1.0 {
                return v / n2.sqrt();
            }
        }
    }
}

/// `n` straight segments of 5–20 mm whose starts lie 1–6 mm off the surface (above random
/// triangles, along their outward normals) and which head off in random directions, so
/// some pass clear and some run into the part.
pub fn segments_near(part: &Part, tip_radius: f64, n: usize) -> Vec<(Point, Point)> {
    let count = part.triangle_count();
    if count == 0 {
        return Vec::new();
    }
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    (0..n)
        .map(|_| {
            let tri = ((rng.next() * count as f64) as usize).min(count - 1) as u32;
            let [a, b, c] = part.mesh().triangle(tri as usize);
            let centroid = Point::from((a.coords + b.coords + c.coords) / 3.0);
            let start = centroid + part.facet_normal(tri) * (tip_radius + rng.range(1.0, 6.0));
            let end = start + rng.direction() * rng.range(5.0, 20.0);
            (start, end)
        })
        .collect()
}

/// The point file: header `x,y,z`, one point a line.
pub fn points_csv(points: &[Point]) -> String {
    let mut s = String::with_capacity(points.len() * 64);
    s.push_str(POINTS_HEADER);
    s.push('\n');
    for p in points {
        let _ = writeln!(s, "{},{},{}", p.x, p.y, p.z);
    }
    s
}

/// The segment file: header `x0,y0,z0,x1,y1,z1`, one segment a line.
pub fn segments_csv(segments: &[(Point, Point)]) -> String {
    let mut s = String::with_capacity(segments.len() * 128);
    s.push_str(SEGMENTS_HEADER);
    s.push('\n');
    for (a, b) in segments {
        let _ = writeln!(s, "{},{},{},{},{},{}", a.x, a.y, a.z, b.x, b.y, b.z);
    }
    s
}

/// Rows of `columns` finite numbers under the exact `header` (spaces around fields and
/// blank lines allowed); errors name the file and line.
fn read_rows(path: &Path, header: &str, columns: usize) -> Result<Vec<Vec<f64>>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read", path.display()))?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let Some((_, first)) = lines.next() else {
        bail!(
            "{}: empty file (expected the header {header})",
            path.display()
        );
    };
    let got: String = first.chars().filter(|c| !c.is_whitespace()).collect();
    if !got.eq_ignore_ascii_case(header) {
        bail!(
            "{}: line 1: expected the header {header}, found {:?}",
            path.display(),
            first.trim()
        );
    }
    lines
        .map(|(i, line)| {
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            if fields.len() != columns {
                bail!(
                    "{}: line {}: expected {columns} numbers, found {}",
                    path.display(),
                    i + 1,
                    fields.len()
                );
            }
            fields
                .iter()
                .map(|f| match f.parse::<f64>() {
                    Ok(v) if v.is_finite() => Ok(v),
                    _ => bail!(
                        "{}: line {}: {f:?} is not a finite number",
                        path.display(),
                        i + 1
                    ),
                })
                .collect()
        })
        .collect()
}

/// Reads a point file (header `x,y,z`).
pub fn read_points(path: &Path) -> Result<Vec<Point>> {
    Ok(read_rows(path, POINTS_HEADER, 3)?
        .into_iter()
        .map(|r| Point::new(r[0], r[1], r[2]))
        .collect())
}

/// Reads a segment file (header `x0,y0,z0,x1,y1,z1`).
pub fn read_segments(path: &Path) -> Result<Vec<(Point, Point)>> {
    Ok(read_rows(path, SEGMENTS_HEADER, 6)?
        .into_iter()
        .map(|r| (Point::new(r[0], r[1], r[2]), Point::new(r[3], r[4], r[5])))
        .collect())
}

/// Writes `points.csv` and `segments.csv` for `part` into `dir` (created if missing).
pub fn write_inputs(
    part: &Part,
    dir: &Path,
    tip_radius: f64,
    points: usize,
    segments: usize,
) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create", dir.display()))?;
    let traj = sliding_trajectory(part, tip_radius, points);
    let segs = segments_near(part, tip_radius, segments);
    for (name, text) in [
        ("points.csv", points_csv(&traj)),
        ("segments.csv", segments_csv(&segs)),
    ] {
        let path = dir.join(name);
        crate::project::write_atomic(&path, text.as_bytes())
            .with_context(|| format!("{}: cannot write", path.display()))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::shapes::bumpy_sphere;

    fn part() -> Part {
        Part::new(bumpy_sphere(
            Point::new(0.0, 0.0, 50.0),
            40.0,
            0.05,
            120,
            60,
        ))
    }

    #[test]
    fn trajectory_is_coherent_and_stays_near_the_surface() {
        let part = part();
        let traj = sliding_trajectory(&part, 1.0, 3000);
        assert_eq!(traj.len(), 3000);
        let mut pressed = 0;
        let mut lifted = 0;
        for w in traj.windows(2) {
            // at most 120 mm/s plus the lift ramp: well under 1 mm a tick
            assert!((w[1] - w[0]).norm() < 0.5, "{} -> {}", w[0], w[1]);
        }
        for p in &traj {
            let d = part.closest_point(p, f64::INFINITY).unwrap().distance;
            assert!(d > 0.6 && d < 4.4, "{d}");
            pressed += usize::from(d < 0.8);
            lifted += usize::from(d > 2.0);
        }
        assert!(pressed > 1000 && lifted > 100, "{pressed} {lifted}");
    }

    #[test]
    fn csv_round_trips_exactly_and_rejects_bad_files() {
        let dir = tempfile::tempdir().unwrap();
        let part = part();
        write_inputs(&part, dir.path(), 1.0, 50, 10).unwrap();
        let pts = read_points(&dir.path().join("points.csv")).unwrap();
        assert_eq!(pts, sliding_trajectory(&part, 1.0, 50));
        let segs = read_segments(&dir.path().join("segments.csv")).unwrap();
        assert_eq!(segs, segments_near(&part, 1.0, 10));
        let bad = dir.path().join("bad.csv");
        std::fs::write(&bad, "x,y,z\n1,2,3\n1,2\n").unwrap();
        let e = read_points(&bad).unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains("expected 3"), "{e}");
        std::fs::write(&bad, "a,b,c\n").unwrap();
        assert!(read_points(&bad)
            .unwrap_err()
            .to_string()
            .contains("header"));
        std::fs::write(&bad, "x, y, z\n1,nan,3\n").unwrap();
        assert!(read_points(&bad)
            .unwrap_err()
            .to_string()
            .contains("not a finite"));
    }
}
