//! The servo loop allocates nothing once running: a counting allocator keeps a per-thread
//! count, and the device (which runs on the servo thread) reads that thread's count at two
//! ticks while the servo presses, clicks, swaps scenes and writes snapshots and events.

mod live_support;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;

use hvcmm::device::{DeviceFault, DeviceSample, HapticDevice};
use hvcmm::live::sample_scene::sample_session;
use hvcmm::live::LiveServo;
use hvcmm::math::{Point, Vector};

struct Counting;
thread_local! {
    static THREAD_ALLOCS: Cell<u64> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let _ = THREAD_ALLOCS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        let _ = THREAD_ALLOCS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Presses, clicks every 200 ticks, and records the servo thread's allocation count at
/// ticks 300 and 2300.
struct Probe {
    top: Point,
    down: Vector,
    n: u64,
    at_300: Arc<AtomicU64>,
    at_2300: Arc<AtomicU64>,
}

impl HapticDevice for Probe {
    fn name(&self) -> &str {
        "probe"
    }
    fn read(&mut self) -> Result<Option<DeviceSample>, DeviceFault> {
        let k = self.n;
        self.n += 1;
        let count = THREAD_ALLOCS.with(|c| c.get());
        if k == 300 {
            self.at_300.store(count, Ordering::SeqCst);
        }
        if k == 2300 {
            self.at_2300.store(count, Ordering::SeqCst);
        }
        let s = ((k % 400) as f64 / 100.0).min(1.0);
        Ok(Some(DeviceSample {
            t: k as f64 * 1e-3,
            position: self.top + self.down * s,
            velocity: self.down * 10.0,
            buttons: u32::from(k % 200 > 150),
        }))
    }
    fn send_force(&mut self, _: Vector) -> Result<(), DeviceFault> {
        Ok(())
    }
    fn max_force(&self) -> f64 {
        3.3
    }
}

#[test]
fn the_running_servo_loop_allocates_nothing() {
    let s = sample_session().unwrap();
    let at_300 = Arc::new(AtomicU64::new(u64::MAX));
    let at_2300 = Arc::new(AtomicU64::new(u64::MAX - 1));
    let probe = Probe {
        top: s.scene.part_pose * Point::new(20.0, 30.0, 38.0),
        down: s.scene.part_pose * Vector::new(0.0, 0.0, -6.0),
        n: 0,
        at_300: at_300.clone(),
        at_2300: at_2300.clone(),
    };
    let config = live_support::test_config(30.0, 0.05);
    let base = s.scene.clone();
    let mut servo = LiveServo::spawn(Box::new(probe), s.scene, config).unwrap();
    let mut events = 0;
    let mut i = 0;
    while at_2300.load(Ordering::SeqCst) == u64::MAX - 1 && servo.is_running() {
        i += 1;
        std::thread::sleep(Duration::from_millis(100));
        while servo.next_event().is_some() {
            events += 1;
        }
        let mut sc = base.clone();
        sc.magnetic_points = vec![Point::new(i as f64, 0.0, 200.0)];
        servo.publish_scene(sc);
    }
    let report = servo.stop();
    assert!(report.ticks > 2300, "{} ticks", report.ticks);
    assert!(events > 10, "clicks and contacts were queued: {events}");
    let (a, b) = (
        at_300.load(Ordering::SeqCst),
        at_2300.load(Ordering::SeqCst),
    );
    assert_eq!(
        a,
        b,
        "the servo thread allocated {} times in 2000 ticks",
        b.wrapping_sub(a)
    );
}
