//! Values of the expression language (a subset of Python's), with Python's `str()` formatting.

pub(crate) use super::model::Value;
use std::fmt::Write as _;
use std::rc::Rc;

/// Deepest nesting of a value that a property or parameter may hold (lists, tuples and dicts
/// inside each other; YAML's own bound is 64). Values are built by recursion-free steps, but
/// printing, comparing and dropping them recurses once per level: a chain of properties each
/// wrapping the last (`${[p1]}`, `${[p2]}`, ..) would otherwise build one as deep as the file is
/// long.
pub(crate) const MAX_VALUE_DEPTH: usize = 100;

impl Value {
    pub(crate) fn str(s: &str) -> Value {
        Value::Str(Rc::from(s))
    }

    /// Whether the value nests deeper than `max` levels; `visited` counts the items looked at
    /// (the work done). Recurses at most `max + 1` levels.
    pub(crate) fn deeper_than(&self, max: usize, visited: &mut usize) -> bool {
        fn any_deeper<'v>(
            items: impl Iterator<Item = &'v Value>,
            max: usize,
            visited: &mut usize,
        ) -> bool {
            for x in items {
                if max == 0 {
                    return true;
                }
                *visited += 1;
                if x.deeper_than(max - 1, visited) {
                    return true;
                }
            }
            false
        }
        match self {
            Value::List(v) | Value::Tuple(v) => any_deeper(v.iter(), max, visited),
            Value::Dict(d) => any_deeper(d.iter().flat_map(|(k, v)| [k, v]), max, visited),
            Value::Method(recv, _) => any_deeper(std::iter::once(&**recv), max, visited),
            _ => false,
        }
    }

    /// The length in bytes of `str(value)` (`quote`: of `repr(value)`), or `None` when it is
    /// more than `cap`; `visited` counts the items and string bytes looked at (the work done,
    /// at most about `cap`). Lets `str()`, `repr()`, `%s` and the expander check a printed
    /// form's size before building it (`str([('x' * 1000000)] * 100000)` is 100 GB).
    pub(crate) fn printed_len(
        &self,
        quote: bool,
        cap: usize,
        visited: &mut usize,
    ) -> Option<usize> {
        let seq = |v: &[Value], open: usize, visited: &mut usize| -> Option<usize> {
            let mut n = open;
            for (i, x) in v.iter().enumerate() {
                *visited += 1;
                n += usize::from(i > 0) * 2 + x.printed_len(true, cap.checked_sub(n)?, visited)?;
                if n > cap {
                    return None;
                }
            }
            Some(n)
        };
        let n = match self {
            Value::Str(s) => {
                *visited += s.len() / 8 + 1;
                if quote {
                    py_str_repr_len(s)
                } else {
                    s.len()
                }
            }
            Value::List(v) => seq(v, 2, visited)?,
            Value::Tuple(v) => seq(v, 2 + usize::from(v.len() == 1), visited)?,
            Value::Dict(d) => {
                let mut n = 2;
                for (i, (k, v)) in d.iter().enumerate() {
                    *visited += 1;
                    n += usize::from(i > 0) * 2 + 2;
                    n += k.printed_len(true, cap.checked_sub(n)?, visited)?;
                    n += v.printed_len(true, cap.checked_sub(n)?, visited)?;
                    if n > cap {
                        return None;
                    }
                }
                n
            }
            Value::Block(e) => e.name.len() + 8,
            Value::Method(_, m) => m.len() + 9,
            // Numbers, None, booleans and the rest print in at most 32 bytes (`repr` of a
            // float is at most 24, of an i64 20, of a built-in's name about 40).
            _ => 48,
        };
        (n <= cap).then_some(n)
    }

    /// Python's type name, for messages.
    pub(crate) fn type_name(&self) -> &'static str {
        match self {
            Value::None => "NoneType",
            Value::Bool(_) => "bool",
            Value::Int(_) => "int",
            Value::Float(_) => "float",
            Value::Str(_) => "str",
            Value::List(_) => "list",
            Value::Tuple(_) => "tuple",
            Value::Dict(_) => "dict",
            Value::Block(_) => "block",
            Value::Scope(_) => "namespace",
            Value::Builtin(_) | Value::Method(..) | Value::Lambda(_) => "function",
        }
    }

    /// Python truthiness.
    pub(crate) fn truthy(&self) -> bool {
        match self {
            Value::None => false,
            Value::Bool(b) => *b,
            Value::Int(i) => *i != 0,
            Value::Float(f) => *f != 0.0,
            Value::Str(s) => !s.is_empty(),
            Value::List(v) | Value::Tuple(v) => !v.is_empty(),
            Value::Dict(d) => !d.is_empty(),
            _ => true,
        }
    }

    /// The value as a float, for numbers and booleans.
    pub(crate) fn as_f64(&self) -> Option<f64> {
        match self {
            Value::Bool(b) => Some(f64::from(u8::from(*b))),
            Value::Int(i) => Some(*i as f64),
            Value::Float(f) => Some(*f),
            _ => None,
        }
    }

    /// The value as an integer, for ints and booleans.
    pub(crate) fn as_i64(&self) -> Option<i64> {
        match self {
            Value::Bool(b) => Some(i64::from(*b)),
            Value::Int(i) => Some(*i),
            _ => None,
        }
    }

    /// Python's `str(value)`.
    pub(crate) fn to_py_str(&self) -> String {
        match self {
            Value::Str(s) => s.to_string(),
            _ => {
                let mut out = String::new();
                self.write_repr(&mut out, false);
                out
            }
        }
    }

    /// Python's `repr(value)`.
    pub(crate) fn to_py_repr(&self) -> String {
        let mut out = String::new();
        self.write_repr(&mut out, true);
        out
    }

    fn write_repr(&self, out: &mut String, quote: bool) {
        match self {
            Value::None => out.push_str("None"),
            Value::Bool(true) => out.push_str("True"),
            Value::Bool(false) => out.push_str("False"),
            Value::Int(i) => {
                let _ = write!(out, "{i}");
            }
            Value::Float(f) => out.push_str(&py_float_repr(*f)),
            Value::Str(s) => {
                if quote {
                    out.push_str(&py_str_repr(s));
                } else {
                    out.push_str(s);
                }
            }
            Value::List(v) => {
                out.push('[');
                for (i, x) in v.iter().enumerate() {
                    if i > 0 {
                        out.push_str(", ");
                    }
                    x.write_repr(out, true);
                }
                out.push(']');
            }
            Value::Tuple(v) => {
                out.push('(');
                for (i, x) in v.iter().enumerate() {
                    if i > 0 {
                        out.push_str(", ");
                    }
                    x.write_repr(out, true);
                }
                if v.len() == 1 {
                    out.push(',');
                }
                out.push(')');
            }
            Value::Dict(d) => {
                out.push('{');
                for (i, (k, v)) in d.iter().enumerate() {
                    if i > 0 {
                        out.push_str(", ");
                    }
                    k.write_repr(out, true);
                    out.push_str(": ");
                    v.write_repr(out, true);
                }
                out.push('}');
            }
            Value::Block(e) => {
                let _ = write!(out, "<block {}>", e.name);
            }
            Value::Scope(_) => out.push_str("<namespace>"),
            Value::Builtin(n) => {
                let _ = write!(out, "<built-in function {n}>");
            }
            Value::Method(_, n) => {
                let _ = write!(out, "<method {n}>");
            }
            Value::Lambda(_) => out.push_str("<lambda>"),
        }
    }

    /// Python's `==`.
    pub(crate) fn py_eq(&self, other: &Value) -> bool {
        match (self, other) {
            (Value::None, Value::None) => true,
            (Value::Str(a), Value::Str(b)) => a == b,
            (Value::List(a), Value::List(b)) | (Value::Tuple(a), Value::Tuple(b)) => {
                a.len() == b.len() && a.iter().zip(b.iter()).all(|(x, y)| x.py_eq(y))
            }
            (Value::Dict(a), Value::Dict(b)) => {
                a.len() == b.len()
                    && a.iter()
                        .all(|(k, v)| b.iter().any(|(k2, v2)| k.py_eq(k2) && v.py_eq(v2)))
            }
            (Value::Int(a), Value::Int(b)) => a == b,
            (Value::Bool(a), Value::Bool(b)) => a == b,
            (a, b) => match (a.as_f64(), b.as_f64()) {
                (Some(x), Some(y)) => x == y,
                _ => match (a, b) {
                    (Value::Block(x), Value::Block(y)) => Rc::ptr_eq(x, y),
                    (Value::Scope(x), Value::Scope(y)) => Rc::ptr_eq(x, y),
                    (Value::Builtin(x), Value::Builtin(y)) => x == y,
                    _ => false,
                },
            },
        }
    }
}

/// Python's `repr()` of a string: single quotes unless the text holds a single quote and no
/// double quote.
/// The length of [`py_str_repr`]`(s)`, counted without building it.
pub(crate) fn py_str_repr_len(s: &str) -> usize {
    let q = if s.contains('\'') && !s.contains('"') {
        '"'
    } else {
        '\''
    };
    2 + s
        .chars()
        .map(|c| match c {
            '\\' | '\n' | '\r' | '\t' => 2,
            c if c == q => 2,
            c if (c as u32) < 0x20 || c as u32 == 0x7f => 4,
            c => c.len_utf8(),
        })
        .sum::<usize>()
}

pub(crate) fn py_str_repr(s: &str) -> String {
    let q = if s.contains('\'') && !s.contains('"') {
        '"'
    } else {
        '\''
    };
    let mut out = String::with_capacity(s.len() + 2);
    out.push(q);
    for c in s.chars() {
        match c {
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if c == q => {
                out.push('\\');
                out.push(c);
            }
            c if (c as u32) < 0x20 || c as u32 == 0x7f => {
                let _ = write!(out, "\\x{:02x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push(q);
    out
}

/// The shortest round-trip decimal digits of a finite, non-zero `x` and the decimal exponent of
/// the first digit: `x = 0.d1d2d3... * 10^(exp + 1)` (sign dropped).
fn shortest_digits(x: f64) -> (String, i32) {
    let s = format!("{:e}", x.abs());
    let (mant, exp) = s.split_once('e').expect("`{:e}` has an exponent");
    let digits: String = mant.chars().filter(char::is_ascii_digit).collect();
    (digits, exp.parse().expect("`{:e}` exponent is an integer"))
}

/// Python's `repr(float)` (and `str(float)`): the shortest digits that round-trip, in fixed
/// notation when the exponent is in `-4..16` (always with a fractional part, `1.0`), else
/// scientific (`1e-05`, `1.5e+16`).
pub(crate) fn py_float_repr(x: f64) -> String {
    if x.is_nan() {
        return "nan".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf".into() } else { "-inf".into() };
    }
    if x == 0.0 {
        return if x.is_sign_negative() {
            "-0.0".into()
        } else {
            "0.0".into()
        };
    }
    let (digits, exp) = shortest_digits(x);
    let mut out = String::new();
    if x < 0.0 {
        out.push('-');
    }
    if (-4..16).contains(&exp) {
        if exp < 0 {
            out.push_str("0.");
            for _ in 0..(-exp - 1) {
                out.push('0');
            }
            out.push_str(&digits);
        } else {
            let int_len = exp as usize + 1;
            if digits.len() <= int_len {
                out.push_str(&digits);
                for _ in digits.len()..int_len {
                    out.push('0');
                }
                out.push_str(".0");
            } else {
                out.push_str(&digits[..int_len]);
                out.push('.');
                out.push_str(&digits[int_len..]);
            }
        }
    } else {
        out.push_str(&digits[..1]);
        if digits.len() > 1 {
            out.push('.');
            out.push_str(&digits[1..]);
        }
        let _ = write!(out, "e{}{:02}", if exp < 0 { '-' } else { '+' }, exp.abs());
    }
    out
}

/// Python's `int(text)` for a string: optional whitespace and sign, decimal digits.
pub(crate) fn py_parse_int(s: &str) -> Option<i64> {
    let t = s.trim();
    let body = t.strip_prefix(['+', '-']).unwrap_or(t);
    if body.is_empty() || !body.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    t.parse().ok()
}

/// Python's `float(text)` for a string: decimal and scientific notation, `inf`, `infinity`,
/// `nan` (any case), surrounding whitespace.
pub(crate) fn py_parse_float(s: &str) -> Option<f64> {
    let t = s.trim();
    let body = t.strip_prefix(['+', '-']).unwrap_or(t);
    let lower = body.to_ascii_lowercase();
    let special = matches!(lower.as_str(), "inf" | "infinity" | "nan");
    if !special {
        let mut seen_digit = false;
        let mut seen_e = false;
        let mut prev = ' ';
        for c in body.chars() {
            match c {
                '0'..='9' => seen_digit = true,
                '.' if !seen_e => {}
                'e' | 'E' if seen_digit && !seen_e => seen_e = true,
                '+' | '-' if matches!(prev, 'e' | 'E') => {}
                _ => return None,
            }
            prev = c;
        }
        if !seen_digit {
            return None;
        }
    }
    t.parse::<f64>().ok().or_else(|| {
        let sign = if t.starts_with('-') { -1.0 } else { 1.0 };
        match lower.as_str() {
            "inf" | "infinity" => Some(sign * f64::INFINITY),
            "nan" => Some(f64::NAN),
            _ => None,
        }
    })
}

/// Python's `%`-style and `format()` number formatting: one conversion with its flags.
#[derive(Debug, Default, Clone)]
pub(crate) struct Spec {
    pub fill: Option<char>,
    pub align: Option<char>,
    pub sign: Option<char>,
    pub alt: bool,
    pub zero: bool,
    pub width: usize,
    pub precision: Option<usize>,
    pub kind: Option<char>,
}

/// Formats `v` by `spec`; `percent` selects `%`-formatting defaults (`%s` is `str()`).
pub(crate) fn format_value(v: &Value, spec: &Spec) -> Result<String, String> {
    let body = match spec.kind {
        None | Some('s')
            if !matches!(v, Value::Int(_) | Value::Float(_)) || spec.kind == Some('s') =>
        {
            let mut s = v.to_py_str();
            if let Some(p) = spec.precision {
                s = s.chars().take(p).collect();
            }
            s
        }
        Some('r') => v.to_py_repr(),
        None if matches!(v, Value::Int(_)) => format!("{}", v.as_i64().unwrap_or(0)),
        None => {
            let x = v.as_f64().unwrap_or(0.0);
            match spec.precision {
                Some(p) => general(x, p.max(1), false, true),
                None => py_float_repr(x),
            }
        }
        Some(k @ ('d' | 'i')) => {
            let x = match v {
                Value::Int(i) => *i,
                Value::Bool(b) => i64::from(*b),
                Value::Float(f) if k == 'i' || spec.precision.is_none() => {
                    if f.is_finite() {
                        f.trunc() as i64
                    } else {
                        return Err(format!(
                            "cannot convert {} to an integer",
                            py_float_repr(*f)
                        ));
                    }
                }
                _ => {
                    return Err(format!(
                        "%{k} format: a number is required, not {}",
                        v.type_name()
                    ))
                }
            };
            format!("{x}")
        }
        Some(k @ ('f' | 'F' | 'e' | 'E' | 'g' | 'G' | '%')) => {
            let x = v.as_f64().ok_or_else(|| {
                format!("%{k} format: a number is required, not {}", v.type_name())
            })?;
            let p = spec.precision.unwrap_or(6);
            match k {
                'f' | 'F' => fixed(x, p),
                'e' | 'E' => {
                    let s = sci(x, p);
                    if k == 'E' {
                        s.to_uppercase()
                    } else {
                        s
                    }
                }
                '%' => format!("{}%", fixed(x * 100.0, p)),
                _ => {
                    let s = general(x, p.max(1), spec.alt, false);
                    if k == 'G' {
                        s.to_uppercase()
                    } else {
                        s
                    }
                }
            }
        }
        Some('x') => format!(
            "{:x}",
            v.as_i64().ok_or("%x format: an integer is required")?
        ),
        Some('X') => format!(
            "{:X}",
            v.as_i64().ok_or("%X format: an integer is required")?
        ),
        Some('o') => format!(
            "{:o}",
            v.as_i64().ok_or("%o format: an integer is required")?
        ),
        Some(k) => return Err(format!("unsupported format character '{k}'")),
    };
    let numeric = matches!(v, Value::Int(_) | Value::Float(_) | Value::Bool(_))
        && !matches!(spec.kind, Some('s' | 'r'));
    let mut body = body;
    if numeric && !body.starts_with('-') {
        match spec.sign {
            Some('+') => body.insert(0, '+'),
            Some(' ') => body.insert(0, ' '),
            _ => {}
        }
    }
    let len = body.chars().count();
    if len >= spec.width {
        return Ok(body);
    }
    let pad = spec.width - len;
    if spec.zero && numeric && spec.align.is_none() {
        let (sign, digits) = match body.chars().next() {
            Some(c @ ('-' | '+' | ' ')) => (c.to_string(), body[1..].to_string()),
            _ => (String::new(), body.clone()),
        };
        return Ok(format!("{sign}{}{digits}", "0".repeat(pad)));
    }
    let fill = spec.fill.unwrap_or(' ');
    let align = spec.align.unwrap_or(if numeric { '>' } else { '<' });
    let f = |n: usize| fill.to_string().repeat(n);
    Ok(match align {
        '>' => format!("{}{body}", f(pad)),
        '^' => format!("{}{body}{}", f(pad / 2), f(pad - pad / 2)),
        _ => format!("{body}{}", f(pad)),
    })
}

fn fixed(x: f64, p: usize) -> String {
    if !x.is_finite() {
        return py_float_repr(x);
    }
    format!("{x:.p$}")
}

fn sci(x: f64, p: usize) -> String {
    if !x.is_finite() {
        return py_float_repr(x);
    }
    let s = format!("{x:.p$e}");
    let (m, e) = s.split_once('e').expect("exponent");
    let e: i32 = e.parse().expect("integer exponent");
    format!("{m}e{}{:02}", if e < 0 { '-' } else { '+' }, e.abs())
}

/// `%g` with precision `p`; `repr_like` is `format(x, '.pg')`-without-type behaviour (which keeps
/// one fractional digit, like `str`).
fn general(x: f64, p: usize, alt: bool, repr_like: bool) -> String {
    if !x.is_finite() {
        return py_float_repr(x);
    }
    if x == 0.0 {
        return if repr_like { "0.0".into() } else { "0".into() };
    }
    let s = format!("{:.*e}", p - 1, x);
    let (_, e) = s.split_once('e').expect("exponent");
    let exp: i32 = e.parse().expect("integer exponent");
    let mut out = if exp < -4 || exp >= p as i32 {
        sci(x, p - 1)
    } else {
        fixed(x, (p as i32 - 1 - exp).max(0) as usize)
    };
    if !alt {
        let (m, tail) = match out.find('e') {
            Some(i) => (out[..i].to_string(), out[i..].to_string()),
            None => (out.clone(), String::new()),
        };
        let m = if m.contains('.') {
            m.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            m
        };
        out = format!("{m}{tail}");
        if repr_like && !out.contains(['.', 'e', 'n', 'i']) {
            out.push_str(".0");
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `printed_len` bounds what `str()`/`repr()` print: exact for strings and containers of
    /// them, at least the length for numbers (which it bounds by 48), and `None` past the cap.
    #[test]
    fn printed_len_bounds_the_printed_form() {
        let s = |t: &str| Value::str(t);
        let l = |v: Vec<Value>| Value::List(Rc::new(v));
        let values = [
            s("plain"),
            s("it's"),
            s("a\nb\t\\\u{1}\"'"),
            l(vec![
                s("x"),
                Value::Int(-12),
                Value::Float(1.5e-300),
                Value::None,
            ]),
            Value::Tuple(Rc::new(vec![s("one")])),
            Value::Dict(Rc::new(vec![(s("k"), l(vec![Value::Bool(true)]))])),
            l(vec![]),
        ];
        for v in &values {
            for quote in [false, true] {
                let printed = if quote { v.to_py_repr() } else { v.to_py_str() };
                let mut visited = 0;
                let n = v.printed_len(quote, 1 << 20, &mut visited).unwrap();
                assert!(n >= printed.len(), "{printed}: {n}");
                let only_strings = !format!("{v:?}").contains("Int")
                    && !format!("{v:?}").contains("Float")
                    && !format!("{v:?}").contains("None")
                    && !format!("{v:?}").contains("Bool");
                if only_strings {
                    assert_eq!(n, printed.len(), "{printed}");
                }
                assert_eq!(
                    v.printed_len(quote, n.saturating_sub(1), &mut visited),
                    None
                );
            }
        }
    }

    #[test]
    fn float_repr_is_pythons() {
        // Expected strings are Python 3's repr() of the same literals.
        for (x, s) in [
            (1.0, "1.0"),
            (0.5, "0.5"),
            (0.1 + 0.2, "0.30000000000000004"),
            (1e-5, "1e-05"),
            (0.0001, "0.0001"),
            (1e16, "1e+16"),
            (1.5e16, "1.5e+16"),
            (123456789012345.0, "123456789012345.0"),
            (-2.5, "-2.5"),
            (-0.0, "-0.0"),
            (std::f64::consts::PI, "3.141592653589793"),
            (f64::INFINITY, "inf"),
            (1.2345e-7, "1.2345e-07"),
            (1e300, "1e+300"),
        ] {
            assert_eq!(py_float_repr(x), s, "{x:e}");
        }
    }

    #[test]
    fn python_number_parsing() {
        assert_eq!(py_parse_int(" -12 "), Some(-12));
        assert_eq!(py_parse_int("1.0"), None);
        assert_eq!(py_parse_int("1e3"), None);
        assert_eq!(py_parse_float("1e3"), Some(1000.0));
        assert_eq!(py_parse_float(" .5"), Some(0.5));
        assert_eq!(py_parse_float("-Infinity"), Some(f64::NEG_INFINITY));
        assert_eq!(py_parse_float("0 0 1"), None);
        assert_eq!(py_parse_float("e5"), None);
        assert_eq!(py_parse_float("abc"), None);
    }

    #[test]
    fn percent_formats() {
        let spec = |kind, precision, width, zero| Spec {
            kind: Some(kind),
            precision,
            width,
            zero,
            ..Spec::default()
        };
        // Python: '%.3f' % 1.23456 == '1.235', '%05d' % 42 == '00042', '%g' % 1e-5 == '1e-05',
        // '%g' % 0.5 == '0.5', '%e' % 1234.5 == '1.234500e+03', '%s' % 1.0 == '1.0'.
        assert_eq!(
            format_value(&Value::Float(1.23456), &spec('f', Some(3), 0, false)).unwrap(),
            "1.235"
        );
        assert_eq!(
            format_value(&Value::Int(42), &spec('d', None, 5, true)).unwrap(),
            "00042"
        );
        assert_eq!(
            format_value(&Value::Float(1e-5), &spec('g', None, 0, false)).unwrap(),
            "1e-05"
        );
        assert_eq!(
            format_value(&Value::Float(0.5), &spec('g', None, 0, false)).unwrap(),
            "0.5"
        );
        assert_eq!(
            format_value(&Value::Float(1234.5), &spec('e', None, 0, false)).unwrap(),
            "1.234500e+03"
        );
        assert_eq!(
            format_value(&Value::Float(1.0), &spec('s', None, 0, false)).unwrap(),
            "1.0"
        );
    }
}
