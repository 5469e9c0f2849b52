//! The lexer: an expression's source to tokens with their byte offsets.

use super::*;

#[derive(Debug, Clone, PartialEq)]
pub(super) enum Tok {
    Int(i64),
    Float(f64),
    Str(String),
    Name(String),
    Op(&'static str),
    End,
}

pub(super) const OPS: [&str; 36] = [
    "**=", "//=", "**", "//", "==", "!=", "<=", ">=", "<<", ">>", "+=", "-=", "->", ":=", "<", ">",
    "+", "-", "*", "/", "%", "(", ")", "[", "]", "{", "}", ",", ":", ".", "~", "&", "|", "^", "=",
    ";",
];

pub(super) fn lex(src: &str) -> R<Vec<(Tok, usize)>> {
    let b = src.as_bytes();
    let mut i = 0;
    let mut out = Vec::new();
    while i < b.len() {
        let c = b[i];
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        let start = i;
        if c.is_ascii_digit() || (c == b'.' && b.get(i + 1).is_some_and(u8::is_ascii_digit)) {
            let mut j = i;
            let mut is_float = false;
            if c == b'0' && matches!(b.get(i + 1), Some(b'x' | b'X')) {
                j += 2;
                while j < b.len() && b[j].is_ascii_hexdigit() {
                    j += 1;
                }
                let v = i64::from_str_radix(&src[i + 2..j], 16)
                    .or_else(|_| err(format!("bad number '{}'", &src[i..j])))?;
                out.push((Tok::Int(v), start));
                i = j;
                continue;
            }
            while j < b.len() && b[j].is_ascii_digit() {
                j += 1;
            }
            if j < b.len() && b[j] == b'.' {
                is_float = true;
                j += 1;
                while j < b.len() && b[j].is_ascii_digit() {
                    j += 1;
                }
            }
            if j < b.len() && (b[j] == b'e' || b[j] == b'E') {
                let mut k = j + 1;
                if k < b.len() && (b[k] == b'+' || b[k] == b'-') {
                    k += 1;
                }
                if k < b.len() && b[k].is_ascii_digit() {
                    is_float = true;
                    j = k;
                    while j < b.len() && b[j].is_ascii_digit() {
                        j += 1;
                    }
                }
            }
            if j < b.len() && (b[j].is_ascii_alphabetic() || b[j] == b'_') {
                return err(format!("invalid number literal at '{}'", cut(&src[i..])));
            }
            let text = &src[i..j];
            let tok = if is_float {
                Tok::Float(
                    text.parse()
                        .or_else(|_| err(format!("bad number '{}'", cut(text))))?,
                )
            } else {
                match text.parse::<i64>() {
                    Ok(v) => Tok::Int(v),
                    Err(_) => {
                        return err(format!(
                            "integer literal {} is too large (64 bits)",
                            cut(text)
                        ))
                    }
                }
            };
            out.push((tok, start));
            i = j;
            continue;
        }
        if c.is_ascii_alphabetic() || c == b'_' || c >= 0x80 {
            let mut j = i;
            while j < b.len() && (b[j].is_ascii_alphanumeric() || b[j] == b'_' || b[j] >= 0x80) {
                j += 1;
            }
            let word = &src[i..j];
            // String prefixes r'..' / u'..'.
            if matches!(word, "r" | "u" | "R" | "U")
                && j < b.len()
                && (b[j] == b'\'' || b[j] == b'"')
            {
                let (s, next) = lex_string(src, j, word.eq_ignore_ascii_case("r"))?;
                out.push((Tok::Str(s), start));
                i = next;
                continue;
            }
            out.push((Tok::Name(word.to_string()), start));
            i = j;
            continue;
        }
        if c == b'\'' || c == b'"' {
            let (s, next) = lex_string(src, i, false)?;
            out.push((Tok::Str(s), start));
            i = next;
            continue;
        }
        match OPS.iter().find(|op| src[i..].starts_with(**op)) {
            Some(op) => {
                out.push((Tok::Op(op), start));
                i += op.len();
            }
            None => {
                let ch = src[i..].chars().next().unwrap_or('?');
                return err(format!("unexpected character '{ch}'"));
            }
        }
    }
    out.push((Tok::End, src.len()));
    Ok(out)
}

pub(super) fn lex_string(src: &str, start: usize, raw: bool) -> R<(String, usize)> {
    let q = src.as_bytes()[start] as char;
    let mut out = String::new();
    let mut chars = src[start + 1..].char_indices();
    while let Some((k, c)) = chars.next() {
        if c == q {
            return Ok((out, start + 1 + k + 1));
        }
        if c == '\\' && !raw {
            match chars.next() {
                Some((_, 'n')) => out.push('\n'),
                Some((_, 't')) => out.push('\t'),
                Some((_, 'r')) => out.push('\r'),
                Some((_, '0')) => out.push('\0'),
                Some((_, e @ ('\\' | '\'' | '"'))) => out.push(e),
                Some((_, e)) => {
                    out.push('\\');
                    out.push(e);
                }
                None => break,
            }
        } else {
            out.push(c);
        }
    }
    err("unterminated string literal")
}
