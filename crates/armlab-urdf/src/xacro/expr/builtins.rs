//! Calls: lambdas, Python's built-in functions, `math`, and xacro's own functions.

use super::*;

impl<'h, H: Host> Eval<'h, H> {
    pub(super) fn call(
        &mut self,
        f: &Value,
        args: Vec<Value>,
        kwargs: Vec<(String, Value)>,
    ) -> R<Value> {
        match f {
            Value::Builtin(name) => self.builtin(name, args, kwargs),
            Value::Method(recv, name) => self.method(recv, name, args, kwargs),
            Value::Lambda(l) => {
                let (params, body) = &**l;
                if params.len() != args.len() {
                    return err(format!(
                        "<lambda>() takes {} arguments but {} were given",
                        params.len(),
                        args.len()
                    ));
                }
                self.depth += 1;
                if self.depth > MAX_DEPTH {
                    self.depth -= 1;
                    return err(format!("function calls nested deeper than {MAX_DEPTH}"));
                }
                let mark = self.locals.len();
                self.locals.extend(params.iter().cloned().zip(args));
                let r = self.eval(body);
                self.locals.truncate(mark);
                self.depth -= 1;
                r
            }
            other => err(format!("'{}' object is not callable", other.type_name())),
        }
    }

    pub(super) fn call_one(&mut self, f: &Value, x: Value) -> R<Value> {
        self.call(f, vec![x], Vec::new())
    }

    pub(super) fn builtin(
        &mut self,
        name: &str,
        args: Vec<Value>,
        kwargs: Vec<(String, Value)>,
    ) -> R<Value> {
        let n = args.len();
        let arity = |lo: usize, hi: usize| -> R<()> {
            if n < lo || n > hi {
                return err(format!("{name}() takes {lo}..{hi} arguments ({n} given)"));
            }
            Ok(())
        };
        let x = |k: usize| -> R<f64> { num(&args[k], name) };
        if static_name(&MATH_FUNCS, name).is_some()
            && !matches!(
                name,
                "isclose"
                    | "fsum"
                    | "gcd"
                    | "factorial"
                    | "floor"
                    | "ceil"
                    | "trunc"
                    | "log"
                    | "isnan"
                    | "isinf"
                    | "isfinite"
            )
        {
            let two = matches!(name, "atan2" | "pow" | "fmod" | "hypot" | "copysign");
            if two {
                arity(2, 2)?;
            } else {
                arity(1, 1)?;
            }
            let a = x(0)?;
            let r = match name {
                "sin" => a.sin(),
                "cos" => a.cos(),
                "tan" => a.tan(),
                "asin" => a.asin(),
                "acos" => a.acos(),
                "atan" => a.atan(),
                "sinh" => a.sinh(),
                "cosh" => a.cosh(),
                "tanh" => a.tanh(),
                "asinh" => a.asinh(),
                "acosh" => a.acosh(),
                "atanh" => a.atanh(),
                "sqrt" => {
                    if a < 0.0 {
                        return err("math domain error in sqrt");
                    }
                    a.sqrt()
                }
                "cbrt" => a.cbrt(),
                "exp" => a.exp(),
                "exp2" => a.exp2(),
                "expm1" => a.exp_m1(),
                "log10" => a.log10(),
                "log2" => a.log2(),
                "log1p" => a.ln_1p(),
                "fabs" => a.abs(),
                "degrees" => a.to_degrees(),
                "radians" => a.to_radians(),
                "atan2" => a.atan2(x(1)?),
                "pow" => a.powf(x(1)?),
                "fmod" => a % x(1)?,
                "hypot" => a.hypot(x(1)?),
                "copysign" => a.copysign(x(1)?),
                _ => return err(format!("unknown function {name}")),
            };
            if r.is_nan() && !a.is_nan() {
                return err(format!("math domain error in {name}"));
            }
            return Ok(Value::Float(r));
        }
        match name {
            "log" => {
                arity(1, 2)?;
                let a = x(0)?;
                if a <= 0.0 {
                    return err("math domain error in log");
                }
                let r = if n == 2 { a.ln() / x(1)?.ln() } else { a.ln() };
                float_ok(r, "log")
            }
            "floor" | "ceil" | "trunc" => {
                arity(1, 1)?;
                if let Value::Int(i) = args[0] {
                    return Ok(Value::Int(i));
                }
                let a = x(0)?;
                let r = match name {
                    "floor" => a.floor(),
                    "ceil" => a.ceil(),
                    _ => a.trunc(),
                };
                if !r.is_finite() || r.abs() > 9.2e18 {
                    return err(format!("cannot convert {} to an integer", py_float_repr(a)));
                }
                Ok(Value::Int(r as i64))
            }
            "isnan" | "isinf" | "isfinite" => {
                arity(1, 1)?;
                let a = x(0)?;
                Ok(Value::Bool(match name {
                    "isnan" => a.is_nan(),
                    "isinf" => a.is_infinite(),
                    _ => a.is_finite(),
                }))
            }
            "isclose" => {
                arity(2, 2)?;
                let (a, b) = (x(0)?, x(1)?);
                let mut rel = 1e-9;
                let mut abs = 0.0;
                for (k, v) in &kwargs {
                    match k.as_str() {
                        "rel_tol" => rel = num(v, name)?,
                        "abs_tol" => abs = num(v, name)?,
                        _ => return err(format!("isclose() got an unexpected keyword '{k}'")),
                    }
                }
                Ok(Value::Bool(
                    a == b || (a - b).abs() <= f64::max(rel * f64::max(a.abs(), b.abs()), abs),
                ))
            }
            "fsum" | "sum" => {
                arity(1, 2)?;
                let items = self.items(&args[0])?;
                let mut acc = if n == 2 {
                    args[1].clone()
                } else {
                    Value::Int(0)
                };
                if name == "fsum" {
                    acc = Value::Float(0.0);
                }
                for v in items.iter() {
                    acc = self.binop(BinOp::Add, &acc, v)?;
                }
                Ok(acc)
            }
            "gcd" => {
                arity(2, 2)?;
                let (mut a, mut b) = match (args[0].as_i64(), args[1].as_i64()) {
                    (Some(a), Some(b)) => (a.unsigned_abs(), b.unsigned_abs()),
                    _ => return err("gcd() takes integers"),
                };
                while b != 0 {
                    (a, b) = (b, a % b);
                }
                Ok(Value::Int(a as i64))
            }
            "factorial" => {
                arity(1, 1)?;
                let k = args[0].as_i64().filter(|k| *k >= 0).ok_or_else(|| {
                    EvalError::Other("factorial() takes a non-negative integer".into())
                })?;
                let mut r: i64 = 1;
                for i in 2..=k {
                    r = r.checked_mul(i).ok_or_else(|| {
                        EvalError::Other(
                            "integer overflow (expressions use 64-bit integers)".into(),
                        )
                    })?;
                }
                Ok(Value::Int(r))
            }
            "len" => {
                arity(1, 1)?;
                Ok(Value::Int(match &args[0] {
                    Value::Str(s) => s.chars().count(),
                    Value::List(l) | Value::Tuple(l) => l.len(),
                    Value::Dict(d) => d.len(),
                    other => {
                        return err(format!(
                            "object of type '{}' has no len()",
                            other.type_name()
                        ))
                    }
                } as i64))
            }
            "str" => {
                arity(0, 1)?;
                match args.first() {
                    None => Ok(Value::str("")),
                    Some(v) => Ok(Value::str(&self.printed(v, false)?)),
                }
            }
            "repr" => {
                arity(1, 1)?;
                Ok(Value::str(&self.printed(&args[0], true)?))
            }
            "float" => {
                arity(0, 1)?;
                Ok(Value::Float(match args.first() {
                    None => 0.0,
                    Some(Value::Str(s)) => py_parse_float(s).ok_or_else(|| {
                        EvalError::Other(format!("could not convert string to float: '{}'", cut(s)))
                    })?,
                    Some(v) => num(v, "float()")?,
                }))
            }
            "int" => {
                arity(0, 2)?;
                Ok(match args.first() {
                    None => Value::Int(0),
                    Some(Value::Str(s)) => {
                        let base = match args.get(1) {
                            Some(b) => b.as_i64().unwrap_or(10),
                            None => 10,
                        };
                        if !(2..=36).contains(&base) {
                            return err("int() base must be in 2..36");
                        }
                        let base = base as u32;
                        let t = s.trim();
                        let r = if base == 10 {
                            py_parse_int(t)
                        } else {
                            i64::from_str_radix(t, base).ok()
                        };
                        Value::Int(r.ok_or_else(|| {
                            EvalError::Other(format!(
                                "invalid literal for int() with base {base}: '{}'",
                                cut(s)
                            ))
                        })?)
                    }
                    Some(Value::Float(f)) => {
                        if !f.is_finite() || f.abs() > 9.2e18 {
                            return err(format!(
                                "cannot convert float {} to integer",
                                py_float_repr(*f)
                            ));
                        }
                        Value::Int(f.trunc() as i64)
                    }
                    Some(v) => Value::Int(v.as_i64().ok_or_else(|| {
                        EvalError::Other(format!(
                            "int() argument must be a string or a number, not '{}'",
                            v.type_name()
                        ))
                    })?),
                })
            }
            "bool" => {
                arity(0, 1)?;
                Ok(Value::Bool(args.first().is_some_and(Value::truthy)))
            }
            "abs" => {
                arity(1, 1)?;
                match &args[0] {
                    Value::Int(i) => int_result(i.checked_abs()),
                    Value::Bool(b) => Ok(Value::Int(i64::from(*b))),
                    v => Ok(Value::Float(num(v, name)?.abs())),
                }
            }
            "round" => {
                arity(1, 2)?;
                let digits = match args.get(1) {
                    None | Some(Value::None) => None,
                    Some(d) => Some(d.as_i64().ok_or_else(|| {
                        EvalError::Other("round() digits must be an integer".into())
                    })?),
                };
                match (&args[0], digits) {
                    (Value::Int(i), _) => Ok(Value::Int(*i)),
                    (v, None) => {
                        let r = python_round(num(v, name)?);
                        if !r.is_finite() || r.abs() > 9.2e18 {
                            return err("cannot convert a non-finite float to an integer");
                        }
                        Ok(Value::Int(r as i64))
                    }
                    (v, Some(d)) => {
                        let a = num(v, name)?;
                        if !a.is_finite() {
                            return Ok(Value::Float(a));
                        }
                        if d >= 0 {
                            let s = format!("{:.*}", d.min(300) as usize, a);
                            Ok(Value::Float(s.parse().unwrap_or(a)))
                        } else if d < -308 {
                            // Python: every finite float rounds to a signed zero at more than
                            // 308 digits left of the point (10**309 is past the float range).
                            Ok(Value::Float(0.0f64.copysign(a)))
                        } else {
                            let p = 10f64.powi((-d).min(308) as i32);
                            Ok(Value::Float(python_round(a / p) * p))
                        }
                    }
                }
            }
            "min" | "max" => {
                if n == 0 {
                    return err(format!("{name}() expects at least one argument"));
                }
                let items = if n == 1 {
                    self.items(&args[0])?
                } else {
                    Rc::new(args)
                };
                for v in items.iter() {
                    self.charge_deep(v)?;
                }
                let mut best: Option<Value> = None;
                for v in items.iter() {
                    best = Some(match best {
                        None => v.clone(),
                        Some(b) => {
                            let o = compare(v, &b)?;
                            if (name == "min" && o.is_lt()) || (name == "max" && o.is_gt()) {
                                v.clone()
                            } else {
                                b
                            }
                        }
                    });
                }
                best.ok_or_else(|| EvalError::Other(format!("{name}() arg is an empty sequence")))
            }
            "all" | "any" => {
                arity(1, 1)?;
                let items = self.items(&args[0])?;
                Ok(Value::Bool(if name == "all" {
                    items.iter().all(Value::truthy)
                } else {
                    items.iter().any(Value::truthy)
                }))
            }
            "list" | "tuple" | "set" | "frozenset" | "sorted" | "reversed" => {
                arity(0, 1)?;
                let mut items: Vec<Value> = match args.first() {
                    None => Vec::new(),
                    Some(v) => self.items(v)?.as_ref().clone(),
                };
                self.charge_items(items.len())?;
                if matches!(name, "set" | "frozenset") {
                    // Linear, by a hash of each item (it compared each with all kept before:
                    // `set(range(200000))` took 40 s); unhashable items are refused as in
                    // Python.
                    let mut seen = std::collections::HashSet::with_capacity(items.len());
                    let mut uniq: Vec<Value> = Vec::new();
                    for v in items {
                        self.charge_deep(&v)?;
                        if seen.insert(hash_key(&v)?) {
                            uniq.push(v);
                        }
                    }
                    items = uniq;
                }
                if name == "sorted" {
                    // About n log n comparisons, each walking its two values.
                    let n = items.len();
                    let log = (usize::BITS - n.leading_zeros()) as usize;
                    for v in &items {
                        self.charge_deep(v)?;
                    }
                    self.host.tick(n.saturating_mul(log))?;
                    let mut fail = None;
                    items.sort_by(|a, b| {
                        compare(a, b).unwrap_or_else(|e| {
                            fail = Some(e);
                            std::cmp::Ordering::Equal
                        })
                    });
                    if let Some(e) = fail {
                        return Err(e);
                    }
                    if kwargs.iter().any(|(k, v)| k == "reverse" && v.truthy()) {
                        items.reverse();
                    }
                }
                if name == "reversed" {
                    items.reverse();
                }
                Ok(if name == "tuple" {
                    Value::Tuple(Rc::new(items))
                } else {
                    Value::List(Rc::new(items))
                })
            }
            "dict" | "dotify" => {
                let mut out = DictBuilder::default();
                if let Some(v) = args.first() {
                    match v {
                        Value::Dict(d) => {
                            for (k, x) in d.iter() {
                                out.insert(k.clone(), x.clone())?;
                            }
                        }
                        other => {
                            for pair in self.items(other)?.iter() {
                                let p = self.items(pair)?;
                                if p.len() != 2 {
                                    return err("dict() needs (key, value) pairs");
                                }
                                self.charge_deep(&p[0])?;
                                out.insert(p[0].clone(), p[1].clone())?;
                            }
                        }
                    }
                }
                for (k, v) in kwargs {
                    out.insert(Value::str(&k), v)?;
                }
                Ok(Value::Dict(Rc::new(out.finish())))
            }
            "range" => {
                arity(1, 3)?;
                let mut ints = Vec::with_capacity(n);
                for a in &args {
                    ints.push(
                        a.as_i64()
                            .ok_or_else(|| EvalError::Other("range() takes integers".into()))?,
                    );
                }
                let (start, stop, step) = match ints.as_slice() {
                    [stop] => (0, *stop, 1),
                    [a, b] => (*a, *b, 1),
                    [a, b, c] => (*a, *b, *c),
                    _ => unreachable!("arity checked"),
                };
                if step == 0 {
                    return err("range() step must not be zero");
                }
                let count = if (step > 0 && stop > start) || (step < 0 && stop < start) {
                    ((stop as i128 - start as i128).abs() + step.unsigned_abs() as i128 - 1)
                        / step.unsigned_abs() as i128
                } else {
                    0
                };
                self.check_len(usize::try_from(count).unwrap_or(usize::MAX))?;
                self.host.tick(count as usize)?;
                Ok(Value::List(Rc::new(
                    (0..count as i64)
                        .map(|k| Value::Int(start + k * step))
                        .collect(),
                )))
            }
            "enumerate" => {
                arity(1, 2)?;
                let start = args.get(1).and_then(Value::as_i64).unwrap_or(0);
                let items = self.items(&args[0])?;
                self.charge_items(items.len().saturating_mul(2))?;
                Ok(Value::List(Rc::new(
                    items
                        .iter()
                        .enumerate()
                        .map(|(k, v)| {
                            Value::Tuple(Rc::new(vec![Value::Int(start + k as i64), v.clone()]))
                        })
                        .collect(),
                )))
            }
            "zip" => {
                let lists: Vec<Rc<Vec<Value>>> = args.iter().map(list_of).collect::<R<_>>()?;
                let len = lists.iter().map(|l| l.len()).min().unwrap_or(0);
                self.charge_items(len.saturating_mul(lists.len() + 1))?;
                Ok(Value::List(Rc::new(
                    (0..len)
                        .map(|k| {
                            Value::Tuple(Rc::new(lists.iter().map(|l| l[k].clone()).collect()))
                        })
                        .collect(),
                )))
            }
            "map" | "filter" => {
                arity(2, 2)?;
                let items = self.items(&args[1])?;
                let mut out = Vec::with_capacity(items.len());
                for v in items.iter() {
                    let r = if name == "filter" && matches!(args[0], Value::None) {
                        v.clone()
                    } else {
                        self.call_one(&args[0], v.clone())?
                    };
                    if name == "map" {
                        out.push(r);
                    } else if r.truthy() {
                        out.push(v.clone());
                    }
                }
                Ok(Value::List(Rc::new(out)))
            }
            "divmod" => {
                arity(2, 2)?;
                let q = self.binop(BinOp::FloorDiv, &args[0], &args[1])?;
                let r = self.binop(BinOp::Mod, &args[0], &args[1])?;
                Ok(Value::Tuple(Rc::new(vec![q, r])))
            }
            "ord" => match args.as_slice() {
                [Value::Str(s)] if s.chars().count() == 1 => {
                    Ok(Value::Int(s.chars().next().map_or(0, |c| c as i64)))
                }
                _ => err("ord() expects a character"),
            },
            "chr" => match args
                .first()
                .and_then(Value::as_i64)
                .and_then(|i| u32::try_from(i).ok())
                .and_then(char::from_u32)
            {
                Some(c) => Ok(Value::str(c.encode_utf8(&mut [0; 4]))),
                None => err("chr() arg not in range"),
            },
            "type" => {
                arity(1, 1)?;
                Ok(Value::str(args[0].type_name()))
            }
            "isinstance" => err("isinstance() is not supported"),
            "load_yaml" => {
                arity(1, 1)?;
                let f = self.printed(&args[0], false)?;
                self.host.load_yaml(&f)
            }
            "abs_filename" => {
                arity(1, 1)?;
                let f = self.printed(&args[0], false)?;
                Ok(Value::str(&self.host.abs_filename(&f)))
            }
            "xacro.arg" | "eval.arg" => {
                arity(1, 1)?;
                let a = self.printed(&args[0], false)?;
                let v = self.host.arg(&a)?;
                Ok(if name == "eval.arg" {
                    auto_convert(&v)
                } else {
                    Value::str(&v)
                })
            }
            "eval.dirname" => Ok(Value::str(&self.host.dirname())),
            "eval.find" => {
                arity(1, 1)?;
                let p = self.printed(&args[0], false)?;
                Ok(Value::str(&self.host.find(&p)?))
            }
            "eval.env" | "eval.optenv" => {
                arity(1, 2)?;
                let var = self.printed(&args[0], false)?;
                match std::env::var(&var) {
                    Ok(v) => Ok(Value::str(&v)),
                    Err(_) if name == "eval.optenv" => Ok(args
                        .get(1)
                        .map_or_else(|| Value::str(""), |d| Value::str(&short_str(d)))),
                    Err(_) => err(format!("environment variable {var} is not set")),
                }
            }
            "message" | "warning" | "error" | "print_location" => {
                // A message quotes its values in short (a warning is one line).
                let text: Vec<String> = args.iter().map(short_str).collect();
                self.host.message(name, text.join(" "));
                Ok(Value::str(""))
            }
            "fatal" => {
                let text: Vec<String> = args.iter().map(short_str).collect();
                err(format!("xacro.fatal: {}", text.join(" ")))
            }
            "tokenize" => {
                arity(1, 3)?;
                let s = self.printed(&args[0], false)?;
                let sep = match args.get(1) {
                    None => ",; ".to_string(),
                    Some(v) => self.printed(v, false)?,
                };
                self.charge_items(s.len() / 2 + 1)?;
                let skip = args.get(2).is_none_or(Value::truthy);
                Ok(Value::List(Rc::new(
                    s.split(|c| sep.contains(c))
                        .filter(|t| !skip || !t.is_empty())
                        .map(Value::str)
                        .collect(),
                )))
            }
            _ => err(format!("'{name}' is not callable")),
        }
    }
}
