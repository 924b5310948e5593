//! A plain Rust test device: presses straight down onto the sample part's high step,
//! logs every force and whether it was stopped, and can panic on a given tick.

use std::sync::{Arc, Mutex};

use hvcmm::device::{DeviceFault, DeviceSample, HapticDevice};
use hvcmm::math::{Point, Vector};

#[derive(Default, Debug)]
pub struct Log {
    pub forces: Vec<Vector>,
    pub started: bool,
    pub stopped: bool,
}

pub struct PressDevice {
    pub top: Point,
    pub down: Vector,
    pub press_ticks: u64,
    pub panic_at: Option<u64>,
    /// Main button held for these ticks.
    pub button: std::ops::Range<u64>,
    pub n: u64,
    pub log: Arc<Mutex<Log>>,
}

impl PressDevice {
    /// Starts at `top`, moves by `down` over `press_ticks`, then holds.
    pub fn new(top: Point, down: Vector, press_ticks: u64) -> (PressDevice, Arc<Mutex<Log>>) {
        let log = Arc::new(Mutex::new(Log::default()));
        (
            PressDevice {
                top,
                down,
                press_ticks,
                panic_at: None,
                button: 0..0,
                n: 0,
                log: log.clone(),
            },
            log,
        )
    }
}

impl HapticDevice for PressDevice {
    fn name(&self) -> &str {
        "press"
    }
    fn start(&mut self) -> Result<(), hvcmm::device::DeviceError> {
        self.log.lock().unwrap().started = true;
        Ok(())
    }
    fn read(&mut self) -> Result<Option<DeviceSample>, DeviceFault> {
        let k = self.n;
        self.n += 1;
        if self.panic_at == Some(k) {
            panic!("test device panics at tick {k}");
        }
        let s = (k as f64 / self.press_ticks.max(1) as f64).min(1.0);
        Ok(Some(DeviceSample {
            t: k as f64 * 1e-3,
            position: self.top + self.down * s,
            velocity: Vector::zeros(),
            buttons: u32::from(self.button.contains(&k)),
        }))
    }
    fn send_force(&mut self, force: Vector) -> Result<(), DeviceFault> {
        self.log.lock().unwrap().forces.push(force);
        Ok(())
    }
    fn max_force(&self) -> f64 {
        3.3
    }
    fn stop(&mut self) {
        self.log.lock().unwrap().stopped = true;
    }
}
