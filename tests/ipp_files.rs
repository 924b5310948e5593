//! NIST's I++ DME command and response files, and exported `.prg` files, through the
//! I++ parsers.

mod common;

use hvcmm::ipp::protocol::find_call;
use hvcmm::ipp::{
    parse_prg, parse_res, plan_commands, write_plan_prg, Command, Reply, Response, Role,
};
use hvcmm::machine::HeadAngles;
use hvcmm::math::{Point, Vector};
use hvcmm::plan::{PartRef, Plan, ProbeRef};
use std::collections::HashMap;

fn read(name: &str) -> Option<String> {
    common::testdata(&format!("nist/{name}")).map(|p| std::fs::read_to_string(p).unwrap())
}

fn xyz(v: &[hvcmm::ipp::Value]) -> Option<Point> {
    let c = |n: &str| find_call(v, n)?.numbers()?.first().copied();
    Some(Point::new(c("X")?, c("Y")?, c("Z")?))
}

/// Checks a NIST command / response pair: every command (events aside) is acknowledged
/// and completed in the responses, and every PtMeas reports a point near its target.
fn check_pair(
    prg: &str,
    res: &str,
    want_commands: usize,
    want_ptmeas: usize,
    tolerance: f64,
    unanswered: &[&str],
) {
    let (Some(prg), Some(res)) = (read(prg), read(res)) else {
        return;
    };
    let commands = parse_prg(&prg).unwrap();
    let responses = parse_res(&res).unwrap();
    assert_eq!(commands.len(), want_commands);
    // Independent count of the command lines.
    let lines = prg
        .lines()
        .filter(|l| l.len() > 6 && l.as_bytes()[5] == b' ')
        .count();
    assert_eq!(lines, want_commands);
    let mut by_tag: HashMap<String, Vec<&Response>> = HashMap::new();
    for r in &responses {
        by_tag.entry(r.tag.to_string()).or_default().push(r);
    }
    let mut ptmeas = 0;
    let missing: Vec<String> = commands
        .iter()
        .map(|c| c.tag.to_string())
        .filter(|t| !by_tag.contains_key(t))
        .collect();
    assert_eq!(missing, unanswered);
    for c in &commands {
        let Some(rs) = by_tag.get(&c.tag.to_string()) else {
            continue;
        };
        assert!(rs.iter().any(|r| r.reply == Reply::Ack), "{c}");
        assert!(rs.iter().any(|r| r.reply == Reply::Done), "{c}");
        if c.name == "PtMeas" {
            ptmeas += 1;
            let target = xyz(&c.args).unwrap();
            let got = rs
                .iter()
                .find_map(|r| match &r.reply {
                    Reply::Data(v) => xyz(v),
                    _ => None,
                })
                .unwrap();
            assert!((got - target).norm() < tolerance, "{c}: {got:?}");
        }
    }
    assert_eq!(ptmeas, want_ptmeas);
    // Print-and-parse keeps every message (numbers to six decimals).
    for c in &commands {
        let again = Command::parse(&c.to_string()).unwrap();
        assert_eq!((again.tag, &again.name), (c.tag, &c.name));
        assert_eq!(again.to_string(), c.to_string());
        if let (Some(a), Some(b)) = (xyz(&again.args), xyz(&c.args)) {
            assert!((a - b).norm() < 1e-6);
        }
    }
    for r in &responses {
        let again = Response::parse(&r.to_string()).unwrap();
        assert_eq!(again.to_string(), r.to_string());
        assert_eq!(again.tag, r.tag);
    }
}

#[test]
fn nist_simple_files_parse() {
    check_pair("simple.prg", "simple.res", 24, 4, 1e-9, &[]);
}

#[test]
fn nist_dcx_files_parse() {
    // The DCX responses are from a real run: points up to about 1.9 mm from the targets.
    // The recorded session has no reply to 00230 ClearAllErrors().
    check_pair("DCXpart.prg", "DCXpart.res", 125, 56, 2.5, &["00230"]);
    let Some(res) = read("DCXpart.res") else {
        return;
    };
    let events = parse_res(&res)
        .unwrap()
        .iter()
        .filter(|r| r.tag.event && matches!(r.reply, Reply::Data(_)))
        .count();
    assert!(events > 50, "{events}");
}

fn sample_plan() -> Plan {
    let mut plan = Plan::new(
        "Export check",
        PartRef {
            path: "block.stl".into(),
            units: Default::default(),
            pose: Default::default(),
        },
        ProbeRef {
            probe: "TP20 probe".into(),
            stylus: "M2".into(),
            extension: None,
            head: HeadAngles::default(),
            tip_diameter: 2.0,
            stylus_length: 20.0,
        },
        7.5,
    );
    for (p, n) in [
        (
            Point::new(12.345678, -3.25, 50.0),
            Vector::new(0.0, 0.0, 1.0),
        ),
        (Point::new(100.0, 40.0, 20.0), Vector::new(1.0, 1.0, 0.0)),
        (Point::new(-0.0000001, 0.0, 10.0), -Vector::y()),
    ] {
        plan.add_measuring_point(p, n).unwrap();
    }
    plan
}

#[test]
fn an_exported_prg_parses_back_to_the_plan() {
    let plan = sample_plan();
    let text = write_plan_prg(&plan).unwrap();
    assert!(text.ends_with("\\\\\r\n:\r\n:\r\n"));
    let cmds = parse_prg(&text).unwrap();
    let names: Vec<&str> = cmds.iter().map(|c| c.name.as_str()).collect();
    let mut want = vec![
        "StartSession",
        "Home",
        "SetTool",
        "ChangeTool",
        "SetProp",
        "SetProp",
        "SetProp",
        "OnPtMeasReport",
    ];
    for _ in &plan.points {
        want.extend(["GoTo", "PtMeas"]);
    }
    want.push("EndSession");
    assert_eq!(names, want);
    // Tags: five digits, strictly increasing.
    assert!(cmds.windows(2).all(|w| w[0].tag.number < w[1].tag.number));
    assert!(text
        .lines()
        .filter(|l| l.len() > 5 && l.as_bytes()[5] == b' ')
        .all(|l| l[..5].bytes().all(|b| b.is_ascii_digit())));
    let props: Vec<String> = cmds[4..7].iter().map(|c| c.args[0].to_string()).collect();
    assert_eq!(
        props,
        [
            "Tool.PtMeasPar.Approach(7.5)",
            "Tool.PtMeasPar.Search(7.5)",
            "Tool.PtMeasPar.Retract(7.5)"
        ]
    );
    assert_eq!(cmds[2].args[0].to_string(), "\"TP20probe\"");
    for (i, mp) in plan.points.iter().enumerate() {
        let goto = &cmds[8 + 2 * i];
        let meas = &cmds[9 + 2 * i];
        assert!((xyz(&goto.args).unwrap() - mp.offset_point).norm() < 1e-6);
        assert!((xyz(&meas.args).unwrap() - mp.point).norm() < 1e-6);
        let ijk = find_call(&meas.args, "IJK").unwrap().numbers().unwrap();
        assert!((Vector::new(ijk[0], ijk[1], ijk[2]) - mp.normal).norm() < 1e-6);
    }
    assert!(!text.contains("(-0)"), "{text}");
    // The roles line up with the commands.
    let roles: Vec<Role> = plan_commands(&plan)
        .unwrap()
        .iter()
        .map(|c| c.role)
        .collect();
    assert_eq!(roles[9], Role::Measure { seq: 1 });
    assert_eq!(roles[12], Role::Move { before_mp: 3 });
}
