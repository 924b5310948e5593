//! The path actions a script (and later the UI) performs, by name. Segment and MP numbers
//! are 1-based sequence numbers, as the operator sees them; positions are part-frame mm.
//!
//! ```text
//! Action(LinkPath)  Action(CheckPath)  Action(AutoBypass)
//! Action(Bypass(clearance: 15.0, shape: Cube))
//! Action(InsertAux(segment: 2, at: (x, y, z)))
//! Action(MoveAux(segment: 2, index: 1, to: (x, y, z)))  Action(DeleteAux(segment: 2, index: 1))
//! Action(BeginTeach(segment: 2))  Action(EndTeach)  Action(Teach(tolerance: 1.0, threshold: 1.0))
//! Action(ConstraintPlane(segment: 2, through: (x, y, z)))  Action(ClearConstraint)
//! Action(InsertMpAt(2))  Action(DeleteMp(3))  Action(MoveMp(from: 3, to: 1))
//! Action(Undo)  Action(Redo)
//! ```

use serde::{Deserialize, Serialize};

use super::bypass::ClearanceShape;
use crate::math::{tuple3, Point};

/// One path action.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Action {
    /// Link the OPs by straight guiding segments (path points dropped, all unchecked).
    LinkPath,
    /// Swept-check every segment of the plan.
    CheckPath,
    /// Give every colliding guiding segment clearance moves, checked.
    AutoBypass,
    /// Settings of the automatic bypass.
    Bypass {
        clearance: f64,
        #[serde(default)]
        shape: ClearanceShape,
    },
    /// Insert an auxiliary point into a guiding segment; the segment is checked.
    InsertAux {
        segment: usize,
        #[serde(with = "tuple3")]
        at: Point,
    },
    /// Move path point `index` (1-based) of a segment; the segment is checked.
    MoveAux {
        segment: usize,
        index: usize,
        #[serde(with = "tuple3")]
        to: Point,
    },
    /// Delete path point `index` (1-based) of a segment; the segment is checked.
    DeleteAux {
        segment: usize,
        index: usize,
    },
    /// Start recording a taught path for a guiding segment.
    BeginTeach {
        segment: usize,
    },
    /// Stop teaching (a recording that has not reached the other end is dropped) and
    /// release the constraint plane.
    EndTeach,
    /// Teach settings: end tolerance and simplification threshold, mm.
    Teach {
        tolerance: f64,
        threshold: f64,
    },
    /// The force constraint plane through a guiding segment and a point.
    ConstraintPlane {
        segment: usize,
        #[serde(with = "tuple3")]
        through: Point,
    },
    ClearConstraint,
    /// The next captured MP gets this sequence number (instead of being appended).
    InsertMpAt(usize),
    DeleteMp(usize),
    MoveMp {
        from: usize,
        to: usize,
    },
    Undo,
    Redo,
}

impl Action {
    /// The action's name as written in scripts.
    pub fn name(&self) -> &'static str {
        match self {
            Action::LinkPath => "LinkPath",
            Action::CheckPath => "CheckPath",
            Action::AutoBypass => "AutoBypass",
            Action::Bypass { .. } => "Bypass",
            Action::InsertAux { .. } => "InsertAux",
            Action::MoveAux { .. } => "MoveAux",
            Action::DeleteAux { .. } => "DeleteAux",
            Action::BeginTeach { .. } => "BeginTeach",
            Action::EndTeach => "EndTeach",
            Action::Teach { .. } => "Teach",
            Action::ConstraintPlane { .. } => "ConstraintPlane",
            Action::ClearConstraint => "ClearConstraint",
            Action::InsertMpAt(_) => "InsertMpAt",
            Action::DeleteMp(_) => "DeleteMp",
            Action::MoveMp { .. } => "MoveMp",
            Action::Undo => "Undo",
            Action::Redo => "Redo",
        }
    }
}
