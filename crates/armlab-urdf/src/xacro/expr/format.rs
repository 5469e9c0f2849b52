//! String formatting: `str.format` with format specs, and `%` formatting.

use super::*;

/// Widest field a format spec may ask for (`'{:1000000}'`, `'%1000000d'`): more is refused, never
/// cut silently (`'%99999999999999999999999d'` used to mean width 0).
pub(crate) const MAX_FORMAT_WIDTH: usize = 1_000_000;
/// Largest precision a format spec may ask for.
pub(crate) const MAX_FORMAT_PRECISION: usize = 1_000;

/// A width or precision written in a format spec, refused past `limit`.
fn spec_number(digits: &str, what: &str, limit: usize) -> R<usize> {
    match digits.parse::<usize>() {
        Ok(n) if n <= limit => Ok(n),
        _ => err(format!(
            "format {what} {} is more than the limit of {limit}",
            if digits.len() > 20 {
                format!("{}... ({} digits)", &digits[..20], digits.len())
            } else {
                digits.to_string()
            }
        )),
    }
}

/// Parses a format spec `[[fill]align][sign][#][0][width][.precision][type]`.
pub(super) fn parse_spec(s: &str) -> R<Spec> {
    let c: Vec<char> = s.chars().collect();
    let mut i = 0;
    let mut spec = Spec::default();
    let is_align = |ch: char| matches!(ch, '<' | '>' | '^' | '=');
    if c.len() >= 2 && is_align(c[1]) {
        spec.fill = Some(c[0]);
        spec.align = Some(c[1]);
        i = 2;
    } else if !c.is_empty() && is_align(c[0]) {
        spec.align = Some(c[0]);
        i = 1;
    }
    if i < c.len() && matches!(c[i], '+' | '-' | ' ') {
        spec.sign = Some(c[i]);
        i += 1;
    }
    if i < c.len() && c[i] == '#' {
        spec.alt = true;
        i += 1;
    }
    if i < c.len() && c[i] == '0' {
        spec.zero = true;
        i += 1;
    }
    let mut w = String::new();
    while i < c.len() && c[i].is_ascii_digit() {
        w.push(c[i]);
        i += 1;
    }
    spec.width = if w.is_empty() {
        0
    } else {
        spec_number(&w, "width", MAX_FORMAT_WIDTH)?
    };
    if i < c.len() && c[i] == '.' {
        i += 1;
        let mut p = String::new();
        while i < c.len() && c[i].is_ascii_digit() {
            p.push(c[i]);
            i += 1;
        }
        if p.is_empty() {
            return err(format!("bad format spec '{}'", cut(s)));
        }
        spec.precision = Some(spec_number(&p, "precision", MAX_FORMAT_PRECISION)?);
    }
    if i < c.len() {
        spec.kind = Some(c[i]);
        i += 1;
    }
    if i != c.len() {
        return err(format!("bad format spec '{}'", cut(s)));
    }
    Ok(spec)
}

/// `str.format`: `{}`, `{0}`, `{name}`, `{:spec}`, `{{`/`}}`.
pub(super) fn str_format(fmt: &str, args: &[Value], kwargs: &[(String, Value)]) -> R<String> {
    let mut out = String::new();
    let mut auto = 0;
    let mut chars = fmt.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '{' if chars.peek() == Some(&'{') => {
                chars.next();
                out.push('{');
            }
            '}' if chars.peek() == Some(&'}') => {
                chars.next();
                out.push('}');
            }
            '{' => {
                let mut field = String::new();
                loop {
                    match chars.next() {
                        Some('}') => break,
                        Some(ch) => field.push(ch),
                        None => return err("unmatched '{' in format string"),
                    }
                }
                let (name, spec) = field.split_once(':').unwrap_or((&field, ""));
                let v = if name.is_empty() {
                    auto += 1;
                    args.get(auto - 1)
                } else if let Ok(k) = name.parse::<usize>() {
                    args.get(k)
                } else {
                    kwargs.iter().find(|(k, _)| k == name).map(|(_, v)| v)
                }
                .ok_or_else(|| {
                    EvalError::Other(format!("format field '{{{field}}}' has no value"))
                })?;
                out.push_str(&format_value(v, &parse_spec(spec)?).map_err(EvalError::Other)?);
            }
            '}' => return err("single '}' in format string"),
            c => out.push(c),
        }
        if out.len() > MAX_LEN {
            return err("formatted string too long");
        }
    }
    Ok(out)
}

/// `fmt % args`: `%s %r %d %i %f %e %g %x %o %%` with flags, width and precision.
pub(super) fn percent_format(fmt: &str, args: &Value) -> R<String> {
    let items: Vec<Value> = match args {
        Value::Tuple(t) => t.as_ref().clone(),
        v => vec![v.clone()],
    };
    let mut next = items.into_iter();
    let mut out = String::new();
    let mut chars = fmt.chars().peekable();
    while let Some(c) = chars.next() {
        if c != '%' {
            out.push(c);
            continue;
        }
        if chars.peek() == Some(&'%') {
            chars.next();
            out.push('%');
            continue;
        }
        let mut spec = Spec::default();
        while let Some(&f) = chars.peek() {
            match f {
                '-' => spec.align = Some('<'),
                '+' => spec.sign = Some('+'),
                ' ' => spec.sign = Some(' '),
                '#' => spec.alt = true,
                '0' => spec.zero = true,
                _ => break,
            }
            chars.next();
        }
        let mut w = String::new();
        while let Some(&d) = chars.peek().filter(|d| d.is_ascii_digit()) {
            w.push(d);
            chars.next();
        }
        spec.width = if w.is_empty() {
            0
        } else {
            spec_number(&w, "width", MAX_FORMAT_WIDTH)?
        };
        if chars.peek() == Some(&'.') {
            chars.next();
            let mut p = String::new();
            while let Some(&d) = chars.peek().filter(|d| d.is_ascii_digit()) {
                p.push(d);
                chars.next();
            }
            spec.precision = Some(if p.is_empty() {
                0
            } else {
                spec_number(&p, "precision", MAX_FORMAT_PRECISION)?
            });
        }
        if spec.align.is_some() {
            spec.zero = false;
        }
        let kind = chars
            .next()
            .ok_or_else(|| EvalError::Other("incomplete format".into()))?;
        spec.kind = Some(if kind == 'u' { 'd' } else { kind });
        let v = next
            .next()
            .ok_or_else(|| EvalError::Other("not enough arguments for format string".into()))?;
        out.push_str(&format_value(&v, &spec).map_err(EvalError::Other)?);
        if out.len() > MAX_LEN {
            return err("formatted string too long");
        }
    }
    if next.next().is_some() {
        return err("not all arguments converted during string formatting");
    }
    Ok(out)
}
