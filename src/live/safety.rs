//! The force gate: what stands between the computed force and the motors.
//!
//! - Output starts at zero and ramps up linearly over [`SafetyConfig::ramp_s`] (as
//!   OpenHaptics' force ramping does).
//! - A trip — the device not answering for [`SafetyConfig::stall_timeout_s`], a tick
//!   overrunning [`SafetyConfig::overrun_limit_s`], the UI's heartbeat lost — sets the
//!   force to zero at once and reports why.
//! - After a trip, output re-arms only once the cause has been clear for
//!   [`SafetyConfig::rearm_hold_s`] and the computed force is small (CHAI3D's
//!   wait-for-small-force), then ramps up again.

/// Limits of the force gate and the watchdog.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SafetyConfig {
    /// Ramp from zero to full force, s.
    pub ramp_s: f64,
    /// A tick period or tick work longer than this trips the watchdog, s.
    pub overrun_limit_s: f64,
    /// No good read from the device for this long trips the watchdog, s.
    pub stall_timeout_s: f64,
    /// No UI heartbeat for this long trips the watchdog, s; `None`: not watched.
    pub heartbeat_timeout_s: Option<f64>,
    /// How long a trip's cause must stay clear before output may re-arm, s.
    pub rearm_hold_s: f64,
    /// Output re-arms only while the computed force is at most this, N.
    pub rearm_force_n: f64,
}

impl Default for SafetyConfig {
    fn default() -> Self {
        SafetyConfig {
            ramp_s: 1.0,
            overrun_limit_s: 0.002,
            stall_timeout_s: 0.005,
            heartbeat_timeout_s: Some(0.5),
            rearm_hold_s: 0.25,
            rearm_force_n: 0.3,
        }
    }
}

/// Why the force was cut.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TripReason {
    /// No new state from the device for longer than the stall timeout.
    DeviceStalled,
    /// The device's calls kept failing (vendor error code).
    DeviceFault { code: i32 },
    /// A tick's period or work exceeded the overrun limit.
    Overrun,
    /// The UI stopped beating.
    UiLost,
}

impl std::fmt::Display for TripReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TripReason::DeviceStalled => write!(f, "the device stopped answering"),
            TripReason::DeviceFault { code } => {
                write!(f, "the device kept failing (error code {code:#06x})")
            }
            TripReason::Overrun => write!(f, "a servo tick overran its limit"),
            TripReason::UiLost => write!(f, "the UI stopped answering (heartbeat lost)"),
        }
    }
}

impl TripReason {
    /// A word or two for a status bar: "stalled", "device fault", "overrun", "ui lost".
    pub fn short(&self) -> &'static str {
        match self {
            TripReason::DeviceStalled => "stalled",
            TripReason::DeviceFault { .. } => "device fault",
            TripReason::Overrun => "overrun",
            TripReason::UiLost => "ui lost",
        }
    }
}

/// What the loop observed this tick.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Health {
    /// The device has not answered for longer than the stall timeout; the last fault code
    /// if its calls failed.
    pub stalled: Option<Option<i32>>,
    pub overrun: bool,
    pub ui_lost: bool,
}

impl Health {
    fn cause(&self) -> Option<TripReason> {
        if self.overrun {
            return Some(TripReason::Overrun);
        }
        match self.stalled {
            Some(Some(code)) => return Some(TripReason::DeviceFault { code }),
            Some(None) => return Some(TripReason::DeviceStalled),
            None => {}
        }
        self.ui_lost.then_some(TripReason::UiLost)
    }
}

/// The gate's state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GateState {
    /// Ramping up since `since` (s).
    Ramping { since: f64 },
    /// Full force.
    Armed,
    /// Force cut; `clear_since`: when the cause went away, if it has.
    Tripped {
        reason: TripReason,
        clear_since: Option<f64>,
    },
}

impl std::fmt::Display for GateState {
    /// `ramping`, `armed`, or `tripped (REASON)` with [`TripReason::short`]; a device
    /// fault adds its code.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GateState::Ramping { .. } => write!(f, "ramping"),
            GateState::Armed => write!(f, "armed"),
            GateState::Tripped {
                reason: TripReason::DeviceFault { code },
                ..
            } => write!(f, "tripped (device fault {code:#06x})"),
            GateState::Tripped { reason, .. } => write!(f, "tripped ({})", reason.short()),
        }
    }
}

/// A change the UI should hear about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GateEvent {
    Tripped(TripReason),
    Rearmed,
}

/// Ramp, trip and re-arm (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceGate {
    pub config: SafetyConfig,
    pub state: GateState,
}

impl ForceGate {
    /// A gate that starts ramping at `now`.
    pub fn new(config: SafetyConfig, now: f64) -> ForceGate {
        ForceGate {
            config,
            state: GateState::Ramping { since: now },
        }
    }

    /// The gain (0..=1) to apply to this tick's force, and any state change.
    pub fn update(
        &mut self,
        now: f64,
        health: &Health,
        desired_force: f64,
    ) -> (f64, Option<GateEvent>) {
        if let Some(reason) = health.cause() {
            return match self.state {
                GateState::Tripped { reason: r, .. } => {
                    self.state = GateState::Tripped {
                        reason: r,
                        clear_since: None,
                    };
                    (0.0, None)
                }
                _ => {
                    self.state = GateState::Tripped {
                        reason,
                        clear_since: None,
                    };
                    (0.0, Some(GateEvent::Tripped(reason)))
                }
            };
        }
        match self.state {
            GateState::Armed => (1.0, None),
            GateState::Ramping { since } => {
                let g = if self.config.ramp_s > 0.0 {
                    ((now - since) / self.config.ramp_s).clamp(0.0, 1.0)
                } else {
                    1.0
                };
                if g >= 1.0 {
                    self.state = GateState::Armed;
                }
                (g, None)
            }
            GateState::Tripped {
                reason,
                clear_since,
            } => {
                let since = clear_since.unwrap_or(now);
                let small = desired_force <= self.config.rearm_force_n;
                if now - since >= self.config.rearm_hold_s && small {
                    self.state = GateState::Ramping { since: now };
                    (0.0, Some(GateEvent::Rearmed))
                } else {
                    self.state = GateState::Tripped {
                        reason,
                        clear_since: Some(since),
                    };
                    (0.0, None)
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const OK: Health = Health {
        stalled: None,
        overrun: false,
        ui_lost: false,
    };

    #[test]
    fn ramps_linearly_then_arms() {
        let mut g = ForceGate::new(SafetyConfig::default(), 10.0);
        let gains: Vec<f64> = (0..=12)
            .map(|i| g.update(10.0 + i as f64 * 0.1, &OK, 1.0).0)
            .collect();
        for (i, gain) in gains.iter().enumerate() {
            let expect = (i as f64 * 0.1).min(1.0);
            assert!((gain - expect).abs() < 1e-9, "{i}: {gain}");
        }
        assert_eq!(g.state, GateState::Armed);
    }

    #[test]
    fn trips_at_once_and_rearms_only_when_clear_and_small() {
        let cfg = SafetyConfig {
            ramp_s: 0.0,
            ..Default::default()
        };
        let mut g = ForceGate::new(cfg, 0.0);
        assert_eq!(g.update(0.0, &OK, 2.0).0, 1.0);
        let stall = Health {
            stalled: Some(None),
            ..OK
        };
        let (gain, ev) = g.update(0.001, &stall, 2.0);
        assert_eq!(gain, 0.0);
        assert_eq!(ev, Some(GateEvent::Tripped(TripReason::DeviceStalled)));
        // a second cause while tripped keeps the first reason and reports nothing
        let over = Health {
            overrun: true,
            ..OK
        };
        assert_eq!(g.update(0.002, &over, 2.0), (0.0, None));
        // clear, but the force is large: stays off however long
        for i in 0..1000 {
            assert_eq!(g.update(0.003 + i as f64 * 0.001, &OK, 2.0).0, 0.0);
        }
        // small force: re-arms after the hold time (the clock started when it cleared)
        let t = 1.003;
        let (gain, ev) = g.update(t, &OK, 0.1);
        assert_eq!((gain, ev), (0.0, Some(GateEvent::Rearmed)));
        assert!(matches!(g.state, GateState::Ramping { .. }));
        let mut g2 = ForceGate::new(cfg, 0.0);
        g2.update(0.0, &stall, 0.0);
        assert_eq!(g2.update(0.1, &OK, 0.0).1, None, "before the hold time");
        assert_eq!(g2.update(0.36, &OK, 0.0).1, Some(GateEvent::Rearmed));
    }
}
