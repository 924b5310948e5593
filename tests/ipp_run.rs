//! The I++ DME client against the built-in virtual CMM and against scripted bad servers,
//! all on 127.0.0.1 with bounded waits.

mod common;

use hvcmm::dmis::reader::import::{import_files, ImportOptions};
use hvcmm::geometry::load::load_mesh;
use hvcmm::geometry::part::Part;
use hvcmm::geometry::shapes::box_mesh;
use hvcmm::geometry::{Mesh, Units};
use hvcmm::ipp::{run_plan, ClientOptions, IppServer};
use hvcmm::machine::HeadAngles;
use hvcmm::math::{Point, Vector};
use hvcmm::plan::{PartRef, Plan, ProbeRef};
use std::io::{BufRead, BufReader, Write};
use std::net::{SocketAddr, TcpListener};
use std::sync::mpsc;
use std::sync::Arc;
use std::time::Duration;

const WAIT: Duration = Duration::from_secs(20);

fn options() -> ClientOptions {
    ClientOptions {
        connect_timeout: Duration::from_secs(5),
        command_timeout: Duration::from_secs(10),
        max_lines_per_command: 1000,
    }
}

/// The built-in server for one session on an ephemeral loopback port; the receiver gets
/// the session's end.
fn spawn_server(part: Option<Arc<Part>>) -> (SocketAddr, mpsc::Receiver<String>) {
    let mut server = IppServer::bind("127.0.0.1:0".parse().unwrap(), part).unwrap();
    server.idle_timeout = Duration::from_secs(10);
    let addr = server.local_addr().unwrap();
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let r = server.serve(Some(1));
        let _ = tx.send(format!("{r:?}"));
    });
    (addr, rx)
}

fn plan(approach: f64, points: &[(Point, Vector)]) -> Plan {
    let mut plan = Plan::new(
        "run",
        PartRef {
            path: "block.stl".into(),
            units: Units::Mm,
            pose: Default::default(),
        },
        ProbeRef {
            probe: "TP20".into(),
            stylus: "M2".into(),
            extension: None,
            head: HeadAngles::default(),
            tip_diameter: 2.0,
            stylus_length: 20.0,
        },
        approach,
    );
    for (p, n) in points {
        plan.add_measuring_point(*p, *n).unwrap();
    }
    plan
}

fn block() -> Arc<Part> {
    Arc::new(Part::new(box_mesh(
        Point::new(0.0, 0.0, 0.0),
        Point::new(100.0, 100.0, 50.0),
    )))
}

#[test]
fn a_plan_runs_end_to_end_on_the_virtual_cmm() {
    let (addr, done) = spawn_server(Some(block()));
    // Nominals 0.3 mm above, on, and 0.2 mm below the top face (z = 50).
    let pts = [
        (Point::new(30.0, 40.0, 50.3), Vector::z()),
        (Point::new(70.0, 60.0, 50.0), Vector::z()),
        (Point::new(20.0, 80.0, 49.8), Vector::z()),
    ];
    let plan = plan(5.0, &pts);
    let report = run_plan(&plan, &addr.to_string(), &options()).unwrap();
    assert_eq!(report.completed, report.total);
    assert_eq!(report.measured.len(), 3);
    for (m, (p, _)) in report.measured.iter().zip(&pts) {
        assert!(
            (m.measured - Point::new(p.x, p.y, 50.0)).norm() < 1e-5,
            "{m:?}"
        );
        assert!((m.deviation() - (50.0 - p.z)).abs() < 1e-5);
    }
    print!("{}", report.summary());
    assert!(done.recv_timeout(WAIT).unwrap().starts_with("Ok"));
}

/// Ray–triangle intersection (Möller–Trumbore), the reference for the server's hits.
fn ray_hit(mesh: &Mesh, o: &Point, d: &Vector) -> Option<f64> {
    let mut best: Option<f64> = None;
    for i in 0..mesh.triangles.len() {
        let [a, b, c] = mesh.triangle(i);
        let (e1, e2) = (b - a, c - a);
        let p = d.cross(&e2);
        let det = e1.dot(&p);
        if det.abs() < 1e-14 {
            continue;
        }
        let s = o - a;
        let u = s.dot(&p) / det;
        let q = s.cross(&e1);
        let v = d.dot(&q) / det;
        let t = e2.dot(&q) / det;
        if (0.0..=1.0).contains(&u) && v >= 0.0 && u + v <= 1.0 && t >= 0.0 {
            best = Some(best.map_or(t, |b: f64| b.min(t)));
        }
    }
    best
}

#[test]
fn nist_simple_program_runs_against_its_part() {
    let (Some(prog), Some(stl)) = (
        common::testdata("nist/simple_in.dms"),
        common::testdata("nist/ipp_simple.stl"),
    ) else {
        return;
    };
    let imported = import_files(
        &prog,
        &stl,
        &ImportOptions::new("ipp_simple.stl", Units::Mm),
    )
    .unwrap();
    let mesh = load_mesh(&stl, Units::Mm).unwrap().mesh;
    let (addr, done) = spawn_server(Some(Arc::new(Part::new(mesh.clone()))));
    let report = run_plan(&imported.plan, &addr.to_string(), &options()).unwrap();
    assert_eq!(report.measured.len(), 4);
    let approach = imported.plan.approach;
    for m in &report.measured {
        let start = m.nominal + m.normal * approach;
        let t = ray_hit(&mesh, &start, &-m.normal).unwrap();
        let want = start - m.normal * t;
        assert!((m.measured - want).norm() < 1e-5, "{m:?} vs {want:?}");
        assert!(m.deviation().abs() < 0.06, "{m:?}");
    }
    print!("{}", report.summary());
    assert!(done.recv_timeout(WAIT).unwrap().starts_with("Ok"));
}

#[test]
fn a_collision_on_the_virtual_cmm_stops_the_run() {
    let (addr, done) = spawn_server(Some(block()));
    // The straight link from above the top face to beside the +X face cuts the corner.
    let pts = [
        (Point::new(30.0, 40.0, 50.0), Vector::z()),
        (Point::new(100.0, 50.0, 25.0), Vector::x()),
    ];
    let err = run_plan(&plan(5.0, &pts), &addr.to_string(), &options()).unwrap_err();
    assert!(err.message.contains("collision"), "{err}");
    assert!(err.message.contains("GoTo"), "{err}");
    assert_eq!(err.report.measured.len(), 1);
    assert!(err.report.completed < err.report.total);
    assert!(done.recv_timeout(WAIT).unwrap().starts_with("Ok"));
}

/// A scripted server: for the k-th command line (0-based) `script` gives the reply lines,
/// or `None` to drop the connection. The receiver gets every line the client sent.
fn fake_server<F>(script: F) -> (SocketAddr, mpsc::Receiver<Vec<String>>)
where
    F: Fn(usize, &str) -> Option<Vec<String>> + Send + 'static,
{
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap();
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let Ok((stream, _)) = listener.accept() else {
            return;
        };
        stream
            .set_read_timeout(Some(Duration::from_secs(5)))
            .unwrap();
        let mut w = stream.try_clone().unwrap();
        let mut r = BufReader::new(stream);
        let mut seen = Vec::new();
        for k in 0..1000 {
            let mut line = String::new();
            match r.read_line(&mut line) {
                Ok(0) | Err(_) => break,
                Ok(_) => {}
            }
            let line = line.trim_end().to_string();
            let reply = script(k, &line);
            seen.push(line);
            match reply {
                Some(lines) => {
                    for l in lines {
                        let _ = w.write_all(format!("{l}\r\n").as_bytes());
                    }
                }
                None => break,
            }
        }
        let _ = tx.send(seen);
    });
    (addr, rx)
}

fn tag(line: &str) -> String {
    line.get(..5).unwrap_or("00000").to_string()
}

fn ok(line: &str) -> Vec<String> {
    let t = tag(line);
    let mut out = vec![format!("{t} &")];
    if line.contains("PtMeas(") {
        out.push(format!("{t} # X(1), Y(2), Z(3)"));
    }
    out.push(format!("{t} %"));
    out
}

fn simple_plan() -> Plan {
    plan(
        5.0,
        &[
            (Point::new(1.0, 2.0, 3.0), Vector::z()),
            (Point::new(4.0, 5.0, 6.0), Vector::z()),
        ],
    )
}

#[test]
fn a_server_error_stops_the_run_and_ends_the_session() {
    // The second GoTo (command 11) fails.
    let (addr, seen) = fake_server(|k, line| {
        if k == 10 {
            let t = tag(line);
            Some(vec![
                format!("{t} &"),
                format!("{t} ! Error(2, 1009, \"GoTo\", \"Probe collision\")"),
            ])
        } else {
            Some(ok(line))
        }
    });
    let err = run_plan(&simple_plan(), &addr.to_string(), &options()).unwrap_err();
    assert!(err.message.contains("Probe collision"), "{err}");
    assert!(err.message.contains("00110 GoTo("), "{err}");
    assert_eq!(err.report.measured.len(), 1);
    assert_eq!(err.report.completed, 10);
    let seen = seen.recv_timeout(WAIT).unwrap();
    // After the error only EndSession was sent: no more motion.
    assert_eq!(seen.len(), 12, "{seen:?}");
    assert!(seen[11].ends_with("EndSession()"), "{seen:?}");
}

#[test]
fn a_dropped_connection_stops_the_run_with_a_clear_message() {
    let (addr, seen) = fake_server(|k, line| (k < 3).then(|| ok(line)));
    let err = run_plan(&simple_plan(), &addr.to_string(), &options()).unwrap_err();
    assert!(
        err.message.contains("closed the connection") || err.message.contains("dropped"),
        "{err}"
    );
    assert!(err.message.contains("00040 ChangeTool"), "{err}");
    assert_eq!(err.report.completed, 3);
    assert_eq!(seen.recv_timeout(WAIT).unwrap().len(), 4);
}

#[test]
fn a_silent_server_times_out() {
    let (addr, _seen) = fake_server(|_, _| Some(vec![]));
    let opts = ClientOptions {
        command_timeout: Duration::from_millis(300),
        ..options()
    };
    let t0 = std::time::Instant::now();
    let err = run_plan(&simple_plan(), &addr.to_string(), &opts).unwrap_err();
    assert!(
        err.message
            .contains("no completion of 00010 StartSession()"),
        "{err}"
    );
    assert!(t0.elapsed() < Duration::from_secs(5));
}

#[test]
fn events_are_logged_and_an_unsolicited_error_stops_the_run() {
    let (addr, _seen) = fake_server(|k, line| {
        let mut r = ok(line);
        if k == 8 {
            r.insert(1, "E0001 # X(0), Y(0), Z(10), Tool.A(0), Tool.B(0)".into());
        }
        if k == 9 {
            r.insert(1, "E0000 ! Error(3, 0006, \"\", \"Emergency stop\")".into());
        }
        Some(r)
    });
    let err = run_plan(&simple_plan(), &addr.to_string(), &options()).unwrap_err();
    assert!(err.message.contains("Emergency stop"), "{err}");
    assert_eq!(err.report.events.len(), 1);
    assert!(err.report.events[0].starts_with("E0001 #"));
}

#[test]
fn nobody_listening_is_a_clear_error() {
    let port = {
        let l = TcpListener::bind("127.0.0.1:0").unwrap();
        l.local_addr().unwrap().port()
    };
    let err = run_plan(&simple_plan(), &format!("127.0.0.1:{port}"), &options()).unwrap_err();
    assert!(
        err.message.starts_with("cannot connect to 127.0.0.1:"),
        "{err}"
    );
    assert_eq!(
        hvcmm::ipp::client::with_default_port("localhost"),
        "localhost:1294"
    );
    assert_eq!(
        hvcmm::ipp::client::with_default_port("[::1]:99"),
        "[::1]:99"
    );
    assert_eq!(hvcmm::ipp::client::with_default_port("::1"), "[::1]:1294");
    assert_eq!(hvcmm::ipp::client::with_default_port("[::1]"), "[::1]:1294");
}
