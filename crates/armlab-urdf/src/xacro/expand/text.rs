//! Text and attribute content: `${..}` / `$(..)` pieces, literals as xacro reads them, macro
//! parameter lists, and their evaluation in a scope.

use super::*;

/// A piece of attribute or text content.
pub(super) enum Piece<'a> {
    Text(&'a str),
    /// `$$..{` / `$$..(`: the text with one `$` fewer.
    Escaped(&'a str),
    Expr(&'a str),
    Ext(&'a str),
}

/// Splits text into literal text, `${..}` expressions and `$(..)` substitutions, as xacro's
/// lexer does: an expression ends at the first `}`, a substitution at the first `)`.
pub(super) fn lex_text(s: &str) -> Result<Vec<Piece<'_>>, String> {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i] != b'$' {
            let j = s[i..].find('$').map_or(s.len(), |k| i + k);
            out.push(Piece::Text(&s[i..j]));
            i = j;
            continue;
        }
        let mut j = i;
        while j < b.len() && b[j] == b'$' {
            j += 1;
        }
        let dollars = j - i;
        match b.get(j) {
            Some(b'{') | Some(b'(') if dollars > 1 => {
                out.push(Piece::Escaped(&s[i + 1..j + 1]));
                i = j + 1;
            }
            Some(b'{') => match s[j..].find('}') {
                Some(k) => {
                    out.push(Piece::Expr(&s[j + 1..j + k]));
                    i = j + k + 1;
                }
                None => {
                    return Err(format!(
                        "'${{' without a closing '}}' in \"{}\"",
                        excerpt(s)
                    ))
                }
            },
            Some(b'(') => match s[j..].find(')') {
                Some(k) => {
                    out.push(Piece::Ext(&s[j + 1..j + k]));
                    i = j + k + 1;
                }
                None => return Err(format!("'$(' without a closing ')' in \"{}\"", excerpt(s))),
            },
            _ => {
                // Dollars followed by ordinary text (or at the end) are text.
                let k = s[j..].find('$').map_or(s.len(), |k| j + k);
                out.push(Piece::Text(&s[i..k]));
                i = k;
            }
        }
    }
    Ok(out)
}

/// xacro's `_eval_literal`: a string that reads as an int, a float or a boolean becomes one
/// (unless it contains `_`); `'quoted'` loses its quotes.
pub(crate) fn literal(v: Value) -> Value {
    let Value::Str(s) = &v else { return v };
    let t: &str = s;
    if t.len() >= 2 && t.starts_with('\'') && t.ends_with('\'') {
        return Value::str(&t[1..t.len() - 1]);
    }
    if t.contains('_') {
        return v;
    }
    if let Some(i) = py_parse_int(t) {
        return Value::Int(i);
    }
    if let Some(f) = py_parse_float(t) {
        return Value::Float(f);
    }
    match t {
        "true" | "True" => Value::Bool(true),
        "false" | "False" => Value::Bool(false),
        _ => v,
    }
}

/// A text for a message: at most 200 characters (longer ones end in `...`).
pub(super) fn excerpt(s: &str) -> String {
    match s.char_indices().nth(200) {
        Some((k, _)) => format!("{}...", &s[..k]),
        None => s.to_string(),
    }
}

/// xacro's `get_boolean_value` for conditions.
pub(super) fn boolean(v: &Value) -> Option<bool> {
    match v {
        Value::Str(s) => match &**s {
            "true" | "True" => Some(true),
            "false" | "False" => Some(false),
            t => py_parse_float(t).map(|f| f != 0.0),
        },
        v => Some(v.truthy()),
    }
}

pub(super) fn is_identifier(name: &str) -> bool {
    let mut c = name.chars();
    let ok_start = c.next().is_some_and(|f| f.is_alphabetic() || f == '_');
    ok_start
        && c.all(|ch| ch.is_alphanumeric() || ch == '_')
        && !matches!(
            name,
            "False"
                | "None"
                | "True"
                | "and"
                | "as"
                | "assert"
                | "async"
                | "await"
                | "break"
                | "class"
                | "continue"
                | "def"
                | "del"
                | "elif"
                | "else"
                | "except"
                | "finally"
                | "for"
                | "from"
                | "global"
                | "if"
                | "import"
                | "in"
                | "is"
                | "lambda"
                | "nonlocal"
                | "not"
                | "or"
                | "pass"
                | "raise"
                | "return"
                | "try"
                | "while"
                | "with"
                | "yield"
        )
}

pub(super) fn is_xml_name(name: &str) -> bool {
    let mut c = name.chars();
    c.next()
        .is_some_and(|f| f.is_alphabetic() || f == '_' || f == ':')
        && c.all(|ch| ch.is_alphanumeric() || matches!(ch, '_' | '.' | ':' | '-'))
}

/// Parses a macro's `params` string: names, `name:=default`, `name:=^`, `name:=^|default`,
/// `*block`, `**block`.
/// A macro's parameters in order, and the defaults of those that have one.
pub(super) type Params = (Vec<String>, HashMap<String, (bool, Option<String>)>);

pub(super) fn parse_params(s: &str) -> Result<Params, String> {
    let mut params = Vec::new();
    let mut defaults = HashMap::new();
    let mut rest = s.trim_start();
    while !rest.is_empty() {
        let name_end = rest
            .find(|c: char| c.is_whitespace() || c == ':' || c == '=')
            .unwrap_or(rest.len());
        let name = &rest[..name_end];
        let mut after = rest[name_end..].trim_start();
        let has_default = after.starts_with(":=") || after.starts_with('=');
        if name.is_empty() {
            return Err(format!("bad parameter list \"{s}\""));
        }
        if !has_default {
            params.push(name.to_string());
            rest = after;
            continue;
        }
        after = after.strip_prefix(':').unwrap_or(after);
        after = after[1..].trim_start();
        let mut forward = false;
        if let Some(a) = after.strip_prefix('^') {
            forward = true;
            after = a.strip_prefix('|').unwrap_or(a);
        }
        let len = default_len(after);
        let default = &after[..len];
        params.push(name.to_string());
        defaults.insert(
            name.to_string(),
            (forward, (!default.is_empty()).then(|| default.to_string())),
        );
        rest = after[len..].trim_start();
    }
    Ok((params, defaults))
}

/// The length of a default value at the start of `s`: `${..}`, `$(..)`, or a run of quoted
/// strings and non-space characters.
pub(super) fn default_len(s: &str) -> usize {
    let ends_ok = |k: usize| s[k..].chars().next().is_none_or(char::is_whitespace);
    for (open, close) in [("${", '}'), ("$(", ')')] {
        if s.starts_with(open) {
            let mut from = 0;
            while let Some(k) = s[from..].find(close) {
                let end = from + k + 1;
                if ends_ok(end) {
                    return end;
                }
                from = end;
            }
        }
    }
    let b = s.as_bytes();
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            q @ (b'\'' | b'"') => match s[i + 1..].find(q as char) {
                Some(k) => i += k + 2,
                None => return s.len(),
            },
            c if c.is_ascii_whitespace() => break,
            _ => i += 1,
        }
    }
    i
}

impl Expander<'_> {
    /// Evaluates text (an attribute value or text node) at `src`.
    pub(super) fn text(
        &mut self,
        text: &str,
        scope: &Rc<Scope>,
        src: Src,
        element: &str,
    ) -> XResult<Value> {
        if !text.contains('$') {
            return Ok(Value::str(text));
        }
        self.here = src;
        let v = self
            .eval_text(text, scope)
            .map_err(|e| self.eval_error(e, text, src, element))?;
        self.bounded_value(v)
            .map_err(|k| self.error(src, element, k))
    }

    /// `v` when it nests at most [`MAX_VALUE_DEPTH`] levels and prints in at most
    /// [`MAX_LEN`] bytes (what a property, parameter, attribute or text may hold: each is
    /// printed sooner or later); the checks are charged by the items they look at.
    pub(super) fn bounded_value(&mut self, v: Value) -> Result<Value, K> {
        let mut visited = 0;
        let deep = v.deeper_than(MAX_VALUE_DEPTH, &mut visited);
        self.charge(visited)?;
        if deep {
            return Err(K::Limit {
                what: "the nesting of a value (lists, tuples and dicts inside each other)",
                limit: MAX_VALUE_DEPTH,
            });
        }
        if !matches!(v, Value::Str(_)) {
            let mut visited = 0;
            let fits = v.printed_len(false, MAX_LEN, &mut visited).is_some();
            self.charge(visited)?;
            if !fits {
                return Err(K::Limit {
                    what: "the printed size of a value (bytes)",
                    limit: MAX_LEN,
                });
            }
        }
        Ok(v)
    }

    pub(super) fn eval_error(
        &self,
        e: EvalError,
        text: &str,
        src: Src,
        element: &str,
    ) -> XacroError {
        let text = &excerpt(text);
        match e {
            EvalError::Nested(mut x) => {
                if x.element.is_empty() && x.file == src.file && x.pos == src.pos {
                    x.element = element.to_string();
                }
                *x
            }
            EvalError::Undefined(name) => self.error(
                src,
                element,
                K::UndefinedProperty {
                    name,
                    text: text.to_string(),
                },
            ),
            EvalError::Other(reason) => self.error(
                src,
                element,
                K::BadExpression {
                    text: text.to_string(),
                    reason,
                },
            ),
        }
    }

    /// xacro's `eval_text`: one piece keeps its type, several are joined as strings.
    pub(super) fn eval_text(&mut self, text: &str, scope: &Rc<Scope>) -> Result<Value, EvalError> {
        self.enter_level().map_err(|k| self.nested(k))?;
        let r = self.eval_text_inner(text, scope);
        self.leave_level();
        r
    }

    fn eval_text_inner(&mut self, text: &str, scope: &Rc<Scope>) -> Result<Value, EvalError> {
        let pieces = lex_text(text).map_err(EvalError::Other)?;
        let mut results = Vec::with_capacity(pieces.len());
        for p in pieces {
            results.push(match p {
                Piece::Text(t) | Piece::Escaped(t) => Value::str(t),
                Piece::Expr(src) => {
                    let inner = if src.contains('$') {
                        self.eval_text(src, scope)?.to_py_str()
                    } else {
                        src.to_string()
                    };
                    let mut ev = Eval::new(Names::Xacro(scope.clone()), self);
                    ev.eval_str(&inner)?
                }
                Piece::Ext(src) => {
                    let inner = if src.contains('$') {
                        self.eval_text(src, scope)?.to_py_str()
                    } else {
                        src.to_string()
                    };
                    Value::str(&self.extension(&inner)?)
                }
            });
        }
        if results.len() == 1 {
            return Ok(results.pop().expect("one"));
        }
        // The pieces' printed sizes are added up before the text is built.
        let mut total = 0usize;
        for r in &results {
            let mut visited = 0;
            let n = r.printed_len(false, MAX_LEN - total.min(MAX_LEN), &mut visited);
            self.charge(visited).map_err(|k| self.nested(k))?;
            match n {
                Some(n) => total += n,
                None => {
                    return Err(self.nested(K::Limit {
                        what: "the size of a text (bytes)",
                        limit: MAX_LEN,
                    }))
                }
            }
        }
        let mut s = String::with_capacity(total);
        for r in &results {
            s.push_str(&r.to_py_str());
        }
        Ok(Value::str(&s))
    }

    pub(super) fn nested(&self, kind: K) -> EvalError {
        EvalError::Nested(Box::new(self.error(self.here, "", kind)))
    }

    /// A `$(..)` substitution.
    pub(super) fn extension(&mut self, s: &str) -> Result<String, EvalError> {
        if s == "cwd" {
            return Ok(std::env::current_dir()
                .map(|d| d.display().to_string())
                .unwrap_or_else(|_| ".".into()));
        }
        if let Some(expr) = s.strip_prefix("eval ") {
            if expr.contains("__") {
                return Err(self.nested(K::Substitution(
                    "$(eval ...) may not contain double underscores".into(),
                )));
            }
            let mut ev = Eval::new(Names::Subst, self);
            return ev.eval_str(expr).map(|v| v.to_py_str());
        }
        let parts: Vec<&str> = s.split_whitespace().collect();
        let Some((&cmd, args)) = parts.split_first() else {
            return Err(self.nested(K::Substitution(format!("empty substitution $({s})"))));
        };
        match cmd {
            "arg" => {
                let name = one_arg(args, "arg", s)?;
                self.args
                    .get(name)
                    .cloned()
                    .ok_or_else(|| self.nested(K::UndefinedArg(name.to_string())))
            }
            "find" => {
                let name = one_arg(args, "find", s)?;
                self.find(name)
            }
            "env" => {
                let name = one_arg(args, "env", s)?;
                std::env::var(name).map_err(|_| {
                    self.nested(K::Substitution(format!(
                        "environment variable {name} is not set ($({s}))"
                    )))
                })
            }
            "optenv" => match args.split_first() {
                Some((name, default)) => {
                    Ok(std::env::var(name).unwrap_or_else(|_| default.join(" ")))
                }
                None => Err(EvalError::Other(format!(
                    "$(optenv VAR [DEFAULT]) needs a variable: $({s})"
                ))),
            },
            "dirname" => Ok(self.dirname()),
            _ => Err(self.nested(K::Substitution(format!(
                "unknown substitution $({s}): valid are arg, find, env, optenv, dirname, eval, cwd"
            )))),
        }
    }
}

pub(super) fn one_arg<'a>(args: &[&'a str], what: &str, s: &str) -> Result<&'a str, EvalError> {
    match args {
        [a] => Ok(a),
        _ => Err(EvalError::Other(format!(
            "$({what} ..) takes exactly one argument: $({s})"
        ))),
    }
}
