//! DMIS lexing: physical lines into logical statements (`$$` comments removed, `$`
//! continuations joined), and a statement's text into tokens.

/// One statement's text with its first physical line (1-based).
#[derive(Clone, Debug, PartialEq)]
pub struct LogicalLine {
    pub line: usize,
    pub text: String,
}

/// Splits decoded program text into statements: a `$$` outside a quoted string starts a
/// comment that runs to the end of the line; a single `$` ending a line (after the comment
/// is cut) continues the statement on the next line; blank lines are dropped.
pub fn logical_lines(text: &str) -> Vec<LogicalLine> {
    let mut out = Vec::new();
    let mut pending: Option<LogicalLine> = None;
    let mut in_quote = false;
    for (i, raw) in text.split('\n').enumerate() {
        let raw = raw.strip_suffix('\r').unwrap_or(raw);
        let code = strip_comment(raw, &mut in_quote);
        let trimmed = code.trim_end();
        let (body, continues) = match trimmed.strip_suffix('$') {
            Some(b) => (b, true),
            None => (trimmed, false),
        };
        let entry = pending.get_or_insert_with(|| LogicalLine {
            line: i + 1,
            text: String::new(),
        });
        if entry.text.is_empty() {
            entry.text.push_str(body.trim_start());
            entry.line = i + 1;
        } else {
            entry.text.push_str(body.trim_start());
        }
        if !continues {
            in_quote = false;
            if let Some(done) = pending.take() {
                if !done.text.trim().is_empty() {
                    out.push(LogicalLine {
                        line: done.line,
                        text: done.text.trim().to_string(),
                    });
                }
            }
        }
    }
    if let Some(done) = pending.take() {
        if !done.text.trim().is_empty() {
            out.push(LogicalLine {
                line: done.line,
                text: done.text.trim().to_string(),
            });
        }
    }
    out
}

/// The part of `line` before a `$$` that is not inside a quoted string; `in_quote` carries
/// a string left open across a continuation.
fn strip_comment<'a>(line: &'a str, in_quote: &mut bool) -> &'a str {
    let bytes = line.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'\'' => *in_quote = !*in_quote,
            b'$' if !*in_quote && bytes.get(i + 1) == Some(&b'$') => return &line[..i],
            _ => {}
        }
        i += 1;
    }
    line
}

/// A token of a statement.
#[derive(Clone, Debug, PartialEq)]
pub enum Tok {
    /// A name: letters (any script), digits and `_`, starting with a letter or `_`.
    Word(String),
    /// A number as written (sign included where it is a sign, not an operator).
    Number(f64),
    /// A quoted string, quotes removed.
    Str(String),
    /// A label such as `F(PLN1)`: its kind (`F`) and name (`PLN1`).
    Label(String, String),
    /// Any other character: `/ , = ( ) [ ] .` and the rest.
    Punct(char),
}

/// A token and the byte range of its text in the statement.
#[derive(Clone, Debug, PartialEq)]
pub struct Token {
    pub tok: Tok,
    pub start: usize,
    pub end: usize,
}

/// Label kinds read as `KIND(name)` tokens: features (F, FA), sensors (S, SA), datums and
/// their sets (D, DA, DAT), tolerances (T, TA), output formats (V, VA), devices (DID),
/// macros (M) and a few more.
pub const LABEL_KINDS: &[&str] = &[
    "F", "FA", "S", "SA", "D", "DA", "DAT", "T", "TA", "V", "VA", "DID", "M", "DV", "CR", "DI",
    "DS", "G", "GSA", "KA", "K", "Q", "R", "RT", "SS", "SW", "TL", "FS", "P",
];

/// Tokenises a statement. Errors: an unterminated quoted string or label.
pub fn tokenize(s: &str) -> Result<Vec<Token>, String> {
    let chars: Vec<(usize, char)> = s.char_indices().collect();
    let end_of = |k: usize| chars.get(k).map_or(s.len(), |c| c.0);
    let mut out: Vec<Token> = Vec::new();
    let mut k = 0;
    while k < chars.len() {
        let (start, c) = chars[k];
        if c.is_whitespace() {
            k += 1;
            continue;
        }
        if c == '\'' {
            let mut j = k + 1;
            while j < chars.len() && chars[j].1 != '\'' {
                j += 1;
            }
            if j == chars.len() {
                return Err(format!(
                    "unterminated quoted string starting '{}'",
                    &s[start..]
                ));
            }
            out.push(Token {
                tok: Tok::Str(s[end_of(k + 1)..chars[j].0].to_string()),
                start,
                end: end_of(j + 1),
            });
            k = j + 1;
            continue;
        }
        if c.is_alphabetic() || c == '_' {
            let mut j = k + 1;
            while j < chars.len() && (chars[j].1.is_alphanumeric() || chars[j].1 == '_') {
                j += 1;
            }
            let word = &s[start..end_of(j)];
            let upper = word.to_ascii_uppercase();
            if chars.get(j).map(|c| c.1) == Some('(') && LABEL_KINDS.contains(&upper.as_str()) {
                let mut m = j + 1;
                while m < chars.len() && chars[m].1 != ')' {
                    m += 1;
                }
                if m == chars.len() {
                    return Err(format!("label '{}' has no closing ')'", &s[start..]));
                }
                let name = s[end_of(j + 1)..chars[m].0].trim().to_string();
                out.push(Token {
                    tok: Tok::Label(upper, name),
                    start,
                    end: end_of(m + 1),
                });
                k = m + 1;
            } else {
                out.push(Token {
                    tok: Tok::Word(word.to_string()),
                    start,
                    end: end_of(j),
                });
                k = j;
            }
            continue;
        }
        let after_operand = matches!(
            out.last().map(|t| &t.tok),
            Some(Tok::Number(_) | Tok::Word(_) | Tok::Str(_) | Tok::Label(..) | Tok::Punct(')'))
        );
        if let Some(j) = number_end(&chars, k, !after_operand) {
            let text = &s[start..end_of(j)];
            let v: f64 = text
                .parse()
                .map_err(|_| format!("'{text}' is not a number"))?;
            out.push(Token {
                tok: Tok::Number(v),
                start,
                end: end_of(j),
            });
            k = j;
            continue;
        }
        out.push(Token {
            tok: Tok::Punct(c),
            start,
            end: end_of(k + 1),
        });
        k += 1;
    }
    Ok(out)
}

/// End (char index) of a number starting at `k`: `[+-]digits[.digits][E[+-]digits]`, a
/// sign only where `sign_ok`; `None` if no number starts there.
fn number_end(chars: &[(usize, char)], k: usize, sign_ok: bool) -> Option<usize> {
    let at = |i: usize| chars.get(i).map(|c| c.1);
    let mut j = k;
    if sign_ok && matches!(at(j), Some('+' | '-')) {
        j += 1;
    }
    let int_start = j;
    while at(j).is_some_and(|c| c.is_ascii_digit()) {
        j += 1;
    }
    let mut digits = j - int_start;
    if at(j) == Some('.') {
        let frac_start = j + 1;
        let mut f = frac_start;
        while at(f).is_some_and(|c| c.is_ascii_digit()) {
            f += 1;
        }
        // "1." is a number; "." alone (or ".NE.") is not.
        if f > frac_start || digits > 0 {
            digits += f - frac_start;
            j = f;
        }
    }
    if digits == 0 {
        return None;
    }
    if matches!(at(j), Some('e' | 'E')) {
        let mut e = j + 1;
        if matches!(at(e), Some('+' | '-')) {
            e += 1;
        }
        let exp_start = e;
        while at(e).is_some_and(|c| c.is_ascii_digit()) {
            e += 1;
        }
        if e > exp_start {
            j = e;
        }
    }
    Some(j)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn comments_continuations_and_blank_lines() {
        let text = "$$ header\r\nA/1, $\r\n   2 $$ two\r\n\r\n  B/'it''s $$ not a comment' $$ but this is\nC";
        let lines = logical_lines(text);
        assert_eq!(
            lines,
            vec![
                LogicalLine {
                    line: 2,
                    text: "A/1, 2".into()
                },
                LogicalLine {
                    line: 5,
                    text: "B/'it''s $$ not a comment'".into()
                },
                LogicalLine {
                    line: 6,
                    text: "C".into()
                },
            ]
        );
    }

    #[test]
    fn tokens_of_a_labelled_statement() {
        let toks: Vec<Tok> = tokenize("F(Pünkt 1)=FEAT/POINT,CART,-1.5,+2,3.E+1,.5,-0, 1e002")
            .unwrap()
            .into_iter()
            .map(|t| t.tok)
            .collect();
        assert_eq!(
            toks,
            vec![
                Tok::Label("F".into(), "Pünkt 1".into()),
                Tok::Punct('='),
                Tok::Word("FEAT".into()),
                Tok::Punct('/'),
                Tok::Word("POINT".into()),
                Tok::Punct(','),
                Tok::Word("CART".into()),
                Tok::Punct(','),
                Tok::Number(-1.5),
                Tok::Punct(','),
                Tok::Number(2.0),
                Tok::Punct(','),
                Tok::Number(30.0),
                Tok::Punct(','),
                Tok::Number(0.5),
                Tok::Punct(','),
                Tok::Number(0.0),
                Tok::Punct(','),
                Tok::Number(100.0),
            ]
        );
    }

    #[test]
    fn operators_strings_and_errors() {
        let toks: Vec<Tok> = tokenize("IF/(X .NE. 0)")
            .unwrap()
            .into_iter()
            .map(|t| t.tok)
            .collect();
        assert!(toks.contains(&Tok::Word("NE".into())));
        let toks = tokenize("x = A - 1").unwrap();
        assert_eq!(toks[3].tok, Tok::Punct('-'));
        assert_eq!(toks[4].tok, Tok::Number(1.0));
        assert!(tokenize("DMISMN/'open").is_err());
        assert!(tokenize("SNSLCT/S(P1").is_err());
        let t = tokenize("DMISMN/'a \"b\"'").unwrap();
        assert_eq!(t[2].tok, Tok::Str("a \"b\"".into()));
    }
}
