//! A script sampled at the servo rate: one [`ScriptSample`] per 1 ms tick, as the haptic
//! device would report it.
//!
//! Tick 0 is the start position at rest with no button pressed. A `Move` runs at constant
//! speed along the straight line, one sample per tick, its last sample exactly on the
//! target (`n = ceil(dist / speed · 1000)` ticks, position `from + dir · min(speed·k/1000,
//! dist)`, velocity `dir · speed`); a zero-length move emits nothing. `Hold(ms)` emits `ms`
//! samples at rest. `Click` emits one sample with the main button pressed and one with it
//! released; `Press` / `Release` emit one sample with it set / cleared. Buttons otherwise
//! keep their state.

use super::script::{Script, Step};
use crate::math::{Point, Vector};
use crate::path::Action;

/// Servo (and sampling) rate, Hz.
pub const SERVO_RATE_HZ: u32 = 1000;

/// Bit of [`ScriptSample::buttons`] for the main stylus button.
pub const MAIN_BUTTON: u32 = 1;

/// The device state at one servo tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScriptSample {
    /// Tick number from 0.
    pub tick: u64,
    /// Time, s: `tick / 1000`, computed from the integer tick.
    pub t: f64,
    /// Tip-centre position, part frame, mm.
    pub position: Point,
    /// Velocity, mm/s.
    pub velocity: Vector,
    /// Button bits; bit 0 is the main button.
    pub buttons: u32,
}

/// Every sample of the script, tick 0 first. See [`ScriptSamples`] to stream them instead
/// and [`sample_count`] to know how many there will be.
pub fn sample_script(script: &Script) -> Vec<ScriptSample> {
    ScriptSamples::new(script).collect()
}

/// How many samples [`sample_script`] produces (the start sample included).
pub fn sample_count(script: &Script) -> u64 {
    let mut pos = script.start;
    let mut count: u64 = 1;
    for step in &script.steps {
        let n = match *step {
            Step::Move { to, speed } => {
                let n = move_ticks((to - pos).norm(), speed);
                pos = to;
                n
            }
            Step::Hold { ms } => ms,
            Step::Click => 2,
            Step::Press | Step::Release => 1,
            Step::Action(_) => 0,
        };
        count = count.saturating_add(n);
    }
    count
}

/// Ticks a move of `dist` mm at `speed` mm/s takes: `ceil(dist / speed · rate)`, with a
/// quotient within rounding noise of an integer taken as that integer.
fn move_ticks(dist: f64, speed: f64) -> u64 {
    if dist <= 0.0 {
        return 0;
    }
    let x = dist / speed * f64::from(SERVO_RATE_HZ);
    let r = x.round();
    let n = if (x - r).abs() <= 1e-9 * r.max(1.0) {
        r
    } else {
        x.ceil()
    };
    // `as` saturates; a move too long to count is never finished anyway.
    (n as u64).max(1)
}

/// What the current step still has to emit.
#[derive(Clone, Copy, Debug)]
enum Active {
    Move {
        from: Point,
        to: Point,
        dir: Vector,
        dist: f64,
        speed: f64,
        k: u64,
        n: u64,
    },
    Hold {
        left: u64,
    },
    /// Button states still to emit, one sample each, in order.
    Buttons {
        states: [u32; 2],
        next: usize,
        len: usize,
    },
    /// A path action, emitted once (no sample).
    Action {
        step: usize,
        action: Action,
    },
}

/// One item of a script's timeline: a servo sample, or a path action that takes effect
/// before the next sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TimelineItem {
    Sample(ScriptSample),
    /// `step` is the action's 0-based index in the script's steps.
    Action {
        step: usize,
        action: Action,
    },
}

/// Streams a script's samples without holding them all.
#[derive(Clone, Debug)]
pub struct ScriptSamples<'a> {
    steps: &'a [Step],
    next_step: usize,
    start: Point,
    started: bool,
    tick: u64,
    position: Point,
    buttons: u32,
    active: Option<Active>,
}

impl<'a> ScriptSamples<'a> {
    pub fn new(script: &'a Script) -> ScriptSamples<'a> {
        ScriptSamples {
            steps: &script.steps,
            next_step: 0,
            start: script.start,
            started: false,
            tick: 0,
            position: script.start,
            buttons: 0,
            active: None,
        }
    }

    fn emit(&mut self, position: Point, velocity: Vector, buttons: u32) -> ScriptSample {
        let tick = self.tick;
        self.tick += 1;
        self.position = position;
        self.buttons = buttons;
        ScriptSample {
            tick,
            t: tick as f64 / f64::from(SERVO_RATE_HZ),
            position,
            velocity,
            buttons,
        }
    }

    /// Turns the next step into an [`Active`], or `None` at the end of the script.
    fn begin_next_step(&mut self) -> Option<Active> {
        let step = *self.steps.get(self.next_step)?;
        self.next_step += 1;
        let b = self.buttons;
        Some(match step {
            Step::Move { to, speed } => {
                let d = to - self.position;
                let dist = d.norm();
                let n = move_ticks(dist, speed);
                Active::Move {
                    from: self.position,
                    to,
                    dir: if dist > 0.0 {
                        d / dist
                    } else {
                        Vector::zeros()
                    },
                    dist,
                    speed,
                    k: 0,
                    n,
                }
            }
            Step::Hold { ms } => Active::Hold { left: ms },
            Step::Click => Active::Buttons {
                states: [b | MAIN_BUTTON, b & !MAIN_BUTTON],
                next: 0,
                len: 2,
            },
            Step::Press => Active::Buttons {
                states: [b | MAIN_BUTTON, 0],
                next: 0,
                len: 1,
            },
            Step::Release => Active::Buttons {
                states: [b & !MAIN_BUTTON, 0],
                next: 0,
                len: 1,
            },
            Step::Action(action) => Active::Action {
                step: self.next_step - 1,
                action,
            },
        })
    }
}

impl Iterator for ScriptSamples<'_> {
    type Item = ScriptSample;

    fn next(&mut self) -> Option<ScriptSample> {
        loop {
            if let TimelineItem::Sample(s) = self.next_item()? {
                return Some(s);
            }
        }
    }
}

/// Streams a script's samples and path actions in order.
#[derive(Clone, Debug)]
pub struct ScriptTimeline<'a>(ScriptSamples<'a>);

impl<'a> ScriptTimeline<'a> {
    pub fn new(script: &'a Script) -> ScriptTimeline<'a> {
        ScriptTimeline(ScriptSamples::new(script))
    }
}

impl Iterator for ScriptTimeline<'_> {
    type Item = TimelineItem;

    fn next(&mut self) -> Option<TimelineItem> {
        self.0.next_item()
    }
}

impl ScriptSamples<'_> {
    /// The next sample or action.
    fn next_item(&mut self) -> Option<TimelineItem> {
        if !self.started {
            self.started = true;
            return Some(TimelineItem::Sample(self.emit(
                self.start,
                Vector::zeros(),
                0,
            )));
        }
        loop {
            let active = match self.active.take() {
                Some(a) => a,
                None => self.begin_next_step()?,
            };
            let b = self.buttons;
            match active {
                Active::Move {
                    from,
                    to,
                    dir,
                    dist,
                    speed,
                    k,
                    n,
                } if k < n => {
                    let k = k + 1;
                    let position = if k == n {
                        to
                    } else {
                        let s = (speed * k as f64 / f64::from(SERVO_RATE_HZ)).min(dist);
                        from + dir * s
                    };
                    self.active = Some(Active::Move {
                        from,
                        to,
                        dir,
                        dist,
                        speed,
                        k,
                        n,
                    });
                    return Some(TimelineItem::Sample(self.emit(position, dir * speed, b)));
                }
                Active::Hold { left } if left > 0 => {
                    self.active = Some(Active::Hold { left: left - 1 });
                    return Some(TimelineItem::Sample(self.emit(
                        self.position,
                        Vector::zeros(),
                        b,
                    )));
                }
                Active::Buttons { states, next, len } if next < len => {
                    self.active = Some(Active::Buttons {
                        states,
                        next: next + 1,
                        len,
                    });
                    return Some(TimelineItem::Sample(self.emit(
                        self.position,
                        Vector::zeros(),
                        states[next],
                    )));
                }
                Active::Action { step, action } => {
                    return Some(TimelineItem::Action { step, action });
                }
                // The step is done: go on with the next one.
                _ => {}
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::pose::PartPose;
    use crate::geometry::Units;
    use crate::machine::HeadAngles;

    fn script(start: Point, steps: Vec<Step>) -> Script {
        Script {
            part: "p.stl".into(),
            units: Units::Mm,
            start,
            steps,
            probe: None,
            stylus: None,
            extension: None,
            head: HeadAngles::default(),
            offset: 5.0,
            pose: PartPose::default(),
        }
    }

    #[test]
    fn a_100_mm_move_at_50_mm_per_s_takes_2000_ticks() {
        let start = Point::new(10.0, -5.0, 150.0);
        let d = Vector::new(36.0, 48.0, -80.0); // 36² + 48² + 80² = 100²
        assert!((d.norm() - 100.0).abs() < 1e-12);
        let to = start + d;
        let s = script(start, vec![Step::Move { to, speed: 50.0 }]);
        let samples = sample_script(&s);
        assert_eq!(samples.len(), 2001);
        assert_eq!(sample_count(&s), 2001);
        assert_eq!(samples[0].position, start);
        assert_eq!(samples[0].velocity, Vector::zeros());
        assert_eq!(
            samples.last().unwrap().position,
            to,
            "lands exactly on the target"
        );
        for (i, w) in samples.windows(2).enumerate() {
            let step = (w[1].position - w[0].position).norm();
            let speed = step * f64::from(SERVO_RATE_HZ);
            assert!((speed - 50.0).abs() < 1e-9, "tick {i}: {speed}");
            assert!((w[1].velocity - d / 100.0 * 50.0).norm() < 1e-12);
            // On the straight line.
            assert!((w[1].position - start).cross(&d).norm() < 1e-9);
        }
        for (i, s) in samples.iter().enumerate() {
            assert_eq!(s.tick, i as u64);
            assert_eq!(s.t, i as f64 / 1000.0);
            assert_eq!(s.buttons, 0);
        }
    }

    #[test]
    fn a_move_that_is_not_a_whole_number_of_ticks_ends_on_target() {
        let start = Point::new(0.0, 0.0, 0.0);
        let to = Point::new(1.0, 0.0, 0.0);
        // 1 mm at 0.3 mm/s: 3333.33 ticks → 3334, the last one shorter.
        let samples = sample_script(&script(start, vec![Step::Move { to, speed: 0.3 }]));
        assert_eq!(samples.len(), 1 + 3334);
        assert_eq!(samples.last().unwrap().position, to);
        let x: Vec<f64> = samples.iter().map(|s| s.position.x).collect();
        assert!(x
            .windows(2)
            .all(|w| w[1] > w[0] && w[1] - w[0] <= 0.3e-3 + 1e-15));
        assert!((x[3333] - 0.9999).abs() < 1e-12);
        // A zero-length move emits nothing.
        let none = sample_script(&script(
            start,
            vec![Step::Move {
                to: start,
                speed: 5.0,
            }],
        ));
        assert_eq!(none.len(), 1);
    }

    #[test]
    fn holds_and_buttons() {
        let start = Point::new(1.0, 2.0, 3.0);
        let to = Point::new(1.0, 2.0, 4.0);
        let steps = vec![
            Step::Hold { ms: 3 },
            Step::Click,
            Step::Move { to, speed: 100.0 }, // 10 ticks
            Step::Press,
            Step::Hold { ms: 2 },
            Step::Release,
            Step::Hold { ms: 0 },
            Step::Click,
        ];
        let s = script(start, steps);
        let samples = sample_script(&s);
        assert_eq!(samples.len() as u64, sample_count(&s));
        assert_eq!(samples.len(), 1 + 3 + 2 + 10 + 1 + 2 + 1 + 2);
        let pressed: Vec<u64> = samples
            .iter()
            .filter(|s| s.buttons & MAIN_BUTTON != 0)
            .map(|s| s.tick)
            .collect();
        // Click 1 at tick 4; Press at 16, held over 17 and 18; Release at 19 clears;
        // last Click at 20.
        assert_eq!(pressed, vec![4, 16, 17, 18, 20]);
        assert_eq!(samples[5].buttons, 0);
        assert_eq!(samples[21].buttons, 0);
        for s in &samples[..6] {
            assert_eq!((s.position, s.velocity), (start, Vector::zeros()));
        }
        for s in &samples[6..16] {
            assert_eq!(s.velocity, Vector::new(0.0, 0.0, 100.0));
        }
        for s in &samples[16..] {
            assert_eq!((s.position, s.velocity), (to, Vector::zeros()));
        }
        for (i, s) in samples.iter().enumerate() {
            assert_eq!((s.tick, s.t), (i as u64, i as f64 / 1000.0));
        }
    }

    #[test]
    fn time_is_exact_far_into_a_long_script() {
        let s = script(Point::origin(), vec![Step::Hold { ms: 3_600_000 }]);
        let last = ScriptSamples::new(&s).last().unwrap();
        assert_eq!(last.tick, 3_600_000);
        assert_eq!(last.t, 3600.0);
        assert_eq!(sample_count(&s), 3_600_001);
    }
}
