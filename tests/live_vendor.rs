//! The vendor backends against stub libraries built from tests/stubs/*.c: positions arrive
//! in machine mm, forces leave in the vendor's units and frame, never above the device's
//! maximum, zero when the device is closed; a missing library's message.

mod live_support;

use std::time::Duration;

use hvcmm::device::dhd::{DhdDevice, DhdOptions};
use hvcmm::device::mapping::WorkspaceMap;
use hvcmm::device::openhaptics::{HdDevice, HdOptions};
use hvcmm::device::raw::MappedDevice;
use hvcmm::device::{DeviceError, DeviceFault, HapticDevice};
use hvcmm::math::{Point, Vector};
use live_support::{build_stub, norm};

#[test]
fn dhd_positions_in_machine_mm_forces_in_dhd_frame_and_capped() {
    let stub = build_stub("dhd_stub.c", "libdhd.so");
    // metres in the DHD frame (x towards the operator, y right, z up)
    stub.set_motion([0.010, -0.020, 0.030], [0.030, 0.010, -0.010], 100);
    stub.set_max_force(1.5);
    stub.set_buttons(10, 20, 0b11);
    let offset = Vector::new(100.0, 200.0, 300.0);
    let mut dev = MappedDevice::new(
        DhdDevice::new(DhdOptions {
            library: Some(stub.path.clone()),
            fallback_max_force: None,
        }),
        WorkspaceMap::dhd(offset),
    );
    dev.clutch_button = 0;
    dev.start().unwrap();
    assert_eq!(dev.max_force(), 1.5, "dhdGetMaxForce is used");
    assert_eq!(stub.state() & 0b11, 0b11, "open, forces enabled");
    let mut sent = Vec::new();
    for k in 0..40 {
        let s = dev.read().unwrap().unwrap();
        let p = stub.position_at(k);
        // the mapping written out by hand: machine x = dhd y, y = −dhd x, z = dhd z; mm
        let expect = Point::new(p[1] * 1000.0, -p[0] * 1000.0, p[2] * 1000.0) + offset;
        assert!(
            (s.position - expect).norm() < 1e-9,
            "tick {k}: {} vs {expect}",
            s.position
        );
        // the velocity: (0.02, 0.03, −0.04) m over 0.1 s, mapped
        let v = Vector::new(0.3 * 1000.0, -0.2 * 1000.0, -0.4 * 1000.0);
        assert!((s.velocity - v).norm() < 1e-6, "{}", s.velocity);
        assert_eq!(s.buttons & 1, u32::from((10..20).contains(&k)));
        let f = Vector::new(0.1 * k as f64, -0.05 * k as f64, 0.02);
        dev.send_force(f).unwrap();
        sent.push(f);
    }
    dev.stop();
    assert_eq!(stub.state() & 0b1011, 0b1000, "closed, forces disabled");
    let rec = stub.forces();
    assert!(
        rec.len() >= 41,
        "every force was recorded, plus zero at stop"
    );
    for (i, f) in sent.iter().enumerate() {
        let (tick, _, got) = rec[i + 1]; // [0] is the zero force sent at start
        assert_eq!(tick as usize, i);
        // DHD frame: x = −machine y, y = machine x, z = machine z; capped at 1.5 N
        let mut want = [-f.y, f.x, f.z];
        let n = norm(&want);
        if n > 1.5 {
            want.iter_mut().for_each(|c| *c *= 1.5 / n);
        }
        for a in 0..3 {
            assert!(
                (got[a] - want[a]).abs() < 1e-12,
                "force {i}: {got:?} vs {want:?}"
            );
        }
    }
    assert!(
        rec.iter().any(|r| (norm(&r.2) - 1.5).abs() < 1e-9),
        "the cap was reached"
    );
    assert_eq!(stub.over_max(), 0);
    assert_eq!(norm(&rec.last().unwrap().2), 0.0, "zero force at the end");
}

#[test]
fn openhaptics_positions_in_machine_mm_forces_in_hd_frame_and_capped() {
    let stub = build_stub("hd_stub.c", "libHD.so");
    // mm in the HD frame (x right, y up, z towards the operator), at rest
    stub.set_motion([12.0, -30.0, 45.0], [12.0, -30.0, 45.0], 1);
    stub.set_max_force(2.0);
    let offset = Vector::new(-10.0, 20.0, 150.0);
    let mut dev = MappedDevice::new(
        HdDevice::new(HdOptions {
            library: Some(stub.path.clone()),
            fallback_max_force: None,
        }),
        WorkspaceMap::openhaptics(offset),
    );
    dev.start().unwrap();
    assert_eq!(dev.max_force(), 2.0, "HD_NOMINAL_MAX_FORCE is used");
    assert_eq!(
        stub.state() & 0b111,
        0b111,
        "initialised, force output on, scheduler running"
    );
    let s = read_fresh(&mut dev);
    // machine x = HD x, machine y = −HD z, machine z = HD y
    let expect = Point::new(12.0, -45.0, -30.0) + offset;
    assert!(
        (s.position - expect).norm() < 1e-9,
        "{} vs {expect}",
        s.position
    );
    for f in [Vector::new(0.5, -0.25, 1.0), Vector::new(3.0, 0.0, -4.0)] {
        dev.send_force(f).unwrap();
        std::thread::sleep(Duration::from_millis(10));
        let (_, _, got) = *stub.forces().last().unwrap();
        let mut want = [f.x, f.z, -f.y];
        let n = norm(&want);
        if n > 2.0 {
            want.iter_mut().for_each(|c| *c *= 2.0 / n);
        }
        for a in 0..3 {
            assert!((got[a] - want[a]).abs() < 1e-12, "{got:?} vs {want:?}");
        }
    }
    dev.stop();
    assert_eq!(
        stub.state() & 0b1111,
        0b1000,
        "scheduler stopped, device disabled"
    );
    assert_eq!(
        norm(&stub.forces().last().unwrap().2),
        0.0,
        "zero force at the end"
    );
    assert_eq!(stub.over_max(), 0);
}

#[test]
fn openhaptics_motion_arrives_along_the_mapped_segment() {
    let stub = build_stub("hd_stub.c", "libHD.so");
    stub.set_motion([0.0, 0.0, 0.0], [30.0, -60.0, 90.0], 200);
    let map = WorkspaceMap::openhaptics(Vector::zeros());
    let mut dev = MappedDevice::new(
        HdDevice::new(HdOptions {
            library: Some(stub.path.clone()),
            fallback_max_force: None,
        }),
        map,
    );
    dev.start().unwrap();
    let a = map.position(&Point::origin());
    let b = map.position(&Point::new(30.0, -60.0, 90.0));
    let mut last_s = -1.0;
    for _ in 0..100 {
        let s = read_fresh(&mut dev);
        let ab = b - a;
        let t = (s.position - a).dot(&ab) / ab.norm_squared();
        let off = (s.position - (a + ab * t)).norm();
        assert!(off < 1e-9, "off the segment by {off}");
        assert!(
            t >= last_s && t <= 1.0 + 1e-12,
            "progress {t} after {last_s}"
        );
        last_s = t;
        std::thread::sleep(Duration::from_millis(1));
    }
    assert!(last_s > 0.2, "it moved: {last_s}");
}

fn read_fresh(dev: &mut impl HapticDevice) -> hvcmm::device::DeviceSample {
    for _ in 0..2000 {
        match dev.read() {
            Ok(Some(s)) => return s,
            Err(DeviceFault::NoNewFrame) => std::thread::sleep(Duration::from_micros(200)),
            other => panic!("read: {other:?}"),
        }
    }
    panic!("no frame from the HD stub");
}

#[test]
fn a_missing_library_says_which_file_and_where() {
    // No vendor library is installed on the test machine and the variable is not set.
    if std::env::var_os("HVCMM_DHD_LIB").is_some()
        || std::env::var_os("HVCMM_OPENHAPTICS_LIB").is_some()
    {
        eprintln!("skipped: a vendor library variable is set");
        return;
    }
    let mut dhd = DhdDevice::new(DhdOptions::default());
    use hvcmm::device::raw::RawDevice;
    let Err(DeviceError::LibraryNotFound { message }) = dhd.start() else {
        eprintln!("skipped: a DHD library is installed here");
        return;
    };
    for needle in [
        "libdhd.so",
        "/usr/lib",
        "/usr/local/lib",
        "$HVCMM_DHD_LIB",
        "LD_LIBRARY_PATH",
        "--lib",
    ] {
        assert!(
            message.contains(needle),
            "`{needle}` missing from: {message}"
        );
    }
    let mut hd = HdDevice::new(HdOptions::default());
    let Err(DeviceError::LibraryNotFound { message }) = hd.start() else {
        eprintln!("skipped: libHD is installed here");
        return;
    };
    for needle in ["libHD.so", "/opt/OpenHaptics", "$HVCMM_OPENHAPTICS_LIB"] {
        assert!(
            message.contains(needle),
            "`{needle}` missing from: {message}"
        );
    }
    let mut hd = HdDevice::new(HdOptions {
        library: Some("/nonexistent/libHD.so".into()),
        fallback_max_force: None,
    });
    let e = hd.start().unwrap_err().to_string();
    assert!(
        e.contains("/nonexistent/libHD.so") && e.contains("does not exist"),
        "{e}"
    );
}

#[test]
fn a_library_without_the_api_names_the_missing_function() {
    // The HD stub is not a DHD library: loading it as one must name dhdOpen.
    let stub = build_stub("hd_stub.c", "libnotdhd.so");
    let mut dhd = DhdDevice::new(DhdOptions {
        library: Some(stub.path.clone()),
        fallback_max_force: None,
    });
    use hvcmm::device::raw::RawDevice;
    let e = dhd.start().unwrap_err();
    assert!(
        matches!(&e, DeviceError::MissingSymbol { symbol, .. } if symbol == "dhdOpen"),
        "{e}"
    );
    assert!(e.to_string().contains("libnotdhd.so"), "{e}");
}
