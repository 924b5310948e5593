//! Shared by the window tests: a private Xvfb display with its runtime folder, and a
//! child process that is killed when dropped.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Whether `tool` runs here.
pub fn have(tool: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {tool}")])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .map(|s| s.success())
        .unwrap_or(false)
}

/// A child process killed (and reaped) on drop.
pub struct Reap(pub Child);

impl Drop for Reap {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// A running Xvfb: its display (":N") and a 0700 XDG_RUNTIME_DIR inside `dir`.
pub struct Display {
    pub name: String,
    pub runtime: PathBuf,
    _server: Reap,
}

/// Starts Xvfb on a display number from `base` upwards that has no socket or lock left by
/// an earlier server, with one screen of `screen` ("WxHxD"), and waits for its socket.
pub fn start_xvfb(dir: &Path, base: u32, screen: &str) -> Display {
    let n = (0..200)
        .map(|k| base + (std::process::id() + k) % 200)
        .find(|n| {
            !Path::new(&format!("/tmp/.X11-unix/X{n}")).exists()
                && !Path::new(&format!("/tmp/.X{n}-lock")).exists()
        })
        .expect("a free X display number");
    let name = format!(":{n}");
    let runtime = dir.join("xdg");
    std::fs::create_dir(&runtime).unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&runtime, std::fs::Permissions::from_mode(0o700)).unwrap();
    }
    let server = Reap(
        Command::new("Xvfb")
            .args([name.as_str(), "-screen", "0", screen, "-nolisten", "tcp"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("Xvfb starts"),
    );
    let socket = format!("/tmp/.X11-unix/X{n}");
    let t0 = Instant::now();
    while !Path::new(&socket).exists() && t0.elapsed() < Duration::from_secs(10) {
        std::thread::sleep(Duration::from_millis(50));
    }
    Display {
        name,
        runtime,
        _server: server,
    }
}
