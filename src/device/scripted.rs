//! A device that plays back precomputed samples and records the forces it was sent.

use super::{DeviceSample, HapticDevice};
use crate::math::Vector;

/// Plays `samples` in order; `forces` collects every force sent.
#[derive(Clone, Debug, Default)]
pub struct ScriptedDevice {
    samples: Vec<DeviceSample>,
    next: usize,
    max_force: f64,
    pub forces: Vec<Vector>,
}

impl ScriptedDevice {
    pub fn new(samples: Vec<DeviceSample>, max_force: f64) -> ScriptedDevice {
        let forces = Vec::with_capacity(samples.len());
        ScriptedDevice {
            samples,
            next: 0,
            max_force,
            forces,
        }
    }
}

impl HapticDevice for ScriptedDevice {
    fn name(&self) -> &str {
        "scripted"
    }
    fn read(&mut self) -> Option<DeviceSample> {
        let s = self.samples.get(self.next).copied();
        self.next += 1;
        s
    }
    fn send_force(&mut self, force: Vector) {
        self.forces.push(force);
    }
    fn max_force(&self) -> f64 {
        self.max_force
    }
}
