//! Servo events: edges the UI and the plan react to. A tick reports at most
//! [`MAX_EVENTS`] of them in a fixed array (no allocation).

use super::collision::{InvalidContact, Obstacle};

/// Most events one tick can report.
pub const MAX_EVENTS: usize = 6;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ServoEvent {
    /// The main button went down (a click) — the plan captures an MP if the contact allows.
    ButtonDown,
    ButtonUp,
    /// The tip proxy started touching `on`.
    ContactBegin {
        on: Obstacle,
    },
    ContactEnd,
    /// A component other than the tip started touching something (eq 1 alert).
    InvalidBegin(InvalidContact),
    InvalidEnd,
    /// The device reported a non-finite or absurd sample; the force was zeroed.
    BadSample,
}

/// A fixed-capacity list of events.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventList {
    items: [Option<ServoEvent>; MAX_EVENTS],
    len: usize,
}

impl Default for EventList {
    fn default() -> Self {
        EventList {
            items: [None; MAX_EVENTS],
            len: 0,
        }
    }
}

impl EventList {
    /// Adds an event; past capacity the event is dropped (a tick cannot produce more).
    pub fn push(&mut self, e: ServoEvent) {
        if self.len < MAX_EVENTS {
            self.items[self.len] = Some(e);
            self.len += 1;
        }
    }

    pub fn iter(&self) -> impl Iterator<Item = ServoEvent> + '_ {
        self.items[..self.len].iter().flatten().copied()
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub fn contains(&self, e: &ServoEvent) -> bool {
        self.iter().any(|x| x == *e)
    }
}
