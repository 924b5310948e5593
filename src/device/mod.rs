//! Haptic devices: what a device reports each servo tick, and the `HapticDevice` trait its
//! backends implement (the scripted one lives here; the mouse stylus and the vendor
//! backends loaded at run time come with the live servo).

pub mod sample;
pub mod scripted;

pub use sample::DeviceSample;
pub use scripted::ScriptedDevice;

use crate::math::Vector;

/// One haptic device, polled once per servo tick.
pub trait HapticDevice {
    /// A short name ("scripted", "openhaptics", ...).
    fn name(&self) -> &str;
    /// The latest sample, or `None` when the device has nothing more to report.
    fn read(&mut self) -> Option<DeviceSample>;
    /// Sends a force (N, machine frame) to the device.
    fn send_force(&mut self, force: Vector);
    /// The device's peak force, N.
    fn max_force(&self) -> f64;
}
