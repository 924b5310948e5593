//! The live servo: the core's `Servo::tick` on a 1 kHz thread fed by a real device.
//!
//! [`LiveServo::spawn`] moves a [`HapticDevice`](crate::device::HapticDevice) and a
//! [`HapticScene`](crate::haptics::HapticScene) onto the servo thread. The UI then reads
//! [`Snapshot`]s (latest value, a triple buffer), pops [`LiveEvent`]s (a bounded SPSC
//! ring), publishes new scenes (an `ArcSwap`; old scenes are freed on the UI side) and
//! beats a heartbeat. The loop runs against absolute deadlines (sleep, then spin), asks for
//! SCHED_FIFO, records its timing ([`stats`]), and sends every force through the
//! [`safety`] gate: ramp from zero, cut on a stall, an overrun or a lost UI, zero force on
//! exit, on panic and on Ctrl-C ([`signal`]). Each snapshot carries the last second's
//! timing, which [`status`] turns into a status bar's [`LiveStatus`].

pub mod cli;
pub mod clock;
pub mod link;
pub mod safety;
pub mod sample_scene;
pub mod signal;
pub mod stats;
pub mod status;
pub mod thread;

pub use link::{LiveEvent, LiveEventKind, ScenePublisher, Snapshot};
pub use safety::{ForceGate, GateState, SafetyConfig, TripReason};
pub use status::LiveStatus;
pub use thread::{LiveConfig, LiveError, LiveServo, ServoReport, StopReason};
