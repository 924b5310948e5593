//! What the servo thread and the UI share, none of it locking or allocating on the servo
//! side: the latest-value [`Snapshot`] (a triple buffer), a bounded queue of
//! [`LiveEvent`]s (an SPSC ring), the scene slot (an `ArcSwap`) and a few atomic flags.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;

use arc_swap::ArcSwap;

use super::safety::{GateEvent, GateState, TripReason};
use super::stats::WindowSummary;
use crate::haptics::{Contact, HapticScene, ServoEvent};
use crate::math::{Point, Vector};

/// Capacity of the event queue; when the UI falls this far behind, events are dropped
/// (and counted).
pub const EVENT_CAPACITY: usize = 1024;

/// The servo's latest state, as the UI sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Snapshot {
    /// Ticks run so far.
    pub tick: u64,
    /// Seconds since the servo started.
    pub t: f64,
    pub hip: Point,
    pub proxy: Point,
    /// Force computed by the core this tick, N, machine frame.
    pub desired_force: Vector,
    /// Force actually sent (after the gate), N, machine frame.
    pub force: Vector,
    /// Gate gain applied (0..=1).
    pub gain: f64,
    pub gate: GateState,
    pub contact: Contact,
    /// The timing of the last completed window (about a second; zero until one closes).
    pub window: WindowSummary,
    /// Ticks over the overrun limit since the start.
    pub overruns: u64,
    /// False until the device gave its first sample (`hip`, `proxy`, `contact` mean
    /// nothing before).
    pub sampled: bool,
}

impl Default for Snapshot {
    fn default() -> Self {
        Snapshot {
            tick: 0,
            t: 0.0,
            hip: Point::origin(),
            proxy: Point::origin(),
            desired_force: Vector::zeros(),
            force: Vector::zeros(),
            gain: 0.0,
            gate: GateState::Ramping { since: 0.0 },
            contact: Contact::None,
            window: WindowSummary::default(),
            overruns: 0,
            sampled: false,
        }
    }
}

/// What happened.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LiveEventKind {
    /// An edge from the core: clicks, contacts, invalid collisions, bad samples.
    Servo(ServoEvent),
    /// The force was cut, and why.
    ForceCut(TripReason),
    /// Output re-armed after a cut (ramping up again).
    Rearmed,
}

impl From<GateEvent> for LiveEventKind {
    fn from(e: GateEvent) -> Self {
        match e {
            GateEvent::Tripped(r) => LiveEventKind::ForceCut(r),
            GateEvent::Rearmed => LiveEventKind::Rearmed,
        }
    }
}

/// One event, with the tick's contact so a click can be captured against it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LiveEvent {
    pub tick: u64,
    pub t: f64,
    pub kind: LiveEventKind,
    pub contact: Contact,
}

/// Flags both sides touch.
#[derive(Debug, Default)]
pub struct Flags {
    /// The UI asks the servo to stop.
    pub stop: AtomicBool,
    /// Bumped by the UI; the servo watches that it keeps changing.
    pub heartbeat: AtomicU64,
    /// Set when the UI's handle is dropped.
    pub ui_gone: AtomicBool,
    /// Events the queue had no room for.
    pub events_dropped: AtomicU64,
    /// True while the servo loop runs.
    pub running: AtomicBool,
    /// Bumped by the UI to restart the proxy at the next sample's HIP (the servo's state
    /// is reset before that tick's read).
    pub reset_proxy: AtomicU64,
}

impl Flags {
    pub fn beat(&self) {
        self.heartbeat.fetch_add(1, Ordering::Relaxed);
    }
}

/// The UI's side of the scene slot. Publishing keeps the replaced scene alive here until
/// the servo no longer holds it, so the servo thread never drops (frees) a scene: after
/// `ArcSwap::swap` returns, every guard the servo may still hold on the old scene owns a
/// counted reference (arc-swap pays its debts before returning the old value), so a
/// retired scene with a strong count of 1 is referenced only here and is dropped here.
pub struct ScenePublisher {
    slot: Arc<ArcSwap<HapticScene>>,
    retired: Vec<Arc<HapticScene>>,
}

impl ScenePublisher {
    pub fn new(scene: HapticScene) -> ScenePublisher {
        ScenePublisher {
            slot: Arc::new(ArcSwap::from_pointee(scene)),
            retired: Vec::new(),
        }
    }

    /// The slot the servo thread reads.
    pub fn slot(&self) -> Arc<ArcSwap<HapticScene>> {
        self.slot.clone()
    }

    /// Swaps in a new scene (the servo uses it from its next tick).
    pub fn publish(&mut self, scene: HapticScene) {
        let old = self.slot.swap(Arc::new(scene));
        self.retired.push(old);
        self.collect();
    }

    /// The scene now in the slot.
    pub fn current(&self) -> Arc<HapticScene> {
        self.slot.load_full()
    }

    /// Drops the retired scenes the servo no longer holds; returns how many remain.
    pub fn collect(&mut self) -> usize {
        self.retired.retain(|s| Arc::strong_count(s) > 1);
        self.retired.len()
    }
}
