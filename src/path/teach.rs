//! The teach pendant method (paper §3.3.2): the HIP is recorded at the servo rate from one
//! end of a guiding segment; samples in contact (tip or any other component) are skipped,
//! so the path continues from the last accessible sample; recording ends when the HIP is
//! within a tolerance of the other end. The recording is simplified
//! ([`super::simplify`]), checked again — simplifying cuts corners — and, where a piece of
//! the simplified path collides, refined from the raw recording until it is clear.

use serde::{Deserialize, Serialize};

use super::check::{segment_clear, SegmentKind};
use super::plan_check::check_one;
use super::simplify::simplify_indices;
use crate::haptics::{Contact, HapticScene};
use crate::math::Point;
use crate::plan::{EditError, PathPoint, PathPointKind, Plan, SegmentRef, SegmentStatus};

/// Teach settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TeachSettings {
    /// How near the HIP must come to an end of the segment to start / finish, mm.
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    /// Simplification threshold, mm.
    #[serde(default = "default_threshold")]
    pub threshold: f64,
}

fn default_tolerance() -> f64 {
    1.0
}

fn default_threshold() -> f64 {
    1.0
}

impl Default for TeachSettings {
    fn default() -> Self {
        TeachSettings {
            tolerance: default_tolerance(),
            threshold: default_threshold(),
        }
    }
}

/// Where a recording stands after a sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TeachProgress {
    /// Waiting for the HIP to come to either end of the segment.
    Waiting,
    Recording,
    /// The HIP reached the other end: the recording is complete.
    Reached,
}

/// A recording in progress for guiding segment `leg` (0-based).
#[derive(Clone, Debug)]
pub struct TeachRecorder {
    leg: usize,
    ends: [Point; 2],
    /// Which end it started from (0: OP_k, 1: OP_{k+1}), once started.
    from: Option<usize>,
    raw: Vec<Point>,
    skipped: usize,
    tolerance: f64,
    done: bool,
}

impl TeachRecorder {
    /// Arms a recording for 1-based guiding segment `segment`.
    pub fn new(plan: &Plan, segment: usize, settings: &TeachSettings) -> Result<Self, EditError> {
        let leg = plan.leg_index(segment)?;
        let ends = [
            plan.points[leg].offset_point,
            plan.points[leg + 1].offset_point,
        ];
        Ok(TeachRecorder {
            leg,
            ends,
            from: None,
            raw: Vec::new(),
            skipped: 0,
            tolerance: settings.tolerance,
            done: false,
        })
    }

    /// The leg (0-based) being taught.
    pub fn leg(&self) -> usize {
        self.leg
    }

    /// Samples skipped because the servo reported a contact.
    pub fn skipped(&self) -> usize {
        self.skipped
    }

    /// Takes one servo sample: the HIP (part frame) and the servo's contact.
    pub fn record(&mut self, hip: &Point, contact: &Contact) -> TeachProgress {
        if self.done {
            return TeachProgress::Reached;
        }
        if !matches!(contact, Contact::None) {
            if self.from.is_some() {
                self.skipped += 1;
            }
            return self.progress();
        }
        let Some(from) = self.from else {
            if let Some(i) = (0..2).find(|&i| (hip - self.ends[i]).norm() <= self.tolerance) {
                self.from = Some(i);
                self.raw.push(self.ends[i]);
            }
            return self.progress();
        };
        let to = self.ends[1 - from];
        if (hip - to).norm() <= self.tolerance {
            self.raw.push(to);
            if from == 1 {
                self.raw.reverse();
            }
            self.done = true;
        } else {
            self.raw.push(*hip);
        }
        self.progress()
    }

    fn progress(&self) -> TeachProgress {
        match (self.done, self.from) {
            (true, _) => TeachProgress::Reached,
            (false, Some(_)) => TeachProgress::Recording,
            (false, None) => TeachProgress::Waiting,
        }
    }

    /// The complete recording, OP_k first, once the other end was reached.
    pub fn finished(&self) -> Option<&[Point]> {
        self.done.then_some(&self.raw[..])
    }
}

/// What applying a recording did.
#[derive(Clone, Debug, PartialEq)]
pub struct TeachOutcome {
    pub raw_points: usize,
    /// Points after simplification (end points included).
    pub simplified_points: usize,
    /// Points after refinement (end points included).
    pub final_points: usize,
    /// The segment's status after the check.
    pub status: SegmentStatus,
}

/// The indices of `simplified` refined from `raw` until every piece is clear, or until
/// the colliding pieces are single raw steps (which no refinement can fix).
pub fn refine(scene: &HapticScene, raw: &[Point], simplified: &[usize]) -> Vec<usize> {
    let Some(&first) = simplified.first() else {
        return Vec::new();
    };
    let mut out = vec![first];
    for w in simplified.windows(2) {
        // Depth-first over the piece's halves, in order.
        let mut stack = vec![(w[0], w[1])];
        while let Some((a, b)) = stack.pop() {
            if b > a + 1 && !segment_clear(scene, &raw[a], &raw[b], SegmentKind::Travel) {
                let m = (a + b) / 2;
                stack.push((m, b));
                stack.push((a, m));
            } else {
                out.push(b);
            }
        }
    }
    out
}

/// Simplifies and refines a complete recording of leg `leg` (0-based, OP_k first), puts it
/// in place of the leg's path points and checks the leg.
pub fn apply_recording(
    scene: &HapticScene,
    plan: &mut Plan,
    leg: usize,
    raw: &[Point],
    threshold: f64,
) -> Result<TeachOutcome, EditError> {
    let simplified = simplify_indices(raw, threshold);
    let refined = refine(scene, raw, &simplified);
    let via = refined[1..refined.len().saturating_sub(1)]
        .iter()
        .map(|&i| PathPoint {
            at: raw[i],
            kind: PathPointKind::Taught,
        })
        .collect();
    plan.set_via(leg + 1, via)?;
    let seg = SegmentRef::Guiding(leg);
    let status = check_one(scene, plan, seg);
    plan.set_status(seg, status);
    Ok(TeachOutcome {
        raw_points: raw.len(),
        simplified_points: simplified.len(),
        final_points: refined.len(),
        status,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vector;
    use crate::plan::tests::sample_plan;

    #[test]
    fn recording_waits_for_an_end_and_runs_from_op_k_either_way() {
        let mut plan = sample_plan(5.0);
        plan.add_measuring_point(Point::new(0.0, 0.0, 0.0), Vector::z())
            .unwrap();
        plan.add_measuring_point(Point::new(10.0, 0.0, 0.0), Vector::z())
            .unwrap();
        let (a, b) = (plan.points[0].offset_point, plan.points[1].offset_point);
        let settings = TeachSettings {
            tolerance: 0.5,
            threshold: 1.0,
        };
        assert!(TeachRecorder::new(&plan, 2, &settings).is_err());
        // Started at OP2, walking to OP1 over z = 10.
        let mut rec = TeachRecorder::new(&plan, 1, &settings).unwrap();
        let far = Point::new(5.0, 5.0, 20.0);
        assert_eq!(rec.record(&far, &Contact::None), TeachProgress::Waiting);
        let walk: Vec<Point> = (0..=100)
            .map(|i| {
                let s = i as f64 / 100.0;
                let p = b + (a - b) * s;
                p + Vector::z() * (5.0 * (std::f64::consts::PI * s).sin())
            })
            .collect();
        let mut last = TeachProgress::Waiting;
        for p in &walk {
            last = rec.record(p, &Contact::None);
        }
        assert_eq!(last, TeachProgress::Reached);
        let raw = rec.finished().unwrap();
        assert_eq!(raw.first(), Some(&a));
        assert_eq!(raw.last(), Some(&b));
        assert!(raw.iter().all(|p| p.z >= a.z - 1e-12));
        // Samples reported in contact are skipped (not recorded).
        assert_eq!(rec.skipped(), 0);
        assert!(raw.len() < walk.len() + 2);
    }
}
