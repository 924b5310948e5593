//! A minimal DMIS line reader for the writer round trip: each line is empty, a `$$`
//! comment, or one statement `[LABEL(X)=]WORD[/p1,p2,...]`. Only what HVCMM writes.

use hvcmm::plan::{label, Plan};

/// One statement: its label (`S(TP20)`), major word and comma-separated parameters.
#[derive(Debug)]
pub struct Statement {
    pub line: usize,
    pub label: Option<String>,
    pub word: String,
    pub params: Vec<String>,
}

/// Splits a program into statements; an error names the line.
pub fn parse(program: &str) -> Result<Vec<Statement>, String> {
    if !program.ends_with('\n') {
        return Err("the program does not end with a newline".into());
    }
    let mut out = Vec::new();
    for (i, raw) in program.split('\n').enumerate() {
        let line = i + 1;
        if raw.contains('\r') {
            return Err(format!("line {line}: carriage return inside a line"));
        }
        if raw.is_empty() || raw.starts_with("$$") {
            continue;
        }
        // The quoted DMISMN string may hold '/', ',' and '=': take it as one parameter.
        let (head, params) = match raw.split_once('/') {
            Some((h, p)) => (h, p),
            None => (raw, ""),
        };
        let (label, word) = match head.split_once(")=") {
            Some((l, w)) => (Some(format!("{l})")), w),
            None => (None, head),
        };
        if word.is_empty() || !word.bytes().all(|b| b.is_ascii_uppercase()) {
            return Err(format!("line {line}: bad major word {word:?}"));
        }
        let params = if params.is_empty() {
            Vec::new()
        } else if word == "DMISMN" {
            let (name, version) = params
                .rsplit_once(',')
                .ok_or_else(|| format!("line {line}: DMISMN without a version"))?;
            vec![name.to_string(), version.to_string()]
        } else {
            params.split(',').map(str::to_string).collect()
        };
        out.push(Statement {
            line,
            label,
            word: word.to_string(),
            params,
        });
    }
    Ok(out)
}

/// Parses DMIS numbers; an error names the statement.
fn nums(s: &Statement, params: &[String]) -> Vec<f64> {
    params
        .iter()
        .map(|p| {
            assert!(
                !p.is_empty()
                    && p.bytes()
                        .all(|b| b.is_ascii_digit() || b == b'-' || b == b'.'),
                "line {}: {} parameter {p:?} is not a plain decimal",
                s.line,
                s.word
            );
            p.parse::<f64>()
                .unwrap_or_else(|_| panic!("line {}: not a number: {p}", s.line))
        })
        .collect()
}

/// Each number is the value rounded to four decimals (half a unit of the last digit,
/// plus the value's own rounding).
fn assert_close(s: &Statement, got: &[f64], want: &[f64]) {
    assert_eq!(
        got.len(),
        want.len(),
        "line {}: {got:?} vs {want:?}",
        s.line
    );
    for (g, w) in got.iter().zip(want) {
        let tol = 5e-5 * (1.0 + 1e-9) + w.abs() * 4.0 * f64::EPSILON;
        assert!(
            (g - w).abs() <= tol,
            "line {} ({}): {g} vs {w} (params {:?})",
            s.line,
            s.word,
            s.params
        );
    }
}

/// Checks `program` against `plan`: statement order, labels, every number.
pub fn check_program(plan: &Plan, program: &str) {
    let st = parse(program).unwrap_or_else(|e| panic!("{e}\n{program}"));
    let words: Vec<&str> = st.iter().map(|s| s.word.as_str()).collect();
    let mut want = vec![
        "DMISMN", "UNITS", "SNSDEF", "SNSLCT", "SNSET", "SNSET", "MODE",
    ];
    for _ in &plan.points {
        want.extend(["GOTO", "FEAT", "MEAS", "PTMEAS", "ENDMES"]);
    }
    want.push("ENDFIL");
    assert_eq!(words, want, "{program}");
    // Outside `$$` comments, only DMISMN's quoted name has apostrophes.
    let quotes: usize = program
        .lines()
        .filter(|l| !l.starts_with("$$"))
        .map(|l| l.matches('\'').count())
        .sum();
    assert_eq!(quotes, 2, "{program}");
    let name = &st[0].params[0];
    assert!(name.starts_with('\'') && name.ends_with('\'') && name.len() >= 2);
    assert_eq!(st[0].params[1], "5.1");
    assert_eq!(st[1].params, ["MM", "ANGDEC"]);

    let sensor = st[2].label.clone().expect("SNSDEF has a label");
    assert!(
        sensor.starts_with("S(") && sensor.ends_with(')'),
        "{sensor}"
    );
    let inner = &sensor[2..sensor.len() - 1];
    assert!(
        !inner.is_empty()
            && inner
                .bytes()
                .all(|b| b.is_ascii_uppercase() || b.is_ascii_digit() || b == b'_')
            && !inner.as_bytes()[0].is_ascii_digit(),
        "bad sensor label {sensor}"
    );
    assert_eq!(&st[2].params[..3], ["PROBE", "INDEX", "POL"]);
    let p = &plan.probe;
    let d = p.head.probe_direction();
    assert_close(
        &st[2],
        &nums(&st[2], &st[2].params[3..]),
        &[
            p.head.a,
            p.head.b,
            d.x,
            d.y,
            d.z,
            p.stylus_length,
            p.tip_diameter,
        ],
    );
    assert_eq!(st[3].params, std::slice::from_ref(&sensor));
    for (s, what) in [(&st[4], "APPRCH"), (&st[5], "RETRCT")] {
        assert_eq!(s.params[0], what);
        assert_close(s, &nums(s, &s.params[1..]), &[plan.approach]);
    }
    assert_eq!(st[6].params, ["PROG", "MAN"]);
    for (i, mp) in plan.points.iter().enumerate() {
        let b = 7 + 5 * i;
        let f = format!("F({})", label(i + 1));
        let op = mp.offset_point;
        assert_close(&st[b], &nums(&st[b], &st[b].params), &[op.x, op.y, op.z]);
        let (q, n) = (mp.point, mp.normal);
        let pn = [q.x, q.y, q.z, n.x, n.y, n.z];
        assert_eq!(st[b + 1].label.as_deref(), Some(f.as_str()));
        assert_eq!(&st[b + 1].params[..2], ["POINT", "CART"]);
        assert_close(&st[b + 1], &nums(&st[b + 1], &st[b + 1].params[2..]), &pn);
        assert_eq!(st[b + 2].params, ["POINT".to_string(), f, "1".into()]);
        assert_eq!(st[b + 3].params[0], "CART");
        assert_close(&st[b + 3], &nums(&st[b + 3], &st[b + 3].params[1..]), &pn);
        assert!(st[b + 4].params.is_empty());
    }
}
