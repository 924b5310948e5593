//! A device that plays back precomputed samples and records the forces it was sent.

use super::{cap_force, DeviceFault, DeviceSample, HapticDevice};
use crate::math::Vector;

/// Plays `samples` in order. Made with [`ScriptedDevice::new`] it ends after the last sample
/// and `forces` collects every force sent; made with [`ScriptedDevice::looping`] it starts
/// over (time keeps running) and keeps only the last force, so it never allocates.
#[derive(Clone, Debug, Default)]
pub struct ScriptedDevice {
    samples: Vec<DeviceSample>,
    next: usize,
    max_force: f64,
    looping: bool,
    /// Time added to the samples' `t` on each pass of a looping script.
    lap_offset: f64,
    /// Every force sent (not kept when looping).
    pub forces: Vec<Vector>,
    /// The last force sent.
    pub last_force: Vector,
}

impl ScriptedDevice {
    /// Plays the samples once and records every force sent.
    pub fn new(samples: Vec<DeviceSample>, max_force: f64) -> ScriptedDevice {
        let forces = Vec::with_capacity(samples.len());
        ScriptedDevice {
            samples,
            next: 0,
            max_force,
            looping: false,
            lap_offset: 0.0,
            forces,
            last_force: Vector::zeros(),
        }
    }

    /// Plays the samples over and over; records only the last force.
    pub fn looping(samples: Vec<DeviceSample>, max_force: f64) -> ScriptedDevice {
        ScriptedDevice {
            samples,
            next: 0,
            max_force,
            looping: true,
            lap_offset: 0.0,
            forces: Vec::new(),
            last_force: Vector::zeros(),
        }
    }
}

impl HapticDevice for ScriptedDevice {
    fn name(&self) -> &str {
        "scripted"
    }
    fn read(&mut self) -> Result<Option<DeviceSample>, DeviceFault> {
        if self.looping && self.next >= self.samples.len() && !self.samples.is_empty() {
            let last = self.samples[self.samples.len() - 1].t;
            self.lap_offset += last + 0.001;
            self.next = 0;
        }
        let s = self.samples.get(self.next).copied().map(|mut s| {
            s.t += self.lap_offset;
            s
        });
        self.next += 1;
        Ok(s)
    }
    fn send_force(&mut self, force: Vector) -> Result<(), DeviceFault> {
        let f = cap_force(force, self.max_force);
        self.last_force = f;
        if !self.looping {
            self.forces.push(f);
        }
        Ok(())
    }
    fn max_force(&self) -> f64 {
        self.max_force
    }
}
