//! The headless harness: replays a script through the same `Servo::tick` the live servo
//! runs, on a simulated 1 kHz clock (no threads, no sleeping), turns clicks into measuring
//! points and writes `plan.ron`, `program.dmi` and `trace.csv`.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{Context, Result};

use super::script::Script;
use super::trace::Trace;
use super::trajectory::sample_script;
use crate::device::DeviceSample;
use crate::geometry::load::{load_mesh, LoadedMesh};
use crate::geometry::part::Part;
use crate::haptics::{HapticScene, Servo, ServoEvent};
use crate::machine::{AssemblyTemplate, Catalog, MachineFrame};
use crate::plan::capture::{capture_click, plan_magnets, ClickOutcome};
use crate::plan::{PartRef, Plan, ProbeRef};

/// A loaded part, posed machine and probe, an empty plan and the scene built from them.
pub struct Session {
    pub loaded_warnings: Vec<String>,
    pub scene: HapticScene,
    pub plan: Plan,
}

/// What a replay did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ReplayReport {
    pub ticks: usize,
    pub captured: usize,
    /// One line per refused click ("t=1.234 s: refused: ...").
    pub refusals: Vec<String>,
    /// One line per invalid collision that began.
    pub collisions: Vec<String>,
    pub max_force: f64,
    pub warnings: Vec<String>,
}

/// Loads everything the script names and builds the first scene.
pub fn prepare(script: &Script, script_path: &Path) -> Result<Session> {
    let part_path = script.part_path(script_path);
    let loaded: LoadedMesh = load_mesh(&part_path, script.units)?;
    let catalog = Catalog::bundled();
    let spec = match (&script.probe, &script.stylus) {
        (None, None) if script.extension.is_none() => catalog.default_assembly(),
        _ => {
            let d = catalog.default_assembly();
            let probe = script.probe.clone().unwrap_or(d.probe.name.clone());
            let stylus = script.stylus.clone().unwrap_or(d.stylus.name.clone());
            catalog.assembly(&probe, &stylus, script.extension.as_deref())?
        }
    };
    let machine: MachineFrame = catalog.machine(None)?;
    let pose =
        script
            .pose
            .resting_isometry(&loaded.mesh, machine.table_top_z(), machine.table_center());
    let assembly = AssemblyTemplate::new(&spec, script.head, &machine);
    let part_ref = PartRef {
        path: absolute(&part_path).display().to_string(),
        units: script.units,
        pose: script.pose,
    };
    let probe_ref = ProbeRef {
        probe: spec.probe.name.clone(),
        stylus: spec.stylus.name.clone(),
        extension: spec.extension.as_ref().map(|e| e.name.clone()),
        head: script.head,
        tip_diameter: spec.stylus.tip_diameter,
        stylus_length: spec.stylus.length,
    };
    let name = script_path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "hvcmm".into());
    let plan = Plan::new(&name, part_ref, probe_ref, script.offset);
    let loaded_warnings = loaded.warnings.iter().map(|w| w.to_string()).collect();
    let part = Arc::new(Part::new(loaded.mesh));
    let scene = HapticScene::new(part, pose, machine.table_top_z(), assembly);
    Ok(Session {
        loaded_warnings,
        scene,
        plan,
    })
}

/// Runs a script in memory: the final plan, the trace and the report.
pub fn replay(script: &Script, script_path: &Path) -> Result<(Plan, Trace, ReplayReport)> {
    let Session {
        loaded_warnings,
        mut scene,
        mut plan,
    } = prepare(script, script_path)?;
    let tip_radius = scene.assembly.tip_radius();
    let samples = sample_script(script);
    let to_machine = scene.part_pose;
    let to_part = scene.part_pose_inv;
    let mut servo = Servo::new();
    let mut trace = Trace::new();
    let mut report = ReplayReport {
        warnings: loaded_warnings,
        ..Default::default()
    };
    for s in &samples {
        let sample = DeviceSample {
            t: s.t,
            position: to_machine * s.position,
            velocity: to_machine * s.velocity,
            buttons: s.buttons,
        };
        let out = servo.tick(&scene, &sample);
        trace.push(s.tick, &out, &to_part);
        report.max_force = report.max_force.max(out.force.norm());
        for e in out.events.iter() {
            match e {
                ServoEvent::ButtonDown => match capture_click(&mut plan, &out.contact) {
                    ClickOutcome::Captured(_) => {
                        report.captured += 1;
                        let (points, lines) = plan_magnets(&plan, tip_radius);
                        scene.set_magnets_part_frame(&points, &lines);
                    }
                    ClickOutcome::Refused(why) => report
                        .refusals
                        .push(format!("t={:.3} s: click refused: {why}", s.t)),
                },
                ServoEvent::InvalidBegin(c) => report.collisions.push(format!(
                    "t={:.3} s: invalid collision: the {} touches the {}",
                    s.t,
                    c.component.name(),
                    c.obstacle.name()
                )),
                _ => {}
            }
        }
    }
    report.ticks = samples.len();
    Ok((plan, trace, report))
}

/// `hvcmm replay SCRIPT --out DIR`: runs the script and writes DIR/plan.ron,
/// DIR/program.dmi and DIR/trace.csv (each atomically).
pub fn replay_to_dir(script_path: &Path, out_dir: &Path) -> Result<ReplayReport> {
    let script = Script::load(script_path)?;
    let (plan, trace, report) = replay(&script, script_path)?;
    std::fs::create_dir_all(out_dir)
        .with_context(|| format!("{}: cannot create the output folder", out_dir.display()))?;
    crate::project::save_plan(&out_dir.join("plan.ron"), &plan)?;
    let dmis = crate::dmis::write_program(&plan);
    write(&out_dir.join("program.dmi"), dmis.as_bytes())?;
    write(&out_dir.join("trace.csv"), trace.as_str().as_bytes())?;
    Ok(report)
}

fn write(path: &Path, bytes: &[u8]) -> Result<()> {
    crate::project::write_atomic(path, bytes)
        .with_context(|| format!("{}: cannot write", path.display()))
}

fn absolute(p: &Path) -> PathBuf {
    std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf())
}
