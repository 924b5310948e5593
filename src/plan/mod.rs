//! The inspection plan: the part and probe it was made for, the approach distance and the
//! ordered measuring points (MP) with their offset points (OP). The OPs in sequence form
//! the guiding path; MPs, OPs and the lines between them are the "magnetic" snap targets
//! of the editor.

pub mod capture;

use crate::geometry::{pose::PartPose, Units};
use crate::machine::HeadAngles;
use crate::math::{tuple3, Point, Vector};
use serde::{Deserialize, Serialize};

/// Version of the plan file format written by this build.
pub const PLAN_FORMAT_VERSION: u32 = 1;

/// One measuring point: the touched surface point, its outward normal and the offset point
/// from which the probe approaches it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeasuringPoint {
    /// The point on the part surface, part frame, mm.
    #[serde(with = "tuple3")]
    pub point: Point,
    /// Outward unit surface normal at `point`, part frame.
    #[serde(with = "tuple3")]
    pub normal: Vector,
    /// `point + approach · normal`: the tip-centre position at the start of the approach.
    #[serde(with = "tuple3")]
    pub offset_point: Point,
}

/// The part a plan was made on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartRef {
    /// Path of the part file (as the operator gave it; relative paths are relative to the
    /// plan file's folder).
    pub path: String,
    /// Units the part file is written in.
    pub units: Units,
    /// The part's pose on the table.
    #[serde(default)]
    pub pose: PartPose,
}

/// The probe configuration a plan was made with.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeRef {
    /// Probe body name (catalog key), e.g. "TP20".
    pub probe: String,
    /// Stylus name (catalog key).
    pub stylus: String,
    /// Extension name (catalog key), if one is fitted.
    #[serde(default)]
    pub extension: Option<String>,
    /// Head indexing angles.
    #[serde(default)]
    pub head: HeadAngles,
    /// Tip ball diameter, mm.
    pub tip_diameter: f64,
    /// Stylus length (probe body to tip centre), mm; 0 when unknown.
    #[serde(default)]
    pub stylus_length: f64,
}

/// An inspection plan.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plan {
    /// File format version, [`PLAN_FORMAT_VERSION`] for plans this build writes.
    pub version: u32,
    /// Plan name (becomes the DMIS program name).
    pub name: String,
    pub part: PartRef,
    pub probe: ProbeRef,
    /// Approach (and retract) distance along the surface normal, mm.
    pub approach: f64,
    /// Measuring points in measuring order.
    #[serde(default)]
    pub points: Vec<MeasuringPoint>,
}

/// Why a measuring point could not be added.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    #[error("the surface normal ({0}, {1}, {2}) has no direction (zero length or not a number)")]
    BadNormal(f64, f64, f64),
    #[error("the measuring point ({0}, {1}, {2}) has a coordinate that is not a finite number")]
    BadPoint(f64, f64, f64),
    #[error("the approach distance {0} mm must be a positive finite number")]
    BadApproach(f64),
}

impl Plan {
    /// An empty plan of the current format version.
    pub fn new(name: &str, part: PartRef, probe: ProbeRef, approach: f64) -> Plan {
        Plan {
            version: PLAN_FORMAT_VERSION,
            name: name.to_string(),
            part,
            probe,
            approach,
            points: Vec::new(),
        }
    }

    /// Appends a measuring point: normalises `normal`, computes the offset point
    /// `point + approach · n` and returns the point's 1-based sequence number.
    pub fn add_measuring_point(
        &mut self,
        point: Point,
        normal: Vector,
    ) -> Result<usize, PlanError> {
        if !(self.approach.is_finite() && self.approach > 0.0) {
            return Err(PlanError::BadApproach(self.approach));
        }
        if !point.coords.iter().all(|c| c.is_finite()) {
            return Err(PlanError::BadPoint(point.x, point.y, point.z));
        }
        let len = normal.norm();
        if !(len.is_finite() && len > 1e-12) {
            return Err(PlanError::BadNormal(normal.x, normal.y, normal.z));
        }
        let n = normal / len;
        self.points.push(MeasuringPoint {
            point,
            normal: n,
            offset_point: point + n * self.approach,
        });
        Ok(self.points.len())
    }

    /// Removes the measuring point with 1-based sequence number `seq` (the later points
    /// move up one place); `None` if there is no such point.
    pub fn remove_measuring_point(&mut self, seq: usize) -> Option<MeasuringPoint> {
        if seq == 0 || seq > self.points.len() {
            return None;
        }
        Some(self.points.remove(seq - 1))
    }

    /// The guiding path: the offset points in measuring order.
    pub fn guiding_path(&self) -> Vec<Point> {
        self.points.iter().map(|p| p.offset_point).collect()
    }

    /// Every measuring point and offset point (MP1, OP1, MP2, OP2, ...).
    pub fn magnetic_points(&self) -> Vec<Point> {
        self.points
            .iter()
            .flat_map(|p| [p.point, p.offset_point])
            .collect()
    }

    /// Every MP–OP line (in sequence), then every guiding-path segment OP_i–OP_{i+1}.
    pub fn magnetic_lines(&self) -> Vec<(Point, Point)> {
        let approach = self.points.iter().map(|p| (p.point, p.offset_point));
        let guiding = self
            .points
            .windows(2)
            .map(|w| (w[0].offset_point, w[1].offset_point));
        approach.chain(guiding).collect()
    }
}

/// The label of the measuring point with 1-based sequence number `seq`: "MP001".
pub fn label(seq: usize) -> String {
    format!("MP{seq:03}")
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Small deterministic xorshift generator for randomised tests.
    pub(crate) struct Rng(u64);
    impl Rng {
        pub(crate) fn new(seed: u64) -> Rng {
            Rng(seed.max(1))
        }
        /// Uniform in [lo, hi).
        pub(crate) fn range(&mut self, lo: f64, hi: f64) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
        }
    }

    pub(crate) fn sample_plan(approach: f64) -> Plan {
        Plan::new(
            "Bracket check",
            PartRef {
                path: "parts/bracket.stl".into(),
                units: Units::In,
                pose: PartPose {
                    translation: Vector::new(1.5, -2.0, 0.0),
                    rotation: Vector::new(0.0, 0.0, 90.0),
                },
            },
            ProbeRef {
                probe: "TP20".into(),
                stylus: "M2 20mm ruby 2mm".into(),
                extension: Some("EM1 50mm".into()),
                head: HeadAngles { a: 45.0, b: -90.0 },
                tip_diameter: 2.0,
                stylus_length: 20.0,
            },
            approach,
        )
    }

    #[test]
    fn offset_point_is_approach_along_the_unit_normal() {
        let mut rng = Rng::new(0x5eed);
        for _ in 0..500 {
            let approach = rng.range(0.1, 50.0);
            let mut plan = sample_plan(approach);
            let p = Point::new(
                rng.range(-500.0, 500.0),
                rng.range(-500.0, 500.0),
                rng.range(-500.0, 500.0),
            );
            let n = Vector::new(
                rng.range(-3.0, 3.0),
                rng.range(-3.0, 3.0),
                rng.range(-3.0, 3.0),
            );
            plan.add_measuring_point(p, n).unwrap();
            let mp = &plan.points[0];
            assert_eq!(mp.point, p);
            assert!((mp.normal.norm() - 1.0).abs() < 1e-12);
            // Same direction as the given normal.
            assert!(mp.normal.dot(&n) > 0.0 && mp.normal.cross(&n).norm() < 1e-9 * n.norm());
            let d = mp.offset_point - mp.point;
            assert!((d - mp.normal * approach).norm() < 1e-9);
            assert!((d.norm() - approach).abs() < 1e-9);
        }
    }

    #[test]
    fn bad_inputs_are_rejected() {
        let mut plan = sample_plan(5.0);
        let p = Point::new(1.0, 2.0, 3.0);
        assert!(matches!(
            plan.add_measuring_point(p, Vector::zeros()),
            Err(PlanError::BadNormal(..))
        ));
        assert!(matches!(
            plan.add_measuring_point(p, Vector::new(f64::NAN, 0.0, 1.0)),
            Err(PlanError::BadNormal(..))
        ));
        assert!(matches!(
            plan.add_measuring_point(Point::new(f64::INFINITY, 0.0, 0.0), Vector::z()),
            Err(PlanError::BadPoint(..))
        ));
        assert!(plan.points.is_empty());
        let mut bad = sample_plan(0.0);
        assert_eq!(
            bad.add_measuring_point(p, Vector::z()),
            Err(PlanError::BadApproach(0.0))
        );
    }

    #[test]
    fn sequence_numbers_labels_and_removal() {
        let mut plan = sample_plan(5.0);
        for i in 0..12 {
            let seq = plan
                .add_measuring_point(Point::new(i as f64, 0.0, 0.0), Vector::z())
                .unwrap();
            assert_eq!(seq, i + 1);
        }
        assert_eq!(label(1), "MP001");
        assert_eq!(label(12), "MP012");
        assert_eq!(label(1234), "MP1234");
        let removed = plan.remove_measuring_point(3).unwrap();
        assert_eq!(removed.point.x, 2.0);
        assert_eq!(plan.points.len(), 11);
        assert_eq!(plan.points[2].point.x, 3.0);
        assert!(plan.remove_measuring_point(0).is_none());
        assert!(plan.remove_measuring_point(12).is_none());
    }

    #[test]
    fn guiding_path_and_magnetic_geometry() {
        let mut plan = sample_plan(4.0);
        let pts = [
            (Point::new(0.0, 0.0, 10.0), Vector::z()),
            (Point::new(20.0, 0.0, 5.0), Vector::x() * 2.0),
            (Point::new(20.0, 30.0, 5.0), -Vector::y()),
        ];
        for (p, n) in pts {
            plan.add_measuring_point(p, n).unwrap();
        }
        let ops: Vec<Point> = pts.iter().map(|(p, n)| p + n.normalize() * 4.0).collect();
        let path = plan.guiding_path();
        assert_eq!(path.len(), 3);
        for (a, b) in path.iter().zip(&ops) {
            assert!((a - b).norm() < 1e-12);
        }
        let mags = plan.magnetic_points();
        assert_eq!(mags.len(), 6);
        for (i, (p, _)) in pts.iter().enumerate() {
            assert_eq!(mags[2 * i], *p);
            assert!((mags[2 * i + 1] - ops[i]).norm() < 1e-12);
        }
        let lines = plan.magnetic_lines();
        assert_eq!(lines.len(), 3 + 2);
        for (i, (p, _)) in pts.iter().enumerate() {
            assert_eq!(lines[i].0, *p);
            assert!((lines[i].1 - ops[i]).norm() < 1e-12);
        }
        assert!((lines[3].0 - ops[0]).norm() < 1e-12 && (lines[3].1 - ops[1]).norm() < 1e-12);
        assert!((lines[4].0 - ops[1]).norm() < 1e-12 && (lines[4].1 - ops[2]).norm() < 1e-12);
        assert!(sample_plan(4.0).magnetic_lines().is_empty());
    }
}
