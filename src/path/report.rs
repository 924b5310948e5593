//! `hvcmm check PLAN.ron`: rebuilds the plan's scene (part, units, pose, probe, head),
//! swept-checks every segment and prints each one's status.

use std::path::Path;

use anyhow::{bail, Result};

use super::plan_check::check_plan;
use crate::plan::scene::plan_scene;
use crate::plan::{Plan, SegmentRef};

/// One line per segment, in path order: "segment 2 (OP2 -> OP3, 3 bypass points): clear".
pub fn status_lines(plan: &Plan) -> Vec<String> {
    plan.segments()
        .into_iter()
        .map(|seg| {
            let what = match seg {
                SegmentRef::Approach(k) => format!("OP{0} -> MP{0}", k + 1),
                SegmentRef::Guiding(k) => {
                    let via = &plan.legs[k].via;
                    let kinds = match via.first() {
                        None => "straight".to_string(),
                        Some(p) if via.iter().all(|q| q.kind == p.kind) => {
                            format!("{} {} point(s)", via.len(), p.kind.name())
                        }
                        Some(_) => format!("{} path points", via.len()),
                    };
                    format!("OP{} -> OP{}, {kinds}", k + 1, k + 2)
                }
            };
            format!("{} ({what}): {}", seg.label(), plan.status(seg).describe())
        })
        .collect()
}

/// Checks a saved plan and prints every segment's status; with `update` the statuses are
/// saved back into the plan file. An error (exit status 1) if any segment collides.
pub fn check_command(plan_path: &Path, update: bool) -> Result<()> {
    let mut plan = crate::project::load_plan(plan_path)?;
    let built = plan_scene(&plan, plan_path)?;
    for w in &built.warnings {
        println!("part warning: {w}");
    }
    let summary = check_plan(&built.scene, &mut plan);
    for line in status_lines(&plan) {
        println!("{line}");
    }
    println!(
        "{} segments: {} clear, {} colliding",
        summary.clear + summary.colliding,
        summary.clear,
        summary.colliding
    );
    if update {
        crate::project::save_plan(plan_path, &plan)?;
        println!("updated {}", plan_path.display());
    }
    if summary.colliding > 0 {
        bail!(
            "{}: {} segment(s) collide",
            plan_path.display(),
            summary.colliding
        );
    }
    Ok(())
}
