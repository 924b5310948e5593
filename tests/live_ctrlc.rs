//! Ctrl-C (a real SIGINT to this process) stops the servo at zero force. Its own test
//! binary: the handler and its flag are process-wide.

mod live_support;

use std::time::Duration;

use hvcmm::live::sample_scene::sample_session;
use hvcmm::live::{LiveConfig, LiveServo, StopReason};
use hvcmm::math::{Point, Vector};
use live_support::rust_device::PressDevice;

#[test]
fn sigint_stops_the_servo_with_zero_force() {
    let s = sample_session().unwrap();
    let top = s.scene.part_pose * Point::new(20.0, 30.0, 38.0);
    let (dev, log) = PressDevice::new(top, s.scene.part_pose * Vector::new(0.0, 0.0, -6.0), 100);
    let config = LiveConfig {
        watch_ctrl_c: true,
        ..live_support::test_config(10.0, 0.05)
    };
    let servo = LiveServo::spawn(Box::new(dev), s.scene, config).unwrap();
    std::thread::sleep(Duration::from_millis(400));
    // SAFETY: raising a signal whose handler the servo installed.
    assert_eq!(unsafe { libc::raise(libc::SIGINT) }, 0);
    let report = servo.wait();
    assert_eq!(report.stopped, StopReason::CtrlC);
    assert!(report.ticks < 5000, "stopped long before the 10 s duration");
    let log = log.lock().unwrap();
    assert!(log.forces[300].norm() > 0.5, "it was pressing");
    assert_eq!(*log.forces.last().unwrap(), Vector::zeros());
    assert!(log.stopped);
}
