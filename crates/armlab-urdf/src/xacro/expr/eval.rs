//! The evaluator: names, literals, operators' dispatch, attributes and subscripts.

use super::*;

/// Where names come from.
#[derive(Clone)]
pub(crate) enum Names {
    /// `${..}`: the properties of a scope, then xacro's globals.
    Xacro(Rc<Scope>),
    /// `$(eval ..)`: substitution arguments (converted to numbers or booleans when they read
    /// as such) and the few functions roslaunch's `eval` offers.
    Subst,
}

/// The evaluator: the name source, local bindings (comprehension and lambda variables) and the
/// host.
pub(crate) struct Eval<'h, H: Host> {
    pub names: Names,
    pub(super) locals: Vec<(String, Value)>,
    pub(super) depth: usize,
    pub host: &'h mut H,
}

pub(super) const MATH_CONSTS: [(&str, f64); 5] = [
    ("pi", std::f64::consts::PI),
    ("e", std::f64::consts::E),
    ("tau", std::f64::consts::TAU),
    ("inf", f64::INFINITY),
    ("nan", f64::NAN),
];

pub(super) const MATH_FUNCS: [&str; 39] = [
    "sin",
    "cos",
    "tan",
    "asin",
    "acos",
    "atan",
    "atan2",
    "sinh",
    "cosh",
    "tanh",
    "asinh",
    "acosh",
    "atanh",
    "sqrt",
    "cbrt",
    "exp",
    "exp2",
    "expm1",
    "log",
    "log10",
    "log2",
    "log1p",
    "pow",
    "fabs",
    "floor",
    "ceil",
    "trunc",
    "fmod",
    "hypot",
    "degrees",
    "radians",
    "copysign",
    "isnan",
    "isinf",
    "isfinite",
    "factorial",
    "gcd",
    "isclose",
    "fsum",
];

pub(super) const PY_FUNCS: [&str; 30] = [
    "list",
    "dict",
    "map",
    "len",
    "str",
    "float",
    "int",
    "bool",
    "min",
    "max",
    "round",
    "sorted",
    "range",
    "abs",
    "all",
    "any",
    "divmod",
    "enumerate",
    "filter",
    "ord",
    "chr",
    "repr",
    "reversed",
    "set",
    "sum",
    "tuple",
    "zip",
    "isinstance",
    "type",
    "frozenset",
];

pub(super) const XACRO_FUNCS: [&str; 10] = [
    "load_yaml",
    "abs_filename",
    "dotify",
    "xacro.arg",
    "message",
    "warning",
    "error",
    "print_location",
    "fatal",
    "tokenize",
];

pub(super) fn static_name(table: &'static [&'static str], name: &str) -> Option<&'static str> {
    table.iter().copied().find(|n| *n == name)
}

/// A global name of `${..}` expressions.
pub(super) fn global(name: &str) -> Option<Value> {
    if let Some((_, v)) = MATH_CONSTS.iter().find(|(n, _)| *n == name) {
        return Some(Value::Float(*v));
    }
    match name {
        "math" | "python" | "xacro" => {
            return Some(Value::Builtin(match name {
                "math" => "math",
                "python" => "python",
                _ => "xacro",
            }))
        }
        "load_yaml" | "abs_filename" | "dotify" => {
            return static_name(&XACRO_FUNCS, name).map(Value::Builtin)
        }
        _ => {}
    }
    static_name(&MATH_FUNCS, name)
        .or_else(|| static_name(&PY_FUNCS, name))
        .map(Value::Builtin)
}

pub(super) fn module_attr(module: &str, name: &str) -> Option<Value> {
    match module {
        "math" => MATH_CONSTS
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, v)| Value::Float(*v))
            .or_else(|| static_name(&MATH_FUNCS, name).map(Value::Builtin)),
        "python" => static_name(&PY_FUNCS, name).map(Value::Builtin),
        "xacro" => {
            if name == "arg" {
                Some(Value::Builtin("xacro.arg"))
            } else {
                static_name(&XACRO_FUNCS, name).map(Value::Builtin)
            }
        }
        _ => None,
    }
}

/// roslaunch's `convert_value(.., 'auto')`: a float when the text has a `.`, else an int, else a
/// boolean for `true`/`false` (any case), else the text.
pub(crate) fn auto_convert(s: &str) -> Value {
    if s.contains('.') {
        if let Some(f) = py_parse_float(s) {
            return Value::Float(f);
        }
    } else if let Some(i) = py_parse_int(s) {
        return Value::Int(i);
    }
    match s.to_ascii_lowercase().as_str() {
        "true" => Value::Bool(true),
        "false" => Value::Bool(false),
        _ => Value::str(s),
    }
}

/// `repr(v)` for a message: the value when it prints in at most 200 bytes, else its type.
pub(super) fn short_repr(v: &Value) -> String {
    let mut visited = 0;
    match v.printed_len(true, 200, &mut visited) {
        Some(_) => v.to_py_repr(),
        None => format!("(a {} too long to print)", v.type_name()),
    }
}

/// `str(v)` for a message: at most 200 bytes (longer ones end in `...`).
pub(super) fn short_str(v: &Value) -> String {
    let mut visited = 0;
    let s = match (v, v.printed_len(false, 200, &mut visited)) {
        (Value::Str(s), _) => s.to_string(),
        (_, Some(_)) => v.to_py_str(),
        (_, None) => return format!("(a {} too long to print)", v.type_name()),
    };
    match s.char_indices().nth(200) {
        Some((k, _)) => format!("{}...", &s[..k]),
        None => s,
    }
}

/// A value as a hash key, with Python's equality (`1 == 1.0 == True`); `None` for the types
/// Python cannot hash (lists, dicts) and for functions and blocks.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub(super) enum Key {
    None,
    Int(i64),
    Float(u64),
    Str(Rc<str>),
    Tuple(Vec<Key>),
}

pub(super) fn key_of(v: &Value) -> Option<Key> {
    Some(match v {
        Value::None => Key::None,
        Value::Bool(b) => Key::Int(i64::from(*b)),
        Value::Int(i) => Key::Int(*i),
        Value::Float(f) => {
            if f.fract() == 0.0 && *f >= -9.223_372_036_854_775e18 && *f < 9.223_372_036_854_775e18
            {
                Key::Int(*f as i64)
            } else {
                Key::Float(f.to_bits())
            }
        }
        Value::Str(s) => Key::Str(s.clone()),
        Value::Tuple(t) => Key::Tuple(t.iter().map(key_of).collect::<Option<_>>()?),
        _ => return None,
    })
}

/// The key of `v`, or Python's "unhashable type" error.
pub(super) fn hash_key(v: &Value) -> R<Key> {
    key_of(v).ok_or_else(|| EvalError::Other(format!("unhashable type: '{}'", v.type_name())))
}

/// Builds a dict in insertion order, a later value replacing an earlier one of an equal key,
/// in linear time (a hash index; a dict literal of N keys used to compare each key with all
/// before it).
#[derive(Default)]
pub(crate) struct DictBuilder {
    index: std::collections::HashMap<Key, usize>,
    out: Vec<(Value, Value)>,
}

impl DictBuilder {
    pub(crate) fn insert(&mut self, k: Value, v: Value) -> R<()> {
        match self.index.entry(hash_key(&k)?) {
            std::collections::hash_map::Entry::Occupied(e) => self.out[*e.get()].1 = v,
            std::collections::hash_map::Entry::Vacant(e) => {
                e.insert(self.out.len());
                self.out.push((k, v));
            }
        }
        Ok(())
    }

    pub(crate) fn finish(self) -> Vec<(Value, Value)> {
        self.out
    }
}

/// The work units reading `v` costs: its bytes for a string ([`BYTES_PER_STEP`] a unit), its
/// items for a list, tuple or dict, nothing for the rest.
pub(super) fn shallow_size(v: &Value) -> usize {
    match v {
        Value::Str(s) => s.len() / BYTES_PER_STEP,
        Value::List(l) | Value::Tuple(l) => l.len(),
        Value::Dict(d) => d.len(),
        Value::Method(recv, _) => shallow_size(recv),
        _ => 0,
    }
}

pub(super) fn list_of(v: &Value) -> R<Rc<Vec<Value>>> {
    Ok(match v {
        Value::List(l) | Value::Tuple(l) => l.clone(),
        Value::Str(s) => Rc::new(
            s.chars()
                .map(|c| Value::str(c.encode_utf8(&mut [0; 4])))
                .collect(),
        ),
        Value::Dict(d) => Rc::new(d.iter().map(|(k, _)| k.clone()).collect()),
        other => return err(format!("'{}' object is not iterable", other.type_name())),
    })
}

pub(super) fn num(v: &Value, what: &str) -> R<f64> {
    v.as_f64().ok_or_else(|| {
        EvalError::Other(format!(
            "{what}: a number is required, not '{}'",
            v.type_name()
        ))
    })
}

pub(super) fn int_result(r: Option<i64>) -> R<Value> {
    r.map(Value::Int).ok_or_else(|| {
        EvalError::Other("integer overflow (expressions use 64-bit integers)".into())
    })
}

pub(super) fn float_ok(x: f64, what: &str) -> R<Value> {
    if x.is_nan() {
        return err(format!("math domain error in {what}"));
    }
    Ok(Value::Float(x))
}

pub(super) fn index_of(len: usize, i: i64) -> Option<usize> {
    let i = if i < 0 { i + len as i64 } else { i };
    (0..len as i64).contains(&i).then_some(i as usize)
}

pub(super) fn compare(a: &Value, b: &Value) -> R<std::cmp::Ordering> {
    use std::cmp::Ordering;
    match (a, b) {
        (Value::Str(x), Value::Str(y)) => Ok(x.cmp(y)),
        (Value::List(x), Value::List(y)) | (Value::Tuple(x), Value::Tuple(y)) => {
            for (p, q) in x.iter().zip(y.iter()) {
                if !p.py_eq(q) {
                    return compare(p, q);
                }
            }
            Ok(x.len().cmp(&y.len()))
        }
        _ => match (a, b) {
            (Value::Int(x), Value::Int(y)) => Ok(x.cmp(y)),
            _ => match (a.as_f64(), b.as_f64()) {
                (Some(x), Some(y)) => Ok(x.partial_cmp(&y).unwrap_or(Ordering::Equal)),
                _ => err(format!(
                    "'<' not supported between '{}' and '{}'",
                    a.type_name(),
                    b.type_name()
                )),
            },
        },
    }
}

pub(super) fn contains(container: &Value, item: &Value) -> R<bool> {
    Ok(match container {
        Value::Str(s) => match item {
            Value::Str(t) => s.contains(&**t),
            _ => return err("'in <string>' requires a string as left operand"),
        },
        Value::List(l) | Value::Tuple(l) => l.iter().any(|x| x.py_eq(item)),
        Value::Dict(d) => d.iter().any(|(k, _)| k.py_eq(item)),
        Value::Scope(_) => false,
        other => {
            return err(format!(
                "argument of type '{}' is not iterable",
                other.type_name()
            ))
        }
    })
}

/// Python's `round`: halves to even.
pub(super) fn python_round(x: f64) -> f64 {
    x.round_ties_even()
}

impl<'h, H: Host> Eval<'h, H> {
    pub(crate) fn new(names: Names, host: &'h mut H) -> Self {
        Eval {
            names,
            locals: Vec::new(),
            depth: 0,
            host,
        }
    }

    /// Parses and evaluates `src`.
    pub(crate) fn eval_str(&mut self, src: &str) -> R<Value> {
        let e = parse(src)?;
        self.host.tick(src.len() / 8 + 1)?;
        self.eval(&e)
    }

    pub(super) fn lookup(&mut self, name: &str) -> R<Value> {
        if let Some((_, v)) = self.locals.iter().rev().find(|(n, _)| n == name) {
            return Ok(v.clone());
        }
        match self.names.clone() {
            Names::Xacro(scope) => {
                if let Some(v) = self.host.get(&scope, name)? {
                    return Ok(v);
                }
                global(name).ok_or_else(|| EvalError::Undefined(name.to_string()))
            }
            Names::Subst => {
                match name {
                    "true" | "True" => return Ok(Value::Bool(true)),
                    "false" | "False" => return Ok(Value::Bool(false)),
                    "arg" | "dirname" | "env" | "optenv" | "find" => {
                        return Ok(Value::Builtin(match name {
                            "arg" => "eval.arg",
                            "dirname" => "eval.dirname",
                            "env" => "eval.env",
                            "optenv" => "eval.optenv",
                            _ => "eval.find",
                        }))
                    }
                    "list" | "dict" | "map" | "str" | "float" | "int" => {
                        return Ok(Value::Builtin(
                            static_name(&PY_FUNCS, name).expect("listed"),
                        ))
                    }
                    _ => {}
                }
                if let Some(v) = MATH_CONSTS.iter().find(|(n, _)| *n == name) {
                    return Ok(Value::Float(v.1));
                }
                if let Some(f) = static_name(&MATH_FUNCS, name) {
                    return Ok(Value::Builtin(f));
                }
                match self.host.arg_opt(name) {
                    Some(s) => Ok(auto_convert(&s)),
                    None => Err(EvalError::Undefined(name.to_string())),
                }
            }
        }
    }

    /// Charges building a string of `n` bytes (refused past [`MAX_LEN`]), before it is built.
    pub(super) fn charge_bytes(&mut self, n: usize) -> R<()> {
        self.check_len(n)?;
        self.host.tick(n / BYTES_PER_STEP + 1)
    }

    /// Charges building a list of `n` items (refused past [`MAX_LEN`]), before it is built.
    pub(super) fn charge_items(&mut self, n: usize) -> R<()> {
        self.check_len(n)?;
        self.host.tick(n)
    }

    /// Charges reading the values: each string by its bytes, each list or dict by its items
    /// (not their contents: see [`Eval::charge_deep`]).
    pub(super) fn charge_read<'v>(&mut self, vs: impl IntoIterator<Item = &'v Value>) -> R<()> {
        let n: usize = vs.into_iter().map(shallow_size).sum();
        self.host.tick(n)
    }

    /// Charges an operation that walks the whole value (comparison, membership, printing):
    /// every item and string byte inside it, the walk stopping at [`MAX_LEN`].
    pub(super) fn charge_deep(&mut self, v: &Value) -> R<()> {
        let mut visited = 0;
        let _ = v.printed_len(true, MAX_LEN, &mut visited);
        self.host.tick(visited)
    }

    /// `str(v)` (`quote`: `repr(v)`), its length checked and charged before it is built.
    pub(super) fn printed(&mut self, v: &Value, quote: bool) -> R<String> {
        if let (Value::Str(s), false) = (v, quote) {
            self.host.tick(s.len() / BYTES_PER_STEP + 1)?;
            return Ok(s.to_string());
        }
        let mut visited = 0;
        let n = v.printed_len(quote, MAX_LEN, &mut visited);
        self.host.tick(visited)?;
        let Some(n) = n else {
            return err(format!(
                "the printed form of a {} is longer than the limit ({MAX_LEN} bytes)",
                v.type_name()
            ));
        };
        self.charge_bytes(n)?;
        Ok(if quote { v.to_py_repr() } else { v.to_py_str() })
    }

    /// The items of an iterable ([`list_of`]), charged by its size.
    pub(super) fn items(&mut self, v: &Value) -> R<Rc<Vec<Value>>> {
        self.charge_read([v])?;
        list_of(v)
    }

    pub(super) fn check_len(&self, n: usize) -> R<()> {
        if n > MAX_LEN {
            return err(format!(
                "a string or list of {n} items is longer than the limit ({MAX_LEN})"
            ));
        }
        Ok(())
    }

    /// Evaluates a syntax tree (one level of the expansion's recursion per node on the path:
    /// [`Host::enter`]).
    pub(crate) fn eval(&mut self, e: &Expr) -> R<Value> {
        self.host.tick(1)?;
        self.host.enter()?;
        let r = self.eval_node(e);
        self.host.leave();
        r
    }

    fn eval_node(&mut self, e: &Expr) -> R<Value> {
        Ok(match e {
            Expr::Lit(v) => v.clone(),
            Expr::Name(n) => self.lookup(n)?,
            Expr::Attr(obj, name) => {
                let o = self.eval(obj)?;
                self.attr(&o, name)?
            }
            Expr::Index(obj, ix) => {
                let o = self.eval(obj)?;
                let i = self.eval(ix)?;
                self.index(&o, &i)?
            }
            Expr::Slice(obj, parts) => {
                let o = self.eval(obj)?;
                let mut p = [None, None, None];
                for (k, part) in parts.iter().enumerate() {
                    if let Some(x) = part {
                        let v = self.eval(x)?;
                        if !matches!(v, Value::None) {
                            p[k] = Some(v.as_i64().ok_or_else(|| {
                                EvalError::Other("slice indices must be integers".into())
                            })?);
                        }
                    }
                }
                self.charge_read([&o])?;
                slice(&o, p)?
            }
            Expr::Call(f, args, kwargs) => {
                let fv = self.eval(f)?;
                let mut a = Vec::with_capacity(args.len());
                for x in args {
                    a.push(self.eval(x)?);
                }
                let mut kw = Vec::with_capacity(kwargs.len());
                for (k, x) in kwargs {
                    kw.push((k.clone(), self.eval(x)?));
                }
                // Every call reads its receiver and arguments (`s.count('y')`, `len(s)`,
                // `set(l)`): charged by their size before it runs.
                self.charge_read(
                    std::iter::once(&fv)
                        .chain(&a)
                        .chain(kw.iter().map(|(_, v)| v)),
                )?;
                self.call(&fv, a, kw)?
            }
            Expr::Neg(x) => match self.eval(x)? {
                Value::Int(i) => int_result(i.checked_neg())?,
                Value::Bool(b) => Value::Int(-i64::from(b)),
                Value::Float(f) => Value::Float(-f),
                v => return err(format!("bad operand type for unary -: '{}'", v.type_name())),
            },
            Expr::Pos(x) => match self.eval(x)? {
                Value::Bool(b) => Value::Int(i64::from(b)),
                v @ (Value::Int(_) | Value::Float(_)) => v,
                v => return err(format!("bad operand type for unary +: '{}'", v.type_name())),
            },
            Expr::Invert(x) => match self.eval(x)?.as_i64() {
                Some(i) => Value::Int(!i),
                None => return err("bad operand type for unary ~"),
            },
            Expr::Not(x) => Value::Bool(!self.eval(x)?.truthy()),
            Expr::And(a, b) => {
                let x = self.eval(a)?;
                if x.truthy() {
                    self.eval(b)?
                } else {
                    x
                }
            }
            Expr::Or(a, b) => {
                let x = self.eval(a)?;
                if x.truthy() {
                    x
                } else {
                    self.eval(b)?
                }
            }
            Expr::IfElse(c, a, b) => {
                if self.eval(c)?.truthy() {
                    self.eval(a)?
                } else {
                    self.eval(b)?
                }
            }
            Expr::Bin(op, a, b) => {
                let x = self.eval(a)?;
                let y = self.eval(b)?;
                self.binop(*op, &x, &y)?
            }
            Expr::Cmp(first, rest) => {
                let mut left = self.eval(first)?;
                for (op, e) in rest {
                    let right = self.eval(e)?;
                    // Comparing and membership walk both values (`==` on nested lists, `in`
                    // on a long string).
                    self.charge_deep(&left)?;
                    self.charge_deep(&right)?;
                    let ok = match op {
                        CmpOp::Eq => left.py_eq(&right),
                        CmpOp::Ne => !left.py_eq(&right),
                        CmpOp::Lt => compare(&left, &right)?.is_lt(),
                        CmpOp::Le => compare(&left, &right)?.is_le(),
                        CmpOp::Gt => compare(&left, &right)?.is_gt(),
                        CmpOp::Ge => compare(&left, &right)?.is_ge(),
                        CmpOp::In => contains(&right, &left)?,
                        CmpOp::NotIn => !contains(&right, &left)?,
                        CmpOp::Is => is_same(&left, &right),
                        CmpOp::IsNot => !is_same(&left, &right),
                    };
                    if !ok {
                        return Ok(Value::Bool(false));
                    }
                    left = right;
                }
                Value::Bool(true)
            }
            Expr::List(items) | Expr::Tuple(items) => {
                let mut v = Vec::with_capacity(items.len());
                for x in items {
                    v.push(self.eval(x)?);
                }
                if matches!(e, Expr::List(_)) {
                    Value::List(Rc::new(v))
                } else {
                    Value::Tuple(Rc::new(v))
                }
            }
            Expr::Dict(items) => {
                let mut d = DictBuilder::default();
                for (k, x) in items {
                    let k = self.eval(k)?;
                    let x = self.eval(x)?;
                    self.charge_deep(&k)?;
                    d.insert(k, x)?;
                }
                Value::Dict(Rc::new(d.finish()))
            }
            Expr::Comp(body, var, it, cond) => {
                let it = self.eval(it)?;
                let items = self.items(&it)?;
                let mut out = Vec::new();
                for x in items.iter() {
                    self.locals.push((var.clone(), x.clone()));
                    let keep = match cond {
                        Some(c) => self.eval(c).map(|v| v.truthy()),
                        None => Ok(true),
                    };
                    let r = match keep {
                        Ok(true) => self.eval(body).map(Some),
                        Ok(false) => Ok(None),
                        Err(e) => Err(e),
                    };
                    self.locals.pop();
                    if let Some(v) = r? {
                        out.push(v);
                    }
                }
                Value::List(Rc::new(out))
            }
            Expr::Lambda(l) => Value::Lambda(l.clone()),
        })
    }

    pub(super) fn attr(&mut self, o: &Value, name: &str) -> R<Value> {
        match o {
            Value::Scope(s) => match self.host.get(s, name)? {
                Some(v) => Ok(v),
                None => Err(EvalError::Undefined(name.to_string())),
            },
            Value::Builtin(m @ ("math" | "python" | "xacro")) => module_attr(m, name)
                .ok_or_else(|| EvalError::Other(format!("module '{m}' has no attribute '{name}'"))),
            Value::Dict(d) => {
                self.host.tick(d.len())?;
                if let Some((_, v)) = d
                    .iter()
                    .find(|(k, _)| matches!(k, Value::Str(s) if &**s == name))
                {
                    return Ok(v.clone());
                }
                if matches!(name, "keys" | "values" | "items" | "get") {
                    return Ok(Value::Method(Rc::new(o.clone()), Rc::from(name)));
                }
                err(format!("The yaml dictionary has no key '{name}'"))
            }
            Value::Str(_) | Value::List(_) | Value::Tuple(_) => {
                Ok(Value::Method(Rc::new(o.clone()), Rc::from(name)))
            }
            Value::Float(f) if name == "is_integer" => {
                Ok(Value::Method(Rc::new(Value::Float(*f)), Rc::from(name)))
            }
            other => err(format!(
                "'{}' object has no attribute '{name}'",
                other.type_name()
            )),
        }
    }

    pub(super) fn index(&mut self, o: &Value, i: &Value) -> R<Value> {
        match o {
            Value::List(l) | Value::Tuple(l) => {
                let k = i
                    .as_i64()
                    .ok_or_else(|| EvalError::Other("list indices must be integers".into()))?;
                index_of(l.len(), k)
                    .map(|k| l[k].clone())
                    .ok_or_else(|| EvalError::Other(format!("index {k} out of range")))
            }
            Value::Str(s) => {
                let k = i
                    .as_i64()
                    .ok_or_else(|| EvalError::Other("string indices must be integers".into()))?;
                self.charge_read([o])?;
                let chars: Vec<char> = s.chars().collect();
                index_of(chars.len(), k)
                    .map(|k| Value::str(chars[k].encode_utf8(&mut [0; 4])))
                    .ok_or_else(|| EvalError::Other(format!("string index {k} out of range")))
            }
            Value::Dict(d) => {
                self.host.tick(d.len())?;
                self.charge_deep(i)?;
                d.iter()
                    .find(|(k, _)| k.py_eq(i))
                    .map(|(_, v)| v.clone())
                    .ok_or_else(|| EvalError::Other(format!("key {} not found", short_repr(i))))
            }
            Value::Scope(_) => match i {
                Value::Str(s) => self.attr(o, &s.clone()),
                _ => err("namespace keys are strings"),
            },
            other => err(format!(
                "'{}' object is not subscriptable",
                other.type_name()
            )),
        }
    }
}
