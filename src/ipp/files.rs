//! NIST's I++ DME test-suite files: `.prg` (the commands a client sends) and `.res` (the
//! server's responses). One message per line; lines holding only `\\` separate messages
//! and lines holding only `:` end the file. Line ends CRLF (LF accepted).

use super::protocol::{Command, Response};

/// A line that is neither a message nor a separator.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("line {line}: {message}")]
pub struct FileError {
    pub line: usize,
    pub message: String,
}

fn message_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim_end_matches('\r').trim()))
        .filter(|(_, l)| !l.is_empty() && *l != "\\\\" && *l != ":")
}

/// Parses a `.prg` command file.
pub fn parse_prg(text: &str) -> Result<Vec<Command>, FileError> {
    message_lines(text)
        .map(|(line, l)| Command::parse(l).map_err(|message| FileError { line, message }))
        .collect()
}

/// Parses a `.res` response file.
pub fn parse_res(text: &str) -> Result<Vec<Response>, FileError> {
    message_lines(text)
        .map(|(line, l)| Response::parse(l).map_err(|message| FileError { line, message }))
        .collect()
}

/// A `.prg` file in NIST's layout: each command, a `\\` line, and two `:` lines at the end.
pub fn write_prg(commands: &[Command]) -> String {
    let mut s = String::new();
    for c in commands {
        s.push_str(&c.to_string());
        s.push_str("\r\n\\\\\r\n");
    }
    s.push_str(":\r\n:\r\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ipp::protocol::{Tag, Value};

    #[test]
    fn layout_round_trips() {
        let cmds = vec![
            Command::new(Tag::command(10), "StartSession", vec![]),
            Command::new(
                Tag::command(20),
                "GoTo",
                vec![Value::num_call("X", 1.5), Value::num_call("Z", -2.0)],
            ),
        ];
        let text = write_prg(&cmds);
        assert_eq!(
            text,
            "00010 StartSession()\r\n\\\\\r\n00020 GoTo(X(1.5), Z(-2))\r\n\\\\\r\n:\r\n:\r\n"
        );
        assert_eq!(parse_prg(&text).unwrap(), cmds);
        let err = parse_prg("00010 StartSession()\n\\\\\nHome()\n").unwrap_err();
        assert_eq!(err.line, 3);
    }
}
