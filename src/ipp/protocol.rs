//! I++ DME message syntax: tags, argument values, command lines (`00010 GoTo(X(1), ...)`)
//! and response lines (`00010 &`, `00010 # X(1.0)`, `00010 %`, `00010 ! Error(...)`).

use std::fmt;

/// A message tag: five digits for client commands, `E` and four digits for events.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Tag {
    /// `E` tags: event commands and unsolicited event replies.
    pub event: bool,
    pub number: u32,
}

impl Tag {
    /// A command tag, 1..=99999 (0 is the server's own).
    pub fn command(number: u32) -> Tag {
        Tag {
            event: false,
            number,
        }
    }

    /// Parses `00010` or `E0001`.
    pub fn parse(s: &str) -> Option<Tag> {
        let b = s.as_bytes();
        if b.len() != 5 {
            return None;
        }
        let (event, digits) = match b[0] {
            b'E' => (true, &s[1..]),
            _ => (false, s),
        };
        if !digits.bytes().all(|c| c.is_ascii_digit()) {
            return None;
        }
        Some(Tag {
            event,
            number: digits.parse().ok()?,
        })
    }
}

impl fmt::Display for Tag {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.event {
            write!(f, "E{:04}", self.number)
        } else {
            write!(f, "{:05}", self.number)
        }
    }
}

/// An argument value: `12.5`, `"Probe1"`, `X(1)`, `Tool.PtMeasPar.Approach(10)`, `X()`.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Num(f64),
    Str(String),
    /// A (dotted) name with arguments: `X(1)`, `IJK(0, 0, 1)`, `Tool.A()`.
    Call(String, Vec<Value>),
    /// A bare (dotted) name.
    Name(String),
}

impl Value {
    /// `name(v)` with one number.
    pub fn num_call(name: &str, v: f64) -> Value {
        Value::Call(name.to_string(), vec![Value::Num(v)])
    }

    /// The numbers of a call's arguments (`None` if any is not a number).
    pub fn numbers(&self) -> Option<Vec<f64>> {
        match self {
            Value::Call(_, args) => args
                .iter()
                .map(|a| match a {
                    Value::Num(v) => Some(*v),
                    _ => None,
                })
                .collect(),
            _ => None,
        }
    }

    /// The call's name, if it is a call.
    pub fn call_name(&self) -> Option<&str> {
        match self {
            Value::Call(n, _) => Some(n),
            _ => None,
        }
    }
}

/// The first call named `name` (ASCII case-insensitive) among `values`.
pub fn find_call<'a>(values: &'a [Value], name: &str) -> Option<&'a Value> {
    values
        .iter()
        .find(|v| v.call_name().is_some_and(|n| n.eq_ignore_ascii_case(name)))
}

/// A number the way I++ files write them: at most six decimals, no trailing zeros,
/// never `-0`.
pub fn format_number(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    match s {
        "-0" | "" => "0".to_string(),
        s => s.to_string(),
    }
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Num(v) => f.write_str(&format_number(*v)),
            Value::Str(s) => write!(f, "\"{s}\""),
            Value::Name(n) => f.write_str(n),
            Value::Call(n, args) => {
                write!(f, "{n}(")?;
                write_list(f, args)?;
                f.write_str(")")
            }
        }
    }
}

fn write_list(f: &mut fmt::Formatter<'_>, values: &[Value]) -> fmt::Result {
    for (i, v) in values.iter().enumerate() {
        if i > 0 {
            f.write_str(", ")?;
        }
        write!(f, "{v}")?;
    }
    Ok(())
}

/// A comma-separated value list as text.
pub fn list_to_string(values: &[Value]) -> String {
    struct L<'a>(&'a [Value]);
    impl fmt::Display for L<'_> {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            write_list(f, self.0)
        }
    }
    L(values).to_string()
}

/// Parses a comma-separated value list (the whole of `s`).
pub fn parse_values(s: &str) -> Result<Vec<Value>, String> {
    let mut p = Parser {
        s: s.as_bytes(),
        i: 0,
    };
    let v = p.list(None)?;
    p.ws();
    if p.i != p.s.len() {
        return Err(format!("unexpected '{}' at column {}", &s[p.i..], p.i + 1));
    }
    Ok(v)
}

struct Parser<'a> {
    s: &'a [u8],
    i: usize,
}

impl Parser<'_> {
    fn ws(&mut self) {
        while self.i < self.s.len() && self.s[self.i].is_ascii_whitespace() {
            self.i += 1;
        }
    }

    fn peek(&self) -> Option<u8> {
        self.s.get(self.i).copied()
    }

    /// Values up to `close` (or the end when `None`), which is consumed.
    fn list(&mut self, close: Option<u8>) -> Result<Vec<Value>, String> {
        let mut out = Vec::new();
        self.ws();
        if close.is_some() && self.peek() == close {
            self.i += 1;
            return Ok(out);
        }
        if close.is_none() && self.peek().is_none() {
            return Ok(out);
        }
        loop {
            out.push(self.value()?);
            self.ws();
            match self.peek() {
                Some(b',') => self.i += 1,
                c if c == close => {
                    if close.is_some() {
                        self.i += 1;
                    }
                    return Ok(out);
                }
                Some(c) => {
                    return Err(format!(
                        "expected ',' or ')' at column {}, found '{}'",
                        self.i + 1,
                        c as char
                    ))
                }
                None => return Err("missing ')'".into()),
            }
        }
    }

    fn value(&mut self) -> Result<Value, String> {
        self.ws();
        let start = self.i;
        match self.peek() {
            Some(b'"') => {
                self.i += 1;
                while self.i < self.s.len() && self.s[self.i] != b'"' {
                    self.i += 1;
                }
                if self.i == self.s.len() {
                    return Err("unterminated string".into());
                }
                self.i += 1;
                Ok(Value::Str(
                    String::from_utf8_lossy(&self.s[start + 1..self.i - 1]).into_owned(),
                ))
            }
            Some(c) if c.is_ascii_alphabetic() || c == b'_' => {
                while self
                    .peek()
                    .is_some_and(|c| c.is_ascii_alphanumeric() || c == b'_' || c == b'.')
                {
                    self.i += 1;
                }
                let name = String::from_utf8_lossy(&self.s[start..self.i]).into_owned();
                self.ws();
                if self.peek() == Some(b'(') {
                    self.i += 1;
                    Ok(Value::Call(name, self.list(Some(b')'))?))
                } else {
                    Ok(Value::Name(name))
                }
            }
            Some(c) if c.is_ascii_digit() || matches!(c, b'+' | b'-' | b'.') => {
                while self.peek().is_some_and(|c| {
                    c.is_ascii_digit() || matches!(c, b'+' | b'-' | b'.' | b'e' | b'E')
                }) {
                    self.i += 1;
                }
                let text = std::str::from_utf8(&self.s[start..self.i]).unwrap_or("");
                text.parse::<f64>()
                    .map(Value::Num)
                    .map_err(|_| format!("'{text}' is not a number"))
            }
            Some(c) => Err(format!(
                "unexpected '{}' at column {}",
                c as char,
                self.i + 1
            )),
            None => Err("missing value".into()),
        }
    }
}

/// A tagged command: `00010 GoTo(X(1), Y(2), Z(3))`.
#[derive(Clone, Debug, PartialEq)]
pub struct Command {
    pub tag: Tag,
    pub name: String,
    pub args: Vec<Value>,
}

impl Command {
    pub fn new(tag: Tag, name: &str, args: Vec<Value>) -> Command {
        Command {
            tag,
            name: name.to_string(),
            args,
        }
    }

    /// Parses a command line (without its line end).
    pub fn parse(line: &str) -> Result<Command, String> {
        let (tag, rest) = split_tag(line)?;
        let rest = rest.trim();
        let open = rest
            .find('(')
            .ok_or_else(|| format!("'{rest}' has no '(' after the command name"))?;
        let name = rest[..open].trim();
        if name.is_empty() || !name.bytes().all(|c| c.is_ascii_alphanumeric() || c == b'_') {
            return Err(format!("'{name}' is not a command name"));
        }
        let inner = rest[open + 1..]
            .strip_suffix(')')
            .ok_or_else(|| format!("'{rest}' does not end with ')'"))?;
        Ok(Command {
            tag,
            name: name.to_string(),
            args: parse_values(inner)?,
        })
    }
}

impl fmt::Display for Command {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} {}(", self.tag, self.name)?;
        write_list(f, &self.args)?;
        f.write_str(")")
    }
}

fn split_tag(line: &str) -> Result<(Tag, &str), String> {
    let line = line.trim_start();
    let head = line.get(..5).unwrap_or(line);
    let tag = Tag::parse(head).ok_or_else(|| format!("'{line}' does not start with a tag"))?;
    let rest = &line[5..];
    if !rest.is_empty() && !rest.starts_with(' ') {
        return Err(format!("'{line}': a space must follow the tag"));
    }
    Ok((tag, rest))
}

/// The error a server reports: `! Error(severity, code, "command", "text")`.
#[derive(Clone, Debug, PartialEq)]
pub struct IppError {
    pub severity: u32,
    pub code: u32,
    pub command: String,
    pub text: String,
}

impl fmt::Display for IppError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "Error({}, {:04}, \"{}\", \"{}\")",
            self.severity, self.code, self.command, self.text
        )
    }
}

/// What a response line says.
#[derive(Clone, Debug, PartialEq)]
pub enum Reply {
    /// `&`: the command was received.
    Ack,
    /// `# ...`: data.
    Data(Vec<Value>),
    /// `%`: the command is done.
    Done,
    /// `! Error(...)`; `raw` holds the text when it is not in the standard form.
    Error {
        error: Option<IppError>,
        raw: String,
    },
}

/// A tagged response line.
#[derive(Clone, Debug, PartialEq)]
pub struct Response {
    pub tag: Tag,
    pub reply: Reply,
}

impl Response {
    /// Parses a response line (without its line end).
    pub fn parse(line: &str) -> Result<Response, String> {
        let (tag, rest) = split_tag(line)?;
        let rest = rest.trim();
        let reply = match rest.as_bytes().first() {
            Some(b'&') if rest.len() == 1 => Reply::Ack,
            Some(b'%') if rest.len() == 1 => Reply::Done,
            Some(b'#') => Reply::Data(parse_values(&rest[1..])?),
            Some(b'!') => {
                let raw = rest[1..].trim().to_string();
                let error = parse_values(&raw).ok().and_then(|v| error_of(&v));
                Reply::Error { error, raw }
            }
            _ => return Err(format!("'{rest}' is not &, #, % or !")),
        };
        Ok(Response { tag, reply })
    }
}

fn error_of(v: &[Value]) -> Option<IppError> {
    match v {
        [Value::Call(name, args)] if name == "Error" => match args.as_slice() {
            [Value::Num(s), Value::Num(c), Value::Str(cmd), Value::Str(text)] => Some(IppError {
                severity: *s as u32,
                code: *c as u32,
                command: cmd.clone(),
                text: text.clone(),
            }),
            _ => None,
        },
        _ => None,
    }
}

impl fmt::Display for Response {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.reply {
            Reply::Ack => write!(f, "{} &", self.tag),
            Reply::Done => write!(f, "{} %", self.tag),
            Reply::Data(v) => {
                write!(f, "{} # ", self.tag)?;
                write_list(f, v)
            }
            Reply::Error { error: Some(e), .. } => write!(f, "{} ! {e}", self.tag),
            Reply::Error { raw, .. } => write!(f, "{} ! {raw}", self.tag),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commands_parse_and_print_back() {
        let line = "00180 PtMeas(X(75.0), Y(50.0), Z(40.0), IJK(-1.0, 0.0, 0.0))";
        let c = Command::parse(line).unwrap();
        assert_eq!(c.tag, Tag::command(180));
        assert_eq!(c.name, "PtMeas");
        assert_eq!(c.args.len(), 4);
        assert_eq!(c.args[3].numbers(), Some(vec![-1.0, 0.0, 0.0]));
        assert_eq!(
            c.to_string(),
            "00180 PtMeas(X(75), Y(50), Z(40), IJK(-1, 0, 0))"
        );
        assert_eq!(Command::parse(&c.to_string()).unwrap(), c);
        let c = Command::parse("00080 GetProp(Tool.PtMeasPar.Approach())").unwrap();
        assert_eq!(
            c.args,
            vec![Value::Call("Tool.PtMeasPar.Approach".into(), vec![])]
        );
        let c = Command::parse("E0001 OnMoveReportE(Dis(10.0), X(), Tool.A())").unwrap();
        assert!(c.tag.event && c.tag.number == 1 && c.tag.to_string() == "E0001");
        let c = Command::parse("00040 SetTool(\"RefTool\")").unwrap();
        assert_eq!(c.args, vec![Value::Str("RefTool".into())]);
        for bad in [
            "0010 Home()",
            "00010Home()",
            "00010 Home(",
            "00010 (1)",
            "00010 X(1,)",
        ] {
            assert!(Command::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn odd_numbers_from_nist_files() {
        for (s, v) in [
            ("3.099560660275105E+001", 30.99560660275105),
            ("1.", 1.0),
            (".0", 0.0),
            ("-0", 0.0),
            ("10.E-001", 1.0),
            ("00.00", 0.0),
            ("01", 1.0),
            ("+1.0", 1.0),
            ("1.71667E002", 171.667),
        ] {
            assert_eq!(parse_values(s).unwrap(), vec![Value::Num(v)], "{s}");
        }
        assert_eq!(format_number(-0.0000001), "0");
        assert_eq!(format_number(12.5), "12.5");
        assert_eq!(format_number(-3.0), "-3");
    }

    #[test]
    fn responses_of_every_kind() {
        let r =
            Response::parse("00180 # R(0.00000), X(75.00000), Y(50.00000), Z(40.00000)").unwrap();
        match &r.reply {
            Reply::Data(v) => assert_eq!(find_call(v, "x").unwrap().numbers(), Some(vec![75.0])),
            other => panic!("{other:?}"),
        }
        assert_eq!(Response::parse("00010 &").unwrap().reply, Reply::Ack);
        assert_eq!(Response::parse("E0001 %").unwrap().reply, Reply::Done);
        let e = Response::parse("00015 ! Error(2, 1009, \"GoTo\", \"Collision\")").unwrap();
        match &e.reply {
            Reply::Error {
                error: Some(err), ..
            } => {
                assert_eq!((err.severity, err.code), (2, 1009));
                assert_eq!(err.text, "Collision");
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(Response::parse(&e.to_string()).unwrap(), e);
        let odd = Response::parse("00015 ! something broke").unwrap();
        assert!(matches!(odd.reply, Reply::Error { error: None, .. }));
        assert!(Response::parse("00015 ?").is_err());
        assert_eq!(
            Response::parse("00011 # \"Probe1\"").unwrap().reply,
            Reply::Data(vec![Value::Str("Probe1".into())])
        );
    }
}

#[cfg(test)]
mod fuzz {
    use super::*;

    #[test]
    fn arbitrary_lines_never_panic() {
        let mut rng = crate::plan::tests::Rng::new(0x1bb);
        let alphabet: Vec<char> = "0E1 &#%!(),.\"+-eXYZIJK GoTo Ä".chars().collect();
        for _ in 0..5000 {
            let len = rng.range(0.0, 40.0) as usize;
            let s: String = (0..len)
                .map(|_| alphabet[rng.range(0.0, alphabet.len() as f64) as usize])
                .collect();
            let _ = Command::parse(&s);
            let _ = Response::parse(&s);
            let _ = Command::parse(&format!("00010 {s}"));
            let _ = Response::parse(&format!("00010 {s}"));
        }
    }
}
