//! Methods of values: `str`, `list` and `dict` methods as Python has them.

use super::*;

impl<'h, H: Host> Eval<'h, H> {
    pub(super) fn method(
        &mut self,
        recv: &Value,
        name: &str,
        args: Vec<Value>,
        kwargs: Vec<(String, Value)>,
    ) -> R<Value> {
        let sarg = |k: usize| -> R<String> {
            match args.get(k) {
                Some(Value::Str(s)) => Ok(s.to_string()),
                Some(v) => err(format!(
                    "{name}() expects a string, not '{}'",
                    v.type_name()
                )),
                None => err(format!("{name}() is missing an argument")),
            }
        };
        match recv {
            Value::Str(s) => {
                let s: &str = s;
                let strs =
                    |v: Vec<&str>| Value::List(Rc::new(v.into_iter().map(Value::str).collect()));
                Ok(match name {
                    // Case changes build at most 3 bytes per byte read (the read is charged).
                    "upper" | "lower" => {
                        self.charge_bytes(s.len())?;
                        let out = if name == "upper" {
                            s.to_uppercase()
                        } else {
                            s.to_lowercase()
                        };
                        self.charge_bytes(out.len())?;
                        Value::str(&out)
                    }
                    "strip" | "lstrip" | "rstrip" => {
                        let set = match args.first() {
                            Some(Value::Str(c)) => Some(c.to_string()),
                            _ => None,
                        };
                        let pred = |c: char| match &set {
                            Some(cs) => cs.contains(c),
                            None => c.is_whitespace(),
                        };
                        Value::str(match name {
                            "strip" => s.trim_matches(pred),
                            "lstrip" => s.trim_start_matches(pred),
                            _ => s.trim_end_matches(pred),
                        })
                    }
                    "split" | "rsplit" => {
                        // The pieces are charged before they are built.
                        let most = match args.first() {
                            Some(Value::Str(sep)) if !sep.is_empty() => {
                                s.matches(&**sep).count() + 1
                            }
                            _ => s.len() / 2 + 1,
                        };
                        self.charge_items(most)?;
                        let maxsplit = args.get(1).and_then(Value::as_i64).or_else(|| {
                            kwargs
                                .iter()
                                .find(|(k, _)| k == "maxsplit")
                                .and_then(|(_, v)| v.as_i64())
                        });
                        match args.first() {
                            None | Some(Value::None) => {
                                let parts: Vec<&str> = s.split_whitespace().collect();
                                match maxsplit {
                                    Some(m)
                                        if m >= 0
                                            && (m as usize) < parts.len()
                                            && name == "split" =>
                                    {
                                        let mut out: Vec<&str> = parts[..m as usize].to_vec();
                                        let mut rest = s.trim_start();
                                        for p in &out {
                                            rest = rest[p.len()..].trim_start();
                                        }
                                        out.push(rest);
                                        strs(out)
                                    }
                                    _ => strs(parts),
                                }
                            }
                            Some(Value::Str(sep)) => {
                                if sep.is_empty() {
                                    return err("empty separator");
                                }
                                match maxsplit {
                                    Some(m) if m >= 0 => {
                                        if name == "split" {
                                            strs(s.splitn(m as usize + 1, &**sep).collect())
                                        } else {
                                            let mut v: Vec<&str> =
                                                s.rsplitn(m as usize + 1, &**sep).collect();
                                            v.reverse();
                                            strs(v)
                                        }
                                    }
                                    _ => strs(s.split(&**sep).collect()),
                                }
                            }
                            Some(v) => {
                                return err(format!(
                                    "split() separator must be a string, not '{}'",
                                    v.type_name()
                                ))
                            }
                        }
                    }
                    "join" => {
                        let items = list_of(
                            args.first()
                                .ok_or_else(|| EvalError::Other("join() needs a list".into()))?,
                        )?;
                        // The joined length, counted before anything is built
                        // (`('x' * 1000000).join(['a'] * 1000000)` asks for 1 TB).
                        let mut total = s.len().saturating_mul(items.len().saturating_sub(1));
                        for v in items.iter() {
                            match v {
                                Value::Str(t) => total = total.saturating_add(t.len()),
                                other => {
                                    return err(format!(
                                        "join() expects strings, found '{}'",
                                        other.type_name()
                                    ))
                                }
                            }
                        }
                        self.charge_bytes(total)?;
                        let mut out = String::with_capacity(total);
                        for (i, v) in items.iter().enumerate() {
                            if i > 0 {
                                out.push_str(s);
                            }
                            if let Value::Str(t) = v {
                                out.push_str(t);
                            }
                        }
                        Value::str(&out)
                    }
                    "replace" => {
                        let (a, b) = (sarg(0)?, sarg(1)?);
                        let most = match args.get(2).and_then(Value::as_i64) {
                            Some(k) if k >= 0 => k as usize,
                            _ => usize::MAX,
                        };
                        // The result's length, counted before it is built
                        // (`('a' * 1000000).replace('a', 'b' * 1000000)` is 1 TB).
                        let found = if a.is_empty() {
                            s.chars().count() + 1
                        } else {
                            s.matches(a.as_str()).count()
                        }
                        .min(most);
                        let total = (s.len() - found.saturating_mul(a.len()).min(s.len()))
                            .saturating_add(found.saturating_mul(b.len()));
                        self.charge_bytes(total)?;
                        let out = if most == usize::MAX {
                            s.replace(&a, &b)
                        } else {
                            s.replacen(&a, &b, most)
                        };
                        Value::str(&out)
                    }
                    "startswith" | "endswith" => {
                        let pats: Vec<String> = match args.first() {
                            Some(Value::Tuple(t)) => t.iter().map(Value::to_py_str).collect(),
                            _ => vec![sarg(0)?],
                        };
                        Value::Bool(pats.iter().any(|p| {
                            if name == "startswith" {
                                s.starts_with(p.as_str())
                            } else {
                                s.ends_with(p.as_str())
                            }
                        }))
                    }
                    "find" | "rfind" | "index" => {
                        let p = sarg(0)?;
                        let r = if name == "rfind" {
                            s.rfind(&p)
                        } else {
                            s.find(&p)
                        };
                        match r {
                            Some(b) => Value::Int(s[..b].chars().count() as i64),
                            None if name == "index" => return err("substring not found"),
                            None => Value::Int(-1),
                        }
                    }
                    "count" => {
                        let p = sarg(0)?;
                        if p.is_empty() {
                            Value::Int(s.chars().count() as i64 + 1)
                        } else {
                            Value::Int(s.matches(&p).count() as i64)
                        }
                    }
                    "capitalize" => {
                        self.charge_bytes(s.len().saturating_mul(3))?;
                        let mut c = s.chars();
                        Value::str(&match c.next() {
                            Some(f) => {
                                f.to_uppercase().collect::<String>() + &c.as_str().to_lowercase()
                            }
                            None => String::new(),
                        })
                    }
                    "title" => {
                        self.charge_bytes(s.len().saturating_mul(3))?;
                        let mut out = String::with_capacity(s.len());
                        let mut prev_alpha = false;
                        for c in s.chars() {
                            if prev_alpha {
                                out.extend(c.to_lowercase());
                            } else {
                                out.extend(c.to_uppercase());
                            }
                            prev_alpha = c.is_alphabetic();
                        }
                        Value::str(&out)
                    }
                    "isdigit" => {
                        Value::Bool(!s.is_empty() && s.chars().all(|c| c.is_ascii_digit()))
                    }
                    "isalpha" => Value::Bool(!s.is_empty() && s.chars().all(char::is_alphabetic)),
                    "isalnum" => Value::Bool(!s.is_empty() && s.chars().all(char::is_alphanumeric)),
                    "isspace" => Value::Bool(!s.is_empty() && s.chars().all(char::is_whitespace)),
                    "zfill" => {
                        let w = args.first().and_then(Value::as_i64).unwrap_or(0).max(0) as usize;
                        self.charge_bytes(w.saturating_add(s.len()))?;
                        let len = s.chars().count();
                        if len >= w {
                            Value::str(s)
                        } else {
                            let (sign, rest) = match s.chars().next() {
                                Some(c @ ('+' | '-')) => (c.to_string(), &s[1..]),
                                _ => (String::new(), s),
                            };
                            Value::str(&format!("{sign}{}{rest}", "0".repeat(w - len)))
                        }
                    }
                    "center" | "ljust" | "rjust" => {
                        let w = args.first().and_then(Value::as_i64).unwrap_or(0).max(0) as usize;
                        self.charge_bytes(w.saturating_mul(4).saturating_add(s.len()))?;
                        let fill = match args.get(1) {
                            Some(Value::Str(f)) if f.chars().count() == 1 => {
                                f.chars().next().unwrap_or(' ')
                            }
                            _ => ' ',
                        };
                        let spec = Spec {
                            fill: Some(fill),
                            align: Some(match name {
                                "center" => '^',
                                "ljust" => '<',
                                _ => '>',
                            }),
                            width: w,
                            ..Spec::default()
                        };
                        Value::str(&format_value(&Value::str(s), &spec).map_err(EvalError::Other)?)
                    }
                    "format" => {
                        // The fields print their values: their printed size is checked first.
                        let mut visited = 0;
                        let fits = args
                            .iter()
                            .chain(kwargs.iter().map(|(_, v)| v))
                            .try_fold(0usize, |n, v| {
                                let left = MAX_LEN.checked_sub(n)?;
                                Some(n + v.printed_len(true, left, &mut visited)?)
                            })
                            .is_some();
                        self.host.tick(visited)?;
                        if !fits {
                            return err(format!(
                                "formatted string longer than the limit ({MAX_LEN})"
                            ));
                        }
                        let out = str_format(s, &args, &kwargs)?;
                        self.charge_bytes(out.len())?;
                        Value::str(&out)
                    }
                    _ => return err(format!("'str' object has no attribute '{name}'")),
                })
            }
            Value::List(l) | Value::Tuple(l) => match name {
                "index" | "count" if args.is_empty() => err(format!("{name}() needs an argument")),
                "index" => {
                    self.charge_deep(recv)?;
                    let x = args
                        .first()
                        .ok_or_else(|| EvalError::Other("index() needs an argument".into()))?;
                    l.iter()
                        .position(|v| v.py_eq(x))
                        .map(|k| Value::Int(k as i64))
                        .ok_or_else(|| {
                            EvalError::Other(format!("{} is not in list", short_repr(x)))
                        })
                }
                "count" => {
                    self.charge_deep(recv)?;
                    let x = args
                        .first()
                        .ok_or_else(|| EvalError::Other("count() needs an argument".into()))?;
                    Ok(Value::Int(l.iter().filter(|v| v.py_eq(x)).count() as i64))
                }
                _ => err(format!(
                    "'{}' object has no attribute '{name}'",
                    recv.type_name()
                )),
            },
            Value::Dict(d) => match name {
                "keys" => Ok(Value::List(Rc::new(
                    d.iter().map(|(k, _)| k.clone()).collect(),
                ))),
                "values" => Ok(Value::List(Rc::new(
                    d.iter().map(|(_, v)| v.clone()).collect(),
                ))),
                "items" => Ok(Value::List(Rc::new(
                    d.iter()
                        .map(|(k, v)| Value::Tuple(Rc::new(vec![k.clone(), v.clone()])))
                        .collect(),
                ))),
                "get" => {
                    let k = args
                        .first()
                        .ok_or_else(|| EvalError::Other("get() needs a key".into()))?;
                    self.charge_deep(k)?;
                    Ok(d.iter()
                        .find(|(k2, _)| k2.py_eq(k))
                        .map(|(_, v)| v.clone())
                        .unwrap_or_else(|| args.get(1).cloned().unwrap_or(Value::None)))
                }
                _ => err(format!("'dict' object has no attribute '{name}'")),
            },
            Value::Float(f) if name == "is_integer" => Ok(Value::Bool(f.fract() == 0.0)),
            other => err(format!(
                "'{}' object has no attribute '{name}'",
                other.type_name()
            )),
        }
    }
}
