//! The live servo thread driving the vendor stubs on the bundled sample part: forces are
//! ramped at start, never above the device maximum, zero at the end, cut (and kept at zero)
//! after a device stall, and cut by the watchdog on an overrun.

mod live_support;

use std::time::Duration;

use hvcmm::device::dhd::{DhdDevice, DhdOptions};
use hvcmm::device::mapping::WorkspaceMap;
use hvcmm::device::openhaptics::{HdDevice, HdOptions};
use hvcmm::device::raw::MappedDevice;
use hvcmm::device::HapticDevice;
use hvcmm::live::sample_scene::sample_session;
use hvcmm::live::{
    LiveConfig, LiveEvent, LiveEventKind, LiveServo, ServoReport, StopReason, TripReason,
};
use hvcmm::math::{Point, Vector};
use live_support::{build_stub, norm, Stub};

/// The servo threads of these tests run at real-time priority and spin for their deadlines:
/// run one test at a time, or on a 2-core machine they starve each other and trip the
/// watchdog for the wrong reason.
fn serial() -> std::sync::MutexGuard<'static, ()> {
    static LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    LOCK.lock().unwrap_or_else(|e| e.into_inner())
}

const RAMP_S: f64 = 0.5;

fn config(seconds: f64, overrun_limit_s: f64) -> LiveConfig {
    let mut c = live_support::test_config(seconds, overrun_limit_s);
    c.safety.ramp_s = RAMP_S;
    c
}

/// Runs the servo to its end, collecting every event.
fn run_to_end(mut servo: LiveServo) -> (Vec<LiveEvent>, ServoReport) {
    let mut events = Vec::new();
    while servo.is_running() {
        while let Some(e) = servo.next_event() {
            events.push(e);
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    while let Some(e) = servo.next_event() {
        events.push(e);
    }
    (events, servo.wait())
}

enum Vendor {
    Dhd,
    Hd,
}

/// A device whose workspace origin sits 2 mm above the high step's top (part frame
/// (20, 30, 38); tip radius 1 mm, top at z = 35) and whose stub presses 6 mm straight
/// down in 100 ticks, ending 4 mm deep, then holds: the core asks for 1.4 N there.
fn pressing_device(
    vendor: Vendor,
    stub: &Stub,
) -> (Box<dyn HapticDevice>, hvcmm::haptics::HapticScene) {
    let s = sample_session().unwrap();
    let origin = s.scene.part_pose * Point::new(20.0, 30.0, 38.0);
    let down = s.scene.part_pose * Vector::new(0.0, 0.0, -6.0);
    let dev: Box<dyn HapticDevice> = match vendor {
        Vendor::Dhd => {
            let map = WorkspaceMap::dhd(origin.coords);
            let d = map.force_to_device(&down) / 1000.0; // metres
            stub.set_motion([0.0; 3], [d.x, d.y, d.z], 100);
            Box::new(MappedDevice::new(
                DhdDevice::new(DhdOptions {
                    library: Some(stub.path.clone()),
                    fallback_max_force: None,
                }),
                map,
            ))
        }
        Vendor::Hd => {
            let map = WorkspaceMap::openhaptics(origin.coords);
            let d = map.force_to_device(&down); // mm
            stub.set_motion([0.0; 3], [d.x, d.y, d.z], 100);
            Box::new(MappedDevice::new(
                HdDevice::new(HdOptions {
                    library: Some(stub.path.clone()),
                    fallback_max_force: None,
                }),
                map,
            ))
        }
    };
    (dev, s.scene)
}

fn check_ramp_cap_and_end(stub: &Stub, report: &ServoReport, max: f64) {
    assert_eq!(report.stopped, StopReason::DurationReached);
    let rec = stub.forces();
    assert!(rec.len() > 500, "{} forces", rec.len());
    assert_eq!(
        stub.over_max(),
        0,
        "a force above the device maximum was sent"
    );
    let mut peak: f64 = 0.0;
    for (tick, t, f) in &rec {
        let n = norm(f);
        assert!(n <= max + 1e-9, "tick {tick}: {n} N");
        // the servo's clock starts after the device opened, so its gain ≤ t / ramp
        assert!(
            n <= max * (t / RAMP_S).min(1.0) + 1e-9,
            "tick {tick} at {t:.4} s: {n} N, not ramped"
        );
        peak = peak.max(n);
    }
    assert!(
        peak > 0.95 * max,
        "the press reached the cap after the ramp: {peak}"
    );
    assert!((report.max_force_n - peak).abs() < 1e-9);
    assert_eq!(norm(&rec.last().unwrap().2), 0.0, "zero force at the end");
}

#[test]
fn dhd_servo_ramps_caps_and_ends_at_zero() {
    let _one_at_a_time = serial();
    let stub = build_stub("dhd_stub.c", "libdhd.so");
    stub.set_max_force(1.0);
    let (dev, scene) = pressing_device(Vendor::Dhd, &stub);
    let servo = LiveServo::spawn(dev, scene, config(1.0, 0.05)).unwrap();
    let (_, report) = run_to_end(servo);
    check_ramp_cap_and_end(&stub, &report, 1.0);
    assert_eq!(stub.state() & 0b1011, 0b1000, "closed with forces disabled");
}

#[test]
fn openhaptics_servo_ramps_caps_and_ends_at_zero() {
    let _one_at_a_time = serial();
    let stub = build_stub("hd_stub.c", "libHD.so");
    stub.set_max_force(1.0);
    let (dev, scene) = pressing_device(Vendor::Hd, &stub);
    let servo = LiveServo::spawn(dev, scene, config(1.0, 0.05)).unwrap();
    let (_, report) = run_to_end(servo);
    check_ramp_cap_and_end(&stub, &report, 1.0);
    assert_eq!(
        stub.state() & 0b1111,
        0b1000,
        "scheduler stopped, device disabled"
    );
}

fn cut_reasons(events: &[LiveEvent]) -> Vec<TripReason> {
    events
        .iter()
        .filter_map(|e| match e.kind {
            LiveEventKind::ForceCut(r) => Some(r),
            _ => None,
        })
        .collect()
}

/// The stall tests' common check: full force while pressing in ticks 600..700 (before the
/// stall at 700), then zero force in every one of the (> 200) records from `zero_from` on.
fn assert_full_force_then_zero(rec: &[(i32, f64, [f64; 3])], zero_from: i32) {
    let before = rec
        .iter()
        .filter(|r| (600..700).contains(&r.0))
        .map(|r| norm(&r.2));
    assert!(
        before.fold(0.0, f64::max) > 0.95,
        "pressing at full force before the stall"
    );
    let after: Vec<_> = rec.iter().filter(|r| r.0 >= zero_from).collect();
    assert!(after.len() > 200);
    assert!(
        after.iter().all(|r| norm(&r.2) == 0.0),
        "force after the stall"
    );
}

#[test]
fn dhd_stall_cuts_the_force_and_it_stays_cut_while_pressing() {
    let _one_at_a_time = serial();
    let stub = build_stub("dhd_stub.c", "libdhd.so");
    stub.set_max_force(1.0);
    stub.set_stall(700, 100);
    let (dev, scene) = pressing_device(Vendor::Dhd, &stub);
    let servo = LiveServo::spawn(dev, scene, config(1.2, 0.05)).unwrap();
    let (events, _) = run_to_end(servo);
    assert_eq!(
        cut_reasons(&events),
        vec![TripReason::DeviceFault { code: -1 }]
    );
    // 30 ms stall timeout: by 60 ticks into the stall the force is zero, and stays zero
    // (the HIP still presses 4 mm deep: no re-arm until the force would be small)
    assert_full_force_then_zero(&stub.forces(), 760);
}

#[test]
fn openhaptics_stall_cuts_the_force() {
    let _one_at_a_time = serial();
    let stub = build_stub("hd_stub.c", "libHD.so");
    stub.set_max_force(1.0);
    stub.set_stall(700, 100);
    let (dev, scene) = pressing_device(Vendor::Hd, &stub);
    let servo = LiveServo::spawn(dev, scene, config(1.2, 0.05)).unwrap();
    let (events, _) = run_to_end(servo);
    assert_eq!(cut_reasons(&events), vec![TripReason::DeviceStalled]);
    // the scheduler ran no frame during the stall; every frame after it sends zero
    assert_full_force_then_zero(&stub.forces(), 800);
}

#[test]
fn watchdog_cuts_the_force_on_an_overrun() {
    let _one_at_a_time = serial();
    let stub = build_stub("dhd_stub.c", "libdhd.so");
    stub.set_max_force(1.0);
    // tick 600's dhdGetPosition blocks 40 ms; the limit is 20 ms here (2 ms by default,
    // raised so the shared test machine's own hiccups cannot trip it first)
    stub.set_block(600, 40);
    let (dev, scene) = pressing_device(Vendor::Dhd, &stub);
    let servo = LiveServo::spawn(dev, scene, config(1.0, 0.02)).unwrap();
    let (events, report) = run_to_end(servo);
    assert_eq!(cut_reasons(&events), vec![TripReason::Overrun]);
    assert!(report.timing.overruns >= 1);
    let rec = stub.forces();
    let at = |tick: i32| {
        rec.iter()
            .find(|r| r.0 == tick)
            .map(|r| norm(&r.2))
            .unwrap()
    };
    assert!(at(599) > 0.95, "full force before");
    assert_eq!(at(600), 0.0, "the overrunning tick sends zero");
    assert!(rec.iter().filter(|r| r.0 > 600).all(|r| norm(&r.2) == 0.0));
}
