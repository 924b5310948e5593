//! Ctrl-C (and SIGTERM / SIGHUP): a process-wide flag the servo loop checks every tick, so
//! the force goes to zero and the device is released before the process ends.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::OnceLock;

static PRESSED: AtomicBool = AtomicBool::new(false);
static INSTALLED: OnceLock<Result<(), String>> = OnceLock::new();

/// Installs the handler once per process (later calls return the first result). Once it
/// is installed Ctrl-C no longer ends the process by itself: the servo stops, and a
/// program that keeps running should check [`ctrl_c_pressed`] too.
pub fn install_ctrl_c() -> Result<(), String> {
    INSTALLED
        .get_or_init(|| {
            ctrlc::set_handler(|| PRESSED.store(true, Ordering::SeqCst)).map_err(|e| e.to_string())
        })
        .clone()
}

/// True once Ctrl-C (or SIGTERM / SIGHUP) arrived after [`install_ctrl_c`].
pub fn ctrl_c_pressed() -> bool {
    PRESSED.load(Ordering::Relaxed)
}

/// Acts as if Ctrl-C had been pressed (tests, and a GUI's own quit path).
pub fn raise_ctrl_c() {
    PRESSED.store(true, Ordering::SeqCst);
}

/// Clears the flag (tests).
pub fn clear_ctrl_c() {
    PRESSED.store(false, Ordering::SeqCst);
}
