//! Issue 5's "done means", done by a mouse: the real application under Xvfb, driven with
//! `xdotool` (pointer moves and clicks only, no keys). From the bundled part it walks the
//! file list to `../shared/testdata/parts`, opens `rear_case.stl`, clicks six points on
//! the part, links, checks, bypasses, exports DMIS, saves, reopens the saved plan and saves
//! again: the two saves are identical, the DMIS program has the six points, and a
//! screenshot shows the MP markers where the camera projects them. Button positions come
//! from the window itself (`--report-ui`). Skips with a note without Xvfb, xdotool or
//! ImageMagick's `import`, unless HVCMM_REQUIRE_GPU is set.

mod xvfb_support;

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};
use std::sync::mpsc::Receiver;
use std::time::{Duration, Instant};

use hvcmm::app::session::Session;
use hvcmm::app::stylus::touch_along_ray;
use hvcmm::geometry::Units;
use hvcmm::plan::capture::{capture_click, ClickOutcome};
use hvcmm::render::shot::{framed_camera, machine_aabb};
use hvcmm::render::ViewPreset;
use xvfb_support::{have, Reap};

/// The application's stdout, with the widget positions it reported.
struct Ui {
    rx: Receiver<String>,
    widgets: std::collections::BTreeMap<String, (i64, i64)>,
    messages: Vec<String>,
    display: String,
    origin: (i64, i64),
}

impl Ui {
    fn take(&mut self, line: String) {
        if let Some(rest) = line.strip_prefix("hvcmm: widget ") {
            if let Some(name) = rest.strip_suffix(" gone") {
                self.widgets.remove(name);
            } else if let Some((name, at)) = rest.rsplit_once(" at ") {
                let (x, y) = at.split_once(',').unwrap();
                let p = (x.parse().unwrap(), y.parse().unwrap());
                self.widgets.insert(name.to_string(), p);
            }
        } else if let Some(m) = line.strip_prefix("hvcmm: message ") {
            self.messages.push(m.to_string());
        }
    }

    /// Waits for a message containing `what` (after the ones already seen).
    fn wait_message(&mut self, what: &str, timeout: Duration) -> Option<String> {
        let t0 = Instant::now();
        let from = self.messages.len();
        loop {
            if let Some(m) = self.messages[from..].iter().find(|m| m.contains(what)) {
                return Some(m.clone());
            }
            let left = timeout.checked_sub(t0.elapsed())?;
            match self.rx.recv_timeout(left) {
                Ok(l) => self.take(l),
                Err(_) => return None,
            }
        }
    }

    /// Takes what the application printed so far, waiting `settle`.
    fn drain(&mut self, settle: Duration) {
        let t0 = Instant::now();
        while let Some(left) = settle.checked_sub(t0.elapsed()) {
            match self.rx.recv_timeout(left) {
                Ok(l) => self.take(l),
                Err(_) => break,
            }
        }
    }

    fn mouse(&self, x: i64, y: i64) {
        let (x, y) = (self.origin.0 + x, self.origin.1 + y);
        let st = Command::new("xdotool")
            .env("DISPLAY", &self.display)
            .args(["mousemove", &x.to_string(), &y.to_string()])
            .args(["sleep", "0.3", "click", "1"])
            .status()
            .unwrap();
        assert!(st.success(), "xdotool failed");
    }

    /// Clicks the named button once the window has shown it.
    fn click(&mut self, name: &str) {
        let t0 = Instant::now();
        while !self.widgets.contains_key(name) {
            assert!(
                t0.elapsed() < Duration::from_secs(30),
                "no widget {name}; have {:?}",
                self.widgets.keys().collect::<Vec<_>>()
            );
            if let Ok(l) = self.rx.recv_timeout(Duration::from_millis(200)) {
                self.take(l);
            }
        }
        let (x, y) = self.widgets[name];
        self.mouse(x, y);
    }
}

#[test]
fn a_person_with_a_mouse_opens_a_testdata_part_plans_six_points_and_gets_it_back() {
    let required = std::env::var_os("HVCMM_REQUIRE_GPU").is_some();
    let parts = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/testdata/parts"
    ));
    if !(have("Xvfb") && have("import") && have("xdotool") && parts.exists()) {
        assert!(
            !required,
            "HVCMM_REQUIRE_GPU is set but Xvfb, xdotool, import or testdata is missing"
        );
        eprintln!("note: person test skipped: needs Xvfb, xdotool, import and ../shared/testdata");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let _xvfb = xvfb_support::start_xvfb(dir.path(), 250, "1500x1100x24");
    let display = _xvfb.name.clone();
    let runtime = _xvfb.runtime.clone();
    let (w, h) = (1400u32, 1000u32);
    let mut app = Reap(
        Command::new(env!("CARGO_BIN_EXE_hvcmm"))
            .args(["--report-ui", "--size", &format!("{w}x{h}")])
            .current_dir(dir.path())
            .env("DISPLAY", &display)
            .env("XDG_RUNTIME_DIR", &runtime)
            .env("XDG_STATE_HOME", dir.path().join("state"))
            .env(
                "WGPU_BACKEND",
                std::env::var("WGPU_BACKEND").unwrap_or("vulkan".into()),
            )
            .stdout(Stdio::piped())
            .stderr(std::fs::File::create(dir.path().join("stderr.txt")).unwrap())
            .spawn()
            .expect("hvcmm starts"),
    );
    let stdout = app.0.stdout.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            let _ = tx.send(line);
        }
    });
    let mut ui = Ui {
        rx,
        widgets: Default::default(),
        messages: Vec::new(),
        display: display.clone(),
        origin: (0, 0),
    };
    let ready = loop {
        match ui.rx.recv_timeout(Duration::from_secs(120)) {
            Ok(l) if l.contains("window ready") => break Some(l),
            Ok(l) => ui.take(l),
            Err(_) => break None,
        }
    };
    let Some(ready) = ready else {
        let err = std::fs::read_to_string(dir.path().join("stderr.txt")).unwrap_or_default();
        assert!(!required, "the window never became ready: {err}");
        eprintln!("note: person test skipped, the window did not open");
        return;
    };
    let nums: Vec<i64> = ready
        .split(|c: char| !c.is_ascii_digit() && c != '-')
        .filter_map(|t| t.parse().ok())
        .collect();
    ui.origin = (nums[1], nums[2]);
    // Walk the file list from assets/ to ../shared/testdata/parts and open a part.
    for step in [
        "file:..",
        "file:..",
        "file:shared/",
        "file:testdata/",
        "file:parts/",
    ] {
        ui.click(step);
        // The listing changes in the next frames.
        ui.drain(Duration::from_millis(600));
    }
    ui.click("file:rear_case.stl");
    let opened = ui.wait_message("opened", Duration::from_secs(60));
    assert!(
        opened
            .as_deref()
            .is_some_and(|m| m.contains("rear_case.stl")),
        "{opened:?} {:?}",
        ui.messages
    );
    // Six clicks on the part where the window's camera (iso, fitted) shows it.
    let part = parts.join("rear_case.stl");
    let s = Session::open_part(&part, Units::Mm).unwrap();
    let cam = framed_camera(&s.scene, ViewPreset::Iso, [w, h]);
    let bb = machine_aabb(&s.scene);
    let panel = ui
        .widgets
        .get("Export DMIS")
        .map_or(400, |p| p.0 - 100)
        .max(400);
    // Pixels where the mouse stylus would capture (the app's own touch and capture on
    // a scratch plan; the window decides for itself when clicked).
    let mut scratch = s.plan.clone();
    let mut candidates = Vec::new();
    for fy in [0.5, 0.35, 0.65, 0.2, 0.8, 0.1, 0.9] {
        for fx in [0.3, 0.7, 0.5, 0.2, 0.8, 0.4, 0.6, 0.1, 0.9] {
            let frac = hvcmm::math::Vector::new(fx, fy, 1.0);
            let p = bb.min + (bb.max - bb.min).component_mul(&frac);
            let Some([x, y, _]) = cam.project(&p, w, h) else {
                continue;
            };
            let (x, y) = (x.round(), y.round());
            if x < panel as f64 || y < 40.0 || y > h as f64 - 40.0 {
                continue;
            }
            let (o, d) = cam.ray(x, y, w, h);
            let Some(t) = touch_along_ray(&s.scene, &o, &d) else {
                continue;
            };
            if matches!(
                capture_click(&mut scratch, &t.contact),
                ClickOutcome::Captured(_)
            ) {
                candidates.push((x as i64, y as i64));
            }
        }
    }
    assert!(candidates.len() >= 6, "{candidates:?}");
    let mut captured = 0;
    for (x, y) in candidates {
        if captured == 6 {
            break;
        }
        ui.mouse(x, y);
        if ui
            .wait_message(
                &format!("captured MP{:03}", captured + 1),
                Duration::from_secs(4),
            )
            .is_some()
        {
            captured += 1;
        }
    }
    assert_eq!(captured, 6, "{:?}", ui.messages);
    ui.click("Link");
    assert!(
        ui.wait_message("linked 5", Duration::from_secs(20))
            .is_some(),
        "{:?}",
        ui.messages
    );
    ui.click("Check path");
    let checked = ui.wait_message("checked:", Duration::from_secs(120));
    assert!(checked.is_some(), "{:?}", ui.messages);
    ui.click("Auto bypass");
    let bypassed = ui.wait_message("automatic bypass", Duration::from_secs(120));
    assert!(bypassed.is_some(), "{:?}", ui.messages);
    ui.click("Export DMIS");
    assert!(
        ui.wait_message("wrote", Duration::from_secs(20)).is_some(),
        "{:?}",
        ui.messages
    );
    ui.click("Save plan");
    assert!(
        ui.wait_message("saved", Duration::from_secs(20)).is_some(),
        "{:?}",
        ui.messages
    );
    let plan_file = dir.path().join("plan.ron");
    let first = std::fs::read_to_string(&plan_file).expect("plan.ron saved");
    let dmis = std::fs::read_to_string(dir.path().join("program.dmi")).expect("program.dmi");
    assert!(dmis.matches("PTMEAS").count() >= 6, "{dmis}");
    let plan = hvcmm::project::load_plan(&plan_file).unwrap();
    assert_eq!(plan.points.len(), 6);
    assert_eq!(plan.legs.len(), 5);
    // Reopen the saved plan and save it again: the same file.
    ui.click("Open saved plan");
    assert!(
        ui.wait_message("opened plan.ron", Duration::from_secs(60))
            .is_some(),
        "{:?}",
        ui.messages
    );
    ui.drain(Duration::from_millis(800));
    let shot = dir.path().join("shot.png");
    let st = Command::new("import")
        .args(["-display", &display, "-window", "root"])
        .arg(&shot)
        .status()
        .unwrap();
    assert!(st.success());
    ui.click("Save plan");
    assert!(
        ui.wait_message("saved", Duration::from_secs(20)).is_some(),
        "{:?}",
        ui.messages
    );
    let second = std::fs::read_to_string(&plan_file).unwrap();
    assert_eq!(first, second, "reopened and saved again: the same plan");
    drop(app);
    if let Some(d) = std::env::var_os("HVCMM_SHOT_DIR") {
        std::fs::copy(&shot, Path::new(&d).join("person.png")).unwrap();
    }
    // The screenshot of the reopened plan: orange MP markers where they project.
    let img = image_rgb(&shot);
    let pose = s.scene.part_pose;
    let orange = plan
        .points
        .iter()
        .filter(|m| {
            let Some([x, y, _]) = cam.project(&(pose * m.point), w, h) else {
                return false;
            };
            let (cx, cy) = (
                ui.origin.0 + x.round() as i64,
                ui.origin.1 + y.round() as i64,
            );
            (-3..=3).any(|dy| {
                (-3..=3).any(|dx| {
                    img.at(cx + dx, cy + dy)
                        .is_some_and(|(r, g, b)| r > 150 && r > g + 40 && g > b + 20)
                })
            })
        })
        .count();
    assert!(orange >= 4, "only {orange} of 6 MP markers visible");
}

struct Rgb {
    w: i64,
    h: i64,
    ch: usize,
    buf: Vec<u8>,
}

impl Rgb {
    fn at(&self, x: i64, y: i64) -> Option<(i32, i32, i32)> {
        if x < 0 || y < 0 || x >= self.w || y >= self.h {
            return None;
        }
        let i = ((y * self.w + x) as usize) * self.ch;
        Some((
            self.buf[i] as i32,
            self.buf[i + 1] as i32,
            self.buf[i + 2] as i32,
        ))
    }
}

fn image_rgb(path: &Path) -> Rgb {
    let decoder = png::Decoder::new(BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    Rgb {
        w: info.width as i64,
        h: info.height as i64,
        ch: info.color_type.samples(),
        buf,
    }
}
