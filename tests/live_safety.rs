//! The servo thread's safety paths with a plain Rust device: panic, lost UI heartbeat,
//! dropped handle; and its links: clicks reach the event queue with their contact, scene
//! swaps reach the servo and old scenes are freed on the UI side.

mod live_support;

use std::time::{Duration, Instant};

use hvcmm::haptics::{Contact, ServoEvent};
use hvcmm::live::sample_scene::sample_session;
use hvcmm::live::{LiveConfig, LiveEventKind, LiveServo, SafetyConfig, StopReason, TripReason};
use hvcmm::math::{Point, Vector};
use live_support::rust_device::PressDevice;

/// The servo threads of these tests run at real-time priority and spin for their deadlines:
/// run one test at a time, or on a 2-core machine they starve each other and trip the
/// watchdog for the wrong reason.
fn serial() -> std::sync::MutexGuard<'static, ()> {
    static LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    LOCK.lock().unwrap_or_else(|e| e.into_inner())
}

fn config(heartbeat: Option<f64>) -> LiveConfig {
    LiveConfig {
        safety: SafetyConfig {
            ramp_s: 0.1,
            overrun_limit_s: 0.05,
            stall_timeout_s: 0.03,
            heartbeat_timeout_s: heartbeat,
            ..Default::default()
        },
        realtime_priority: None,
        watch_ctrl_c: false,
        log: false,
        ..Default::default()
    }
}

/// Above the high step, pressing 4 mm deep after 100 ticks.
fn press() -> (
    PressDevice,
    std::sync::Arc<std::sync::Mutex<live_support::rust_device::Log>>,
    hvcmm::haptics::HapticScene,
) {
    let s = sample_session().unwrap();
    let top = s.scene.part_pose * Point::new(20.0, 30.0, 38.0);
    let down = s.scene.part_pose * Vector::new(0.0, 0.0, -6.0);
    let (d, log) = PressDevice::new(top, down, 100);
    (d, log, s.scene)
}

fn wait_for(mut cond: impl FnMut() -> bool, what: &str) {
    let t0 = Instant::now();
    while !cond() {
        assert!(
            t0.elapsed() < Duration::from_secs(5),
            "timed out waiting for {what}"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
}

#[test]
fn a_panic_in_the_loop_ends_at_zero_force_with_the_device_stopped() {
    let _one_at_a_time = serial();
    let (mut dev, log, scene) = press();
    dev.panic_at = Some(400);
    let servo = LiveServo::spawn(Box::new(dev), scene, config(None)).unwrap();
    let report = servo.wait();
    match &report.stopped {
        StopReason::Panic(m) => assert!(m.contains("tick 400"), "{m}"),
        other => panic!("stopped: {other}"),
    }
    let log = log.lock().unwrap();
    assert!(log.started && log.stopped);
    assert!(
        log.forces[350].norm() > 0.5,
        "it was pressing: {}",
        log.forces[350]
    );
    let tail = &log.forces[400..];
    assert!(
        !tail.is_empty() && tail.iter().all(|f| f.norm() == 0.0),
        "{tail:?}"
    );
}

#[test]
fn a_lost_heartbeat_cuts_the_force_and_says_why() {
    let _one_at_a_time = serial();
    let (dev, log, scene) = press();
    let mut servo = LiveServo::spawn(Box::new(dev), scene, config(Some(0.1))).unwrap();
    let t0 = Instant::now();
    while t0.elapsed() < Duration::from_millis(400) {
        servo.heartbeat();
        std::thread::sleep(Duration::from_millis(5));
    }
    let pressing = servo.snapshot();
    assert!(
        pressing.force.norm() > 0.5,
        "pressing while the UI beats: {}",
        pressing.force
    );
    let mut cut = None;
    wait_for(
        || {
            while let Some(e) = servo.next_event() {
                if let LiveEventKind::ForceCut(r) = e.kind {
                    cut = Some((r, e.tick));
                }
            }
            cut.is_some()
        },
        "the force cut",
    );
    let (reason, tick) = cut.unwrap();
    assert_eq!(reason, TripReason::UiLost);
    std::thread::sleep(Duration::from_millis(50));
    assert_eq!(servo.snapshot().force, Vector::zeros());
    let report = servo.stop();
    assert_eq!(report.stopped, StopReason::Requested);
    let log = log.lock().unwrap();
    assert!(log.forces[tick as usize..].iter().all(|f| f.norm() == 0.0));
    assert!(log.stopped);
}

#[test]
fn dropping_the_handle_stops_the_servo_at_zero_force() {
    let _one_at_a_time = serial();
    let (dev, log, scene) = press();
    let servo = LiveServo::spawn(Box::new(dev), scene, config(None)).unwrap();
    wait_for(|| log.lock().unwrap().forces.len() > 300, "300 ticks");
    drop(servo);
    let log = log.lock().unwrap();
    assert!(log.stopped, "the device was stopped before drop returned");
    assert!(log.forces[250].norm() > 0.5);
    assert_eq!(*log.forces.last().unwrap(), Vector::zeros());
}

#[test]
fn a_click_in_contact_reaches_the_queue_with_its_contact() {
    let _one_at_a_time = serial();
    let (mut dev, _log, scene) = press();
    dev.button = 200..250;
    let mut servo = LiveServo::spawn(Box::new(dev), scene, config(None)).unwrap();
    let mut seen = Vec::new();
    wait_for(
        || {
            while let Some(e) = servo.next_event() {
                seen.push(e);
            }
            seen.iter()
                .any(|e| e.kind == LiveEventKind::Servo(ServoEvent::ButtonUp))
        },
        "the button release",
    );
    let down = seen
        .iter()
        .find(|e| e.kind == LiveEventKind::Servo(ServoEvent::ButtonDown))
        .expect("a ButtonDown event");
    assert_eq!(down.tick, 201, "ticks count from 1");
    let Contact::Tip(c) = down.contact else {
        panic!("click without tip contact: {:?}", down.contact);
    };
    assert!(
        (c.point_part.z - 35.0).abs() < 1e-6,
        "on the high step's top: {}",
        c.point_part
    );
    assert!(seen.iter().any(|e| matches!(
        e.kind,
        LiveEventKind::Servo(ServoEvent::ContactBegin { .. })
    )));
    servo.stop();
}

#[test]
fn scene_swaps_reach_the_servo_and_old_scenes_are_freed_here() {
    let _one_at_a_time = serial();
    let s = sample_session().unwrap();
    // hold in free space 20 mm above the part: no force until a magnet appears nearby
    let hold = s.scene.part_pose * Point::new(20.0, 30.0, 55.0);
    let (dev, _log) = PressDevice::new(hold, Vector::zeros(), 1);
    let base = s.scene.clone();
    let mut servo = LiveServo::spawn(Box::new(dev), s.scene, config(None)).unwrap();
    wait_for(|| servo.snapshot().tick > 150, "ramped up");
    assert_eq!(servo.snapshot().desired_force, Vector::zeros());
    let mut magnet = base.clone();
    magnet.magnetic_points = vec![hold + Vector::new(0.5, 0.0, 0.0)];
    servo.publish_scene(magnet);
    wait_for(
        || servo.snapshot().desired_force.x > 0.0,
        "the magnet's pull",
    );
    servo.publish_scene(base);
    wait_for(
        || servo.snapshot().desired_force == Vector::zeros(),
        "the magnet gone",
    );
    wait_for(
        || servo.scenes().collect() == 0,
        "old scenes released by the servo",
    );
    servo.stop();
}
