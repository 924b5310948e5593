//! `hvcmm window-bench` under Xvfb on the software renderer: a generated 200k-triangle
//! freeform part is orbited, then held still. The frames are all drawn, every stage is
//! reported, and the part drawn while the view moves is a display level of detail with a
//! fraction of the part's triangles, the full mesh when still. No frame rate is asserted
//! (machines differ). Skips with a note when Xvfb is missing, unless HVCMM_REQUIRE_GPU.

mod xvfb_support;

use std::process::Stdio;

use std::io::Read;
use std::time::Duration;

use xvfb_support::{app_command, have, never_ready, ready_geometry, skip, stdout_lines, Reap};

/// The number after `key` in the output.
fn number_after(out: &str, key: &str) -> Option<f64> {
    let at = out.find(key)? + key.len();
    out[at..]
        .split(|c: char| !(c.is_ascii_digit() || c == '.'))
        .find(|t| !t.is_empty())?
        .parse()
        .ok()
}

#[test]
fn window_bench_orbits_a_large_part_at_a_coarse_level_and_draws_it_whole_when_still() {
    let required = skip::required(skip::REQUIRE_GPU);
    if !have("Xvfb") {
        skip::absent(skip::REQUIRE_GPU, "Xvfb is needed");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let mesh = hvcmm::bench::parts::freeform(200_000);
    let part = dir.path().join("freeform_200k.stl");
    std::fs::write(&part, hvcmm::geometry::stl_write::binary_stl(&mesh)).unwrap();
    let xvfb = xvfb_support::start_xvfb(dir.path(), 70, "1024x768x24");
    let (frames, still) = (24, 6);
    let out = app_command(&xvfb, &dir.path().join("state"))
        .arg("window-bench")
        .arg(&part)
        .args([
            "--frames",
            &frames.to_string(),
            "--still",
            &still.to_string(),
        ])
        .args(["--size", "800x500", "--orbit"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .output()
        .expect("hvcmm runs");
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    if !out.status.success() {
        if !required && (err.contains("adapter") || err.contains("surface")) {
            eprintln!("note: window bench skipped, no adapter for the window: {err}");
            return;
        }
        panic!("window-bench failed: {err}\n{text}");
    }
    assert!(
        text.contains(&format!("hvcmm: {frames} frames")),
        "not every frame drawn:\n{text}"
    );
    for stage in ["tick", "ui", "scene", "egui", "present"] {
        assert!(
            text.contains(&format!("{stage} ")),
            "no {stage} stage:\n{text}"
        );
    }
    assert!(text.contains("cpu ms per frame"), "{text}");
    let n = mesh.triangles.len() as f64;
    let moving = number_after(&text, "drawn while moving ").expect("moving frames");
    let whole = number_after(&text, "drawn while still ").expect("still frames");
    assert!(
        moving > 1000.0 && moving * 3.0 < n,
        "{moving} triangles drawn while orbiting a {n}-triangle part:\n{text}"
    );
    assert_eq!(whole, n, "the full mesh is drawn when still:\n{text}");
}

#[test]
fn a_window_held_still_over_the_part_draws_its_scene_only_while_the_stylus_settles() {
    // The live mouse stylus presses the sample part under the mouse, held still; its servo
    // settles by fractions of a pixel, which must not redraw the picture each frame.
    let required = skip::required(skip::REQUIRE_GPU);
    if !(have("Xvfb") && have("xdotool")) {
        skip::absent(skip::REQUIRE_GPU, "Xvfb and xdotool are needed");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let xvfb = xvfb_support::start_xvfb(dir.path(), 71, "1400x1000x24");
    let frames = 400;
    let mut app = Reap(
        app_command(&xvfb, &dir.path().join("state"))
            .arg("window-bench")
            .arg(hvcmm::document::sample_part_path())
            .args(["--frames", &frames.to_string(), "--size", "1280x800"])
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("hvcmm starts"),
    );
    let rx = stdout_lines(&mut app);
    let ready = loop {
        match rx.recv_timeout(Duration::from_secs(60)) {
            Ok(l) if l.contains("window ready") => break Some(l),
            Ok(_) => {}
            Err(_) => break None,
        }
    };
    let Some(ready) = ready else {
        let mut err = String::new();
        if let Some(mut e) = app.0.stderr.take() {
            let _ = e.read_to_string(&mut err);
        }
        never_ready(required, &err, "the idle window bench");
        return;
    };
    // The part fills the middle of the picture (the panels are at the sides): without the
    // quarter-pixel rule the scene was drawn in 56 of these 400 frames, with it in 12.
    let (x, y, w, h) = ready_geometry(&ready);
    let (cx, cy) = (x + w / 2, y + h / 2);
    std::thread::sleep(Duration::from_millis(500));
    for (dx, dy) in [(0, 0), (1, 1), (0, 1)] {
        let st = std::process::Command::new("xdotool")
            .env("DISPLAY", &xvfb.name)
            .args(["mousemove", &(cx + dx).to_string(), &(cy + dy).to_string()])
            .status()
            .unwrap();
        assert!(st.success(), "xdotool failed");
        std::thread::sleep(Duration::from_millis(300));
    }
    let mut text = String::new();
    while let Ok(l) = rx.recv_timeout(Duration::from_secs(120)) {
        text.push_str(&l);
        text.push('\n');
    }
    let status = app.0.wait().unwrap();
    assert!(status.success(), "window-bench failed:\n{text}");
    let scene = number_after(&text, "scene drawn ").expect("scene draws reported");
    let drawn = number_after(&text, "frames drawn ").expect("drawn frames reported");
    assert!(
        scene <= 30.0,
        "the scene was drawn {scene} times in {frames} frames held still:\n{text}"
    );
    assert!(
        drawn < 0.3 * frames as f64,
        "{drawn} of {frames} frames drew:\n{text}"
    );
}
