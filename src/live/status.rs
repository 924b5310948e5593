//! What a status bar says about the running servo: [`LiveStatus`], built from a
//! [`Snapshot`] (which carries the servo's last timing window), so reading it takes no
//! lock and costs the servo thread nothing.

use std::time::Duration;

use super::link::Snapshot;
use super::safety::GateState;
use super::thread::LiveServo;
use crate::haptics::collision::Obstacle;
use crate::haptics::Contact;

/// The servo's state in a few numbers and words.
#[derive(Clone, Debug, PartialEq)]
pub struct LiveStatus {
    /// The device's name ("mouse", "dhd", ...).
    pub device: String,
    /// False once the servo loop has ended.
    pub running: bool,
    /// Ticks per second over the last timing window (since the start until one closes).
    pub rate_hz: f64,
    /// The nominal period, µs.
    pub period_us: f64,
    /// Period p99 − nominal period over the last window, µs (0 until one closes).
    pub jitter_us: f64,
    /// Tick work p99 over the last window, µs.
    pub tick_p99_us: f64,
    /// Ticks over the overrun limit since the start.
    pub overruns: u64,
    /// `none`, `tip`, `tip (table)`, `invalid (stylus on part)`.
    pub contact: String,
    pub gate: GateState,
    /// The servo has sampled the device at least once.
    pub sampled: bool,
}

/// The contact in words: `none`, `tip`, `tip (table)`, `invalid (COMPONENT on OBSTACLE)`.
pub fn contact_text(c: &Contact) -> String {
    match c {
        Contact::None => "none".into(),
        Contact::Tip(t) if t.on == Obstacle::Table => "tip (table)".into(),
        Contact::Tip(_) => "tip".into(),
        Contact::Invalid { collision, .. } => format!(
            "invalid ({} on {})",
            collision.component.name(),
            collision.obstacle.name()
        ),
    }
}

impl LiveStatus {
    /// The status a snapshot describes, for a servo of `device` ticking every `period`.
    pub fn from_snapshot(
        device: &str,
        period: Duration,
        snap: &Snapshot,
        running: bool,
    ) -> LiveStatus {
        let period_us = period.as_secs_f64() * 1e6;
        let w = &snap.window;
        let (rate_hz, jitter_us) = if w.count > 0 {
            (w.rate_hz, (w.period_p99_us - period_us).max(0.0))
        } else if snap.t > 0.0 {
            (snap.tick as f64 / snap.t, 0.0)
        } else {
            (0.0, 0.0)
        };
        LiveStatus {
            device: device.to_string(),
            running,
            rate_hz,
            period_us,
            jitter_us,
            tick_p99_us: w.tick_p99_us,
            overruns: snap.overruns,
            contact: if snap.sampled {
                contact_text(&snap.contact)
            } else {
                "none".into()
            },
            gate: snap.gate,
            sampled: snap.sampled,
        }
    }
}

impl std::fmt::Display for LiveStatus {
    /// `servo 1000 Hz, jitter 25 µs, tick p99 40 µs | device: mouse | contact: tip |
    /// force: armed`; `servo stopped | device: ...` once it ended.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.running {
            write!(
                f,
                "servo {:.0} Hz, jitter {:.0} µs, tick p99 {:.0} µs",
                self.rate_hz, self.jitter_us, self.tick_p99_us
            )?;
        } else {
            write!(f, "servo stopped")?;
        }
        write!(f, " | device: {} | contact: {}", self.device, self.contact)?;
        if !self.sampled && self.running {
            write!(f, " (no sample yet)")?;
        }
        if self.running {
            write!(f, " | force: {}", self.gate)?;
        } else {
            write!(f, " | force: off")?;
        }
        Ok(())
    }
}

impl LiveServo {
    /// The servo's status now (reads the latest snapshot).
    pub fn status(&mut self) -> LiveStatus {
        let snap = self.snapshot();
        LiveStatus::from_snapshot(self.device_name(), self.period(), &snap, self.is_running())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::haptics::collision::InvalidContact;
    use crate::live::safety::TripReason;
    use crate::live::stats::WindowSummary;
    use crate::machine::Component;

    #[test]
    fn the_status_reports_the_window_rate_jitter_contact_and_gate() {
        let mut snap = Snapshot {
            tick: 500,
            t: 0.5,
            sampled: true,
            ..Default::default()
        };
        // before a window closes: the rate since the start, no jitter
        let s = LiveStatus::from_snapshot("mouse", Duration::from_millis(1), &snap, true);
        assert!((s.rate_hz - 1000.0).abs() < 1e-9);
        assert_eq!(s.jitter_us, 0.0);
        assert_eq!(s.to_string(), "servo 1000 Hz, jitter 0 µs, tick p99 0 µs | device: mouse | contact: none | force: ramping");
        snap.window = WindowSummary {
            count: 990,
            seconds: 1.0,
            rate_hz: 990.0,
            period_p99_us: 1180.0,
            tick_p99_us: 42.0,
            ..Default::default()
        };
        snap.gate = GateState::Tripped {
            reason: TripReason::Overrun,
            clear_since: None,
        };
        snap.contact = Contact::Invalid {
            collision: InvalidContact {
                component: Component::Stylus,
                obstacle: Obstacle::Part,
            },
            tip: None,
        };
        let s = LiveStatus::from_snapshot("dhd", Duration::from_millis(1), &snap, true);
        assert_eq!(
            (s.rate_hz, s.jitter_us, s.tick_p99_us),
            (990.0, 180.0, 42.0)
        );
        let text = s.to_string();
        assert_eq!(
            text,
            "servo 990 Hz, jitter 180 µs, tick p99 42 µs | device: dhd | contact: invalid (stylus on part) | force: tripped (overrun)"
        );
        let stopped = LiveStatus::from_snapshot("dhd", Duration::from_millis(1), &snap, false);
        assert!(stopped
            .to_string()
            .starts_with("servo stopped | device: dhd"));
        assert!(stopped.to_string().ends_with("force: off"));
    }
}
