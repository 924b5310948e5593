//! Replay scripts: a RON file naming a part and a sequence of stylus moves, holds and
//! button events, replayed in place of the haptic device. Positions are tip-centre
//! positions in the part frame (mm), speeds mm/s; relative paths are relative to the
//! script's folder.
//!
//! ```text
//! Script(
//!     part: "part.stl",
//!     units: "mm",
//!     start: (0.0, 0.0, 150.0),
//!     steps: [
//!         Move(to: (10.0, 20.0, 35.0), speed: 50.0),
//!         Hold(ms: 100),
//!         Click,
//!     ],
//! )
//! ```
//!
//! Path actions run between samples, taking no time: `Action(LinkPath)`,
//! `Action(CheckPath)`, `Action(AutoBypass)`, `Action(InsertAux(segment: 2, at: (x, y, z)))`,
//! `Action(BeginTeach(segment: 2))`, `Action(EndTeach)`, `Action(DeleteMp(3))`,
//! `Action(MoveMp(from: 3, to: 1))`, `Action(Undo)`, ... (see [`crate::path::actions`]).
//!
//! Optional: `probe`, `stylus`, `extension` (bare strings), `head: (a: .., b: ..)`,
//! `offset` (approach distance, default 5 mm), `pose: (translation: .., rotation: ..)`.
//! Every error, semantic ones included, is reported as `file:line:column: message`.

use crate::geometry::{pose::PartPose, Units};
use crate::machine::HeadAngles;
use crate::math::{tuple3, Point};
use crate::path::Action;
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::{Deserialize, Serialize, Serializer};
use std::fmt;
use std::path::{Path, PathBuf};

/// Default approach distance, mm.
pub const DEFAULT_OFFSET: f64 = 5.0;

/// A replay script.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Script", deny_unknown_fields)]
pub struct Script {
    /// Part file, relative to the script's folder (see [`Script::part_path`]).
    #[serde(deserialize_with = "de_part")]
    pub part: String,
    /// Units of the part file (`"mm"`, `"cm"`, `"m"`, `"in"`); default mm.
    #[serde(default, serialize_with = "ser_units", deserialize_with = "de_units")]
    pub units: Units,
    /// Tip-centre position at tick 0, part frame, mm.
    #[serde(serialize_with = "tuple3::serialize", deserialize_with = "de_point")]
    pub start: Point,
    /// What the stylus does, in order.
    #[serde(deserialize_with = "de_steps")]
    pub steps: Vec<Step>,
    /// Probe body name (catalog key); the default probe when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub probe: Option<String>,
    /// Stylus name (catalog key); the probe's default when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stylus: Option<String>,
    /// Extension name (catalog key); none when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub extension: Option<String>,
    /// Head indexing angles; A0 B0 when absent.
    #[serde(default, deserialize_with = "de_head")]
    pub head: HeadAngles,
    /// Approach distance of the plan built from the clicks, mm.
    #[serde(default = "default_offset", deserialize_with = "de_offset")]
    pub offset: f64,
    /// The part's pose on the table.
    #[serde(default, deserialize_with = "de_pose")]
    pub pose: PartPose,
}

/// One script step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Step {
    /// Straight line to `to` (tip centre, part frame, mm) at constant `speed` (mm/s).
    Move {
        #[serde(serialize_with = "tuple3::serialize", deserialize_with = "de_point")]
        to: Point,
        #[serde(deserialize_with = "de_speed")]
        speed: f64,
    },
    /// Stay still for `ms` milliseconds.
    Hold { ms: u64 },
    /// Press and release the main button.
    Click,
    /// Press the main button (and keep it pressed).
    Press,
    /// Release the main button.
    Release,
    /// A path action (takes no time): see [`crate::path::actions`].
    Action(Action),
}

impl Step {
    /// The step's name as written in scripts.
    pub fn name(&self) -> &'static str {
        match self {
            Step::Move { .. } => "Move",
            Step::Hold { .. } => "Hold",
            Step::Click => "Click",
            Step::Press => "Press",
            Step::Release => "Release",
            Step::Action(_) => "Action",
        }
    }
}

/// Why a script could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ScriptError {
    #[error("{}: {err}", file.display())]
    Io { file: PathBuf, err: std::io::Error },
    /// A syntax, type or value error at `line:column` (1-based).
    #[error("{}:{line}:{column}: {message}", file.display())]
    Invalid {
        file: PathBuf,
        line: usize,
        column: usize,
        message: String,
    },
}

impl Script {
    /// Parses script text; `file` names the script in errors.
    pub fn parse(text: &str, file: &Path) -> Result<Script, ScriptError> {
        ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
            .from_str::<Script>(text)
            .map_err(|e| ScriptError::Invalid {
                file: file.to_path_buf(),
                line: e.span.start.line,
                column: e.span.start.col,
                message: e.code.to_string(),
            })
    }

    /// Reads and parses a script file.
    pub fn load(path: &Path) -> Result<Script, ScriptError> {
        let text = std::fs::read_to_string(path).map_err(|err| ScriptError::Io {
            file: path.to_path_buf(),
            err,
        })?;
        Script::parse(&text, path)
    }

    /// The part file's path: `part` taken relative to the folder of `script_path`
    /// (an absolute `part` is returned as is).
    pub fn part_path(&self, script_path: &Path) -> PathBuf {
        let part = Path::new(&self.part);
        if part.is_absolute() {
            return part.to_path_buf();
        }
        match script_path.parent() {
            Some(dir) => dir.join(part),
            None => part.to_path_buf(),
        }
    }

    /// The script as pretty RON text that [`Script::parse`] reads back.
    pub fn to_text(&self) -> Result<String, ron::Error> {
        let config = ron::ser::PrettyConfig::new()
            .struct_names(true)
            .indentor("    ".to_string())
            .extensions(ron::extensions::Extensions::IMPLICIT_SOME);
        ron::ser::to_string_pretty(self, config)
    }
}

fn default_offset() -> f64 {
    DEFAULT_OFFSET
}

fn ser_units<S: Serializer>(u: &Units, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(u.name())
}

fn de_units<'de, D: Deserializer<'de>>(d: D) -> Result<Units, D::Error> {
    let s = String::deserialize(d)?;
    s.parse().map_err(de::Error::custom)
}

fn de_part<'de, D: Deserializer<'de>>(d: D) -> Result<String, D::Error> {
    let s = String::deserialize(d)?;
    if s.trim().is_empty() {
        return Err(de::Error::custom("part must name a part file"));
    }
    Ok(s)
}

fn de_point<'de, D: Deserializer<'de>>(d: D) -> Result<Point, D::Error> {
    let p: Point = tuple3::deserialize(d)?;
    if !p.coords.iter().all(|c| c.is_finite()) {
        return Err(de::Error::custom(format!(
            "position ({}, {}, {}) has a coordinate that is not a finite number",
            p.x, p.y, p.z
        )));
    }
    Ok(p)
}

fn de_speed<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    let v = f64::deserialize(d)?;
    if !(v.is_finite() && v > 0.0) {
        return Err(de::Error::custom(format!(
            "speed must be a positive finite number of mm/s, not {v}"
        )));
    }
    Ok(v)
}

fn de_offset<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    let v = f64::deserialize(d)?;
    if !(v.is_finite() && v > 0.0) {
        return Err(de::Error::custom(format!(
            "offset (approach distance) must be a positive finite number of mm, not {v}"
        )));
    }
    Ok(v)
}

/// `head: (a: .., b: ..)`, strictly: a misspelt axis is an error, not a default.
#[derive(Deserialize)]
#[serde(rename = "HeadAngles", deny_unknown_fields)]
struct StrictHead {
    a: f64,
    b: f64,
}

fn de_head<'de, D: Deserializer<'de>>(d: D) -> Result<HeadAngles, D::Error> {
    let StrictHead { a, b } = StrictHead::deserialize(d)?;
    HeadAngles::new(a, b).map_err(de::Error::custom)
}

/// `pose: (translation: .., rotation: ..)`, strictly: a misspelt field would otherwise
/// silently leave the part unmoved.
#[derive(Deserialize)]
#[serde(rename = "PartPose", deny_unknown_fields)]
struct StrictPose {
    #[serde(default = "zero", deserialize_with = "de_point")]
    translation: Point,
    #[serde(default = "zero", deserialize_with = "de_point")]
    rotation: Point,
}

fn zero() -> Point {
    Point::origin()
}

fn de_pose<'de, D: Deserializer<'de>>(d: D) -> Result<PartPose, D::Error> {
    let StrictPose {
        translation,
        rotation,
    } = StrictPose::deserialize(d)?;
    Ok(PartPose {
        translation: translation.coords,
        rotation: rotation.coords,
    })
}

/// The step list; an error in a step is prefixed with the step's 1-based number.
fn de_steps<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Step>, D::Error> {
    struct Steps;
    impl<'de> Visitor<'de> for Steps {
        type Value = Vec<Step>;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str("a list of steps")
        }
        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<Step>, A::Error> {
            let mut steps = Vec::new();
            loop {
                match seq.next_element::<Step>() {
                    Ok(Some(step)) => steps.push(step),
                    Ok(None) => return Ok(steps),
                    Err(e) => {
                        return Err(de::Error::custom(format!("step {}: {e}", steps.len() + 1)))
                    }
                }
            }
        }
    }
    d.deserialize_seq(Steps)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vector;

    const EXAMPLE: &str = r#"Script(
    part: "part.stl",
    units: "mm",
    start: (0.0, 0.0, 150.0),
    steps: [
        Move(to: (10.0, 20.0, 35.0), speed: 50.0),
        Hold(ms: 100),
        Click,
    ],
)
"#;

    fn parse(text: &str) -> Result<Script, ScriptError> {
        Script::parse(text, Path::new("scripts/test.ron"))
    }

    /// (line, column, message) of a failed parse.
    fn error_at(text: &str) -> (usize, usize, String) {
        match parse(text) {
            Err(ScriptError::Invalid {
                line,
                column,
                message,
                ..
            }) => (line, column, message),
            other => panic!("expected an error, got {other:?}"),
        }
    }

    #[test]
    fn the_example_parses() {
        let s = parse(EXAMPLE).unwrap();
        assert_eq!(s.part, "part.stl");
        assert_eq!(s.units, Units::Mm);
        assert_eq!(s.start, Point::new(0.0, 0.0, 150.0));
        assert_eq!(
            s.steps,
            vec![
                Step::Move {
                    to: Point::new(10.0, 20.0, 35.0),
                    speed: 50.0
                },
                Step::Hold { ms: 100 },
                Step::Click
            ]
        );
        assert_eq!((s.probe, s.stylus, s.extension), (None, None, None));
        assert_eq!(s.head, HeadAngles::default());
        assert_eq!(s.offset, DEFAULT_OFFSET);
        assert_eq!(s.pose, PartPose::default());
        assert_eq!(
            s_part_path(),
            PathBuf::from("/data/scripts/part.stl"),
            "relative to the script's folder"
        );
    }

    fn s_part_path() -> PathBuf {
        parse(EXAMPLE)
            .unwrap()
            .part_path(Path::new("/data/scripts/a.ron"))
    }

    #[test]
    fn every_optional_field_parses_without_some() {
        let text = EXAMPLE.replace(
            "    steps: [",
            r#"    probe: "TP20",
    stylus: "M2 20mm",
    extension: "EM1",
    head: (a: 90.0, b: -97.5),
    offset: 2.5,
    pose: (translation: (1, 2.5, -3), rotation: (0.0, 90.0, 0.0)),
    steps: [
        Press,
        Release,"#,
        );
        let s = parse(&text).unwrap();
        assert_eq!(s.probe.as_deref(), Some("TP20"));
        assert_eq!(s.stylus.as_deref(), Some("M2 20mm"));
        assert_eq!(s.extension.as_deref(), Some("EM1"));
        assert_eq!(s.head, HeadAngles { a: 90.0, b: -97.5 });
        assert_eq!(s.offset, 2.5);
        assert_eq!(s.pose.translation, Vector::new(1.0, 2.5, -3.0));
        assert_eq!(s.pose.rotation, Vector::new(0.0, 90.0, 0.0));
        assert_eq!(&s.steps[..2], &[Step::Press, Step::Release]);
        // Writing it back gives a text that parses to the same script.
        let again = parse(&s.to_text().unwrap()).unwrap();
        assert_eq!(again, s);
        // Some(...) is accepted too, and an inch part is read.
        let s = parse(
            &EXAMPLE
                .replace("\"mm\"", "\"in\"")
                .replace("    steps", "    probe: Some(\"TP20\"),\n    steps"),
        )
        .unwrap();
        assert_eq!((s.units, s.probe.as_deref()), (Units::In, Some("TP20")));
    }

    #[test]
    fn a_syntax_error_in_the_steps_reports_its_line_and_column() {
        // Line 7: the second coordinate lacks its comma; the parser stops at the "20.0"
        // which starts at column 24.
        let text = EXAMPLE.replace("Hold(ms: 100)", "Move(to: (10.0 20.0, 35.0), speed: 5.0)");
        let (line, column, message) = error_at(&text);
        assert_eq!((line, column), (7, 24), "{message}");
        assert!(message.starts_with("step 2: "), "{message}");
        let shown = parse(&text).unwrap_err().to_string();
        assert!(
            shown.starts_with("scripts/test.ron:7:24: step 2: "),
            "{shown}"
        );
    }

    #[test]
    fn a_misspelt_field_is_reported_where_it_is() {
        let text = EXAMPLE.replace("speed: 50.0", "sped: 50.0");
        let (line, column, message) = error_at(&text);
        // Column 38 is where `sped` starts.
        assert_eq!((line, column), (6, 38), "{message}");
        assert!(
            message.contains("sped") && message.contains("step 1"),
            "{message}"
        );
        let (line, column, message) = error_at(&EXAMPLE.replace("units:", "unit:"));
        assert_eq!((line, column), (3, 5), "{message}");
        assert!(message.contains("unit"), "{message}");
        let with = |field: &str| EXAMPLE.replace("    steps", &format!("    {field},\n    steps"));
        let (line, column, message) = error_at(&with("pose: (rotaton: (0, 0, 90))"));
        assert_eq!((line, column), (5, 12), "{message}");
        assert!(message.contains("rotaton"), "{message}");
        let (line, _, message) = error_at(&with("head: (a: 0.0, b: 0.0, c: 7.5)"));
        assert_eq!(line, 5, "{message}");
        assert!(message.contains("`c`"), "{message}");
        // Only translation given: rotation defaults to none.
        let s = parse(&with("pose: (translation: (0, 0, 5))")).unwrap();
        assert_eq!(s.pose.translation, Vector::new(0.0, 0.0, 5.0));
        assert_eq!(s.pose.rotation, Vector::zeros());
    }

    #[test]
    fn semantic_errors_point_at_the_value() {
        let cases: [(&str, &str, usize, &str); 8] = [
            ("speed: 50.0", "speed: 0.0", 6, "speed"),
            ("speed: 50.0", "speed: -3.0", 6, "speed"),
            ("speed: 50.0", "speed: inf", 6, "speed"),
            ("(10.0, 20.0, 35.0)", "(10.0, NaN, 35.0)", 6, "finite"),
            ("(0.0, 0.0, 150.0)", "(0.0, NaN, 150.0)", 4, "finite"),
            ("\"mm\"", "\"furlong\"", 3, "unknown unit"),
            (
                "    steps",
                "    head: (a: 10.0, b: 0.0),\n    steps",
                5,
                "index grid",
            ),
            ("    steps", "    offset: 0.0,\n    steps", 5, "offset"),
        ];
        for (from, to, want_line, want_msg) in cases {
            let text = EXAMPLE.replace(from, to);
            let (line, _, message) = error_at(&text);
            assert_eq!(line, want_line, "{to}: {message}");
            assert!(message.contains(want_msg), "{to}: {message}");
            if want_line == 6 {
                assert!(message.starts_with("step 1: "), "{message}");
            }
        }
        let (_, _, message) = error_at(&EXAMPLE.replace("\"part.stl\"", "\"  \""));
        assert!(message.contains("part"), "{message}");
        // A step after good ones carries its own number.
        let text = EXAMPLE.replace("Click,", "Click,\n        Move(to: (0, 0, 0), speed: -1),");
        let (line, _, message) = error_at(&text);
        assert_eq!(line, 9);
        assert!(message.starts_with("step 4: "), "{message}");
    }

    #[test]
    fn path_actions_parse_as_the_operator_writes_them() {
        let actions = [
            ("LinkPath", Action::LinkPath),
            ("CheckPath", Action::CheckPath),
            ("AutoBypass", Action::AutoBypass),
            (
                "InsertAux(segment: 2, at: (1, 2.5, -3))",
                Action::InsertAux {
                    segment: 2,
                    at: Point::new(1.0, 2.5, -3.0),
                },
            ),
            ("BeginTeach(segment: 2)", Action::BeginTeach { segment: 2 }),
            ("EndTeach", Action::EndTeach),
            (
                "ConstraintPlane(segment: 2, through: (0, 0, 9))",
                Action::ConstraintPlane {
                    segment: 2,
                    through: Point::new(0.0, 0.0, 9.0),
                },
            ),
            ("ClearConstraint", Action::ClearConstraint),
            ("DeleteMp(3)", Action::DeleteMp(3)),
            ("MoveMp(from: 3, to: 1)", Action::MoveMp { from: 3, to: 1 }),
            ("Undo", Action::Undo),
            ("Redo", Action::Redo),
        ];
        for (text, want) in actions {
            let s = parse(&EXAMPLE.replace("Click,", &format!("Click,\n        Action({text}),")))
                .unwrap_or_else(|e| panic!("{text}: {e}"));
            assert_eq!(s.steps[3], Step::Action(want), "{text}");
            assert_eq!(parse(&s.to_text().unwrap()).unwrap(), s, "{text}");
        }
        let (line, _, message) =
            error_at(&EXAMPLE.replace("Click,", "Click,\n        Action(MoveMp(from: 3)),"));
        assert_eq!(line, 9, "{message}");
        assert!(
            message.starts_with("step 4: ") && message.contains("to"),
            "{message}"
        );
    }

    #[test]
    fn missing_file_is_an_io_error_naming_it() {
        let err = Script::load(Path::new("/no/such/script.ron")).unwrap_err();
        assert!(matches!(err, ScriptError::Io { .. }));
        assert!(err.to_string().starts_with("/no/such/script.ron: "));
    }
}
