//! The bundled sample part as the live servo sees it: the scene built exactly as the
//! replay harness builds it (`replay::runner::prepare` on the bundled demo session) and
//! the demo trajectory in the machine frame, for `device-check`.

use std::path::Path;

use anyhow::Result;

use crate::device::DeviceSample;
use crate::haptics::HapticScene;
use crate::math::Point;
use crate::replay::runner::prepare;
use crate::replay::script::Script;
use crate::replay::trajectory::sample_script;

/// The bundled demo session (it names assets/sample_step_block.stl).
pub const DEMO_SESSION: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/demo_session.ron");

/// The sample part's scene, the demo trajectory and a good place for a device's origin.
pub struct SampleSession {
    pub scene: HapticScene,
    /// The demo session's 1 kHz samples, machine frame.
    pub trajectory: Vec<DeviceSample>,
    /// 10 mm above the top of the high step (part frame (20, 30, 45)), machine frame: where
    /// a real device's workspace origin is put.
    pub above_part: Point,
}

/// Loads the bundled sample session.
pub fn sample_session() -> Result<SampleSession> {
    let path = Path::new(DEMO_SESSION);
    let script = Script::load(path)?;
    let session = prepare(&script, path)?;
    let pose = session.scene.part_pose;
    let trajectory = sample_script(&script)
        .iter()
        .map(|s| DeviceSample {
            t: s.t,
            position: pose * s.position,
            velocity: pose * s.velocity,
            buttons: s.buttons,
        })
        .collect();
    Ok(SampleSession {
        above_part: pose * Point::new(20.0, 30.0, 45.0),
        scene: session.scene,
        trajectory,
    })
}
