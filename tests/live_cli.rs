//! `hvcmm devices` and `hvcmm device-check`: the JSON's exact shape, on the scripted
//! device and on the DHD stub through `--lib`.

mod live_support;

use std::process::Command;

use live_support::build_stub;

/// Each `device-check` runs a real-time servo thread that spins for its deadlines: one
/// test at a time, so they do not starve each other on a 2-core machine.
fn serial() -> std::sync::MutexGuard<'static, ()> {
    static LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    LOCK.lock().unwrap_or_else(|e| e.into_inner())
}

fn hvcmm(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_hvcmm"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn check_shape(stdout: &str) -> serde_json::Value {
    let v: serde_json::Value = serde_json::from_str(stdout.trim()).expect(stdout);
    let o = v.as_object().unwrap();
    assert_eq!(o.len(), 6, "{stdout}");
    // the keys, in this order, as the text prints them
    let order = [
        "\"rate_hz\":",
        "\"period_us\":{\"p50\":",
        "\"p99\":",
        "\"max\":",
        "\"tick_us\":{\"p50\":",
        "\"overruns\":",
        "\"max_force_n\":",
        "\"stopped\":",
    ];
    let at: Vec<usize> = order
        .iter()
        .map(|k| stdout.find(k).unwrap_or_else(|| panic!("{k} in {stdout}")))
        .collect();
    assert!(at.windows(2).all(|w| w[0] < w[1]), "key order: {stdout}");
    for k in ["period_us", "tick_us"] {
        let p = o[k].as_object().unwrap();
        assert_eq!(p.len(), 3);
        let (p50, p99, max) = (
            p["p50"].as_f64().unwrap(),
            p["p99"].as_f64().unwrap(),
            p["max"].as_f64().unwrap(),
        );
        assert!(p50 <= p99 && p99 <= max, "{k}: {p50} {p99} {max}");
    }
    assert!(o["overruns"].is_u64());
    let rate = o["rate_hz"].as_f64().unwrap();
    assert!((500.0..=1001.0).contains(&rate), "rate {rate}");
    assert_eq!(o["stopped"], "duration reached");
    v
}

#[test]
fn device_check_scripted_prints_the_json_shape() {
    let _one_at_a_time = serial();
    let (ok, out, err) = hvcmm(&["device-check", "--device", "scripted", "--seconds", "1.5"]);
    assert!(ok, "{err}");
    let v = check_shape(&out);
    let p50 = v["period_us"]["p50"].as_f64().unwrap();
    assert!((900.0..=1100.0).contains(&p50), "period p50 {p50} µs");
    // the demo presses the high step's top within the first 1.5 s
    let f = v["max_force_n"].as_f64().unwrap();
    assert!(f <= 3.3, "max force {f}");
    // On a loaded machine a late period (> 2 ms) legitimately cuts the force; only a
    // clean run must have felt the press.
    if v["overruns"].as_u64() == Some(0) {
        assert!(f > 0.0, "max force {f} with no overrun");
    }
    assert!(
        err.contains("hvcmm servo (scripted):"),
        "the priority is logged: {err}"
    );
}

#[test]
fn device_check_dhd_through_lib_and_the_devices_list() {
    let _one_at_a_time = serial();
    let stub = build_stub("dhd_stub.c", "libdhd.so");
    let lib = stub.path.to_str().unwrap();
    let (ok, out, err) = hvcmm(&[
        "device-check",
        "--device",
        "dhd",
        "--lib",
        lib,
        "--seconds",
        "0.5",
    ]);
    assert!(ok, "{err}");
    check_shape(&out);
    let (ok, out, _) = hvcmm(&["devices"]);
    assert!(ok);
    for name in ["scripted", "mouse", "openhaptics", "dhd"] {
        assert!(
            out.lines().any(|l| l.starts_with(name)),
            "{name} missing:\n{out}"
        );
    }
    let (ok, _, err) = hvcmm(&["device-check", "--device", "nope", "--seconds", "1"]);
    assert!(!ok && err.contains("unknown device `nope`"), "{err}");
    let (ok, _, err) = hvcmm(&[
        "device-check",
        "--device",
        "dhd",
        "--lib",
        "/no/such/libdhd.so",
        "--seconds",
        "1",
    ]);
    assert!(
        !ok && err.contains("/no/such/libdhd.so does not exist"),
        "{err}"
    );
}
