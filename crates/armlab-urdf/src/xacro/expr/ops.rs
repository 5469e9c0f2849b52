//! Binary operators, comparisons, membership, identity and slices, with Python's semantics.

use super::*;

impl<'h, H: Host> Eval<'h, H> {
    pub(super) fn binop(&mut self, op: BinOp, x: &Value, y: &Value) -> R<Value> {
        use BinOp::*;
        match (op, x, y) {
            (Add, Value::Str(a), Value::Str(b)) => {
                self.charge_bytes(a.len() + b.len())?;
                return Ok(Value::str(&format!("{a}{b}")));
            }
            (Add, Value::List(a), Value::List(b)) | (Add, Value::Tuple(a), Value::Tuple(b)) => {
                self.check_len(a.len() + b.len())?;
                self.host.tick(a.len() + b.len())?;
                let v: Vec<Value> = a.iter().chain(b.iter()).cloned().collect();
                return Ok(if matches!(x, Value::List(_)) {
                    Value::List(Rc::new(v))
                } else {
                    Value::Tuple(Rc::new(v))
                });
            }
            (Mul, Value::Str(s), n) | (Mul, n, Value::Str(s)) if n.as_i64().is_some() => {
                let k = n.as_i64().unwrap_or(0).max(0) as usize;
                self.charge_bytes(s.len().saturating_mul(k))?;
                return Ok(Value::str(&s.repeat(k)));
            }
            (Mul, Value::List(l), n) | (Mul, n, Value::List(l)) if n.as_i64().is_some() => {
                let k = n.as_i64().unwrap_or(0).max(0) as usize;
                self.charge_items(l.len().saturating_mul(k))?;
                let mut v = Vec::with_capacity(l.len() * k);
                for _ in 0..k {
                    v.extend(l.iter().cloned());
                }
                return Ok(Value::List(Rc::new(v)));
            }
            (Mod, Value::Str(fmt), args) => {
                // `%s` and `%r` print their arguments: their printed size is checked first.
                let mut visited = 0;
                let fits = args.printed_len(true, MAX_LEN, &mut visited).is_some();
                self.host.tick(visited + fmt.len() / BYTES_PER_STEP)?;
                if !fits {
                    return err(format!(
                        "formatted string longer than the limit ({MAX_LEN})"
                    ));
                }
                let out = percent_format(fmt, args)?;
                self.charge_bytes(out.len())?;
                return Ok(Value::str(&out));
            }
            _ => {}
        }
        let bad = || {
            EvalError::Other(format!(
                "unsupported operand types for {}: '{}' and '{}'",
                match op {
                    Add => "+",
                    Sub => "-",
                    Mul => "*",
                    Div => "/",
                    FloorDiv => "//",
                    Mod => "%",
                    Pow => "**",
                    BitAnd => "&",
                    BitOr => "|",
                    BitXor => "^",
                    Shl => "<<",
                    Shr => ">>",
                },
                x.type_name(),
                y.type_name()
            ))
        };
        if let (Some(a), Some(b)) = (x.as_i64(), y.as_i64()) {
            return match op {
                Add => int_result(a.checked_add(b)),
                Sub => int_result(a.checked_sub(b)),
                Mul => int_result(a.checked_mul(b)),
                Div => {
                    if b == 0 {
                        err("division by zero")
                    } else {
                        Ok(Value::Float(a as f64 / b as f64))
                    }
                }
                FloorDiv | Mod => {
                    if b == 0 {
                        return err("integer division or modulo by zero");
                    }
                    if b == -1 {
                        // Floor division by -1 is negation (it overflows for i64::MIN); the
                        // remainder is 0.
                        return if op == FloorDiv {
                            int_result(a.checked_neg())
                        } else {
                            Ok(Value::Int(0))
                        };
                    }
                    let q = a.checked_div_euclid(b).ok_or_else(bad)?;
                    let r = a.rem_euclid(b);
                    // Python floors toward negative infinity; rem has the divisor's sign.
                    let (q, r) = if b < 0 && r != 0 {
                        (q - 1, r + b)
                    } else {
                        (q, r)
                    };
                    Ok(Value::Int(if op == FloorDiv { q } else { r }))
                }
                Pow => {
                    if b < 0 {
                        if a == 0 {
                            return err("0.0 cannot be raised to a negative power");
                        }
                        Ok(Value::Float((a as f64).powf(b as f64)))
                    } else {
                        int_result(u32::try_from(b).ok().and_then(|e| a.checked_pow(e)))
                    }
                }
                BitAnd => Ok(Value::Int(a & b)),
                BitOr => {
                    if let (Value::Bool(p), Value::Bool(q)) = (x, y) {
                        return Ok(Value::Bool(*p || *q));
                    }
                    Ok(Value::Int(a | b))
                }
                BitXor => Ok(Value::Int(a ^ b)),
                Shl => int_result(
                    u32::try_from(b)
                        .ok()
                        .filter(|s| *s < 63)
                        .and_then(|s| a.checked_mul(1i64 << s)),
                ),
                Shr => Ok(Value::Int(if b >= 64 {
                    if a < 0 {
                        -1
                    } else {
                        0
                    }
                } else {
                    a >> b.max(0)
                })),
            };
        }
        let (a, b) = match (x.as_f64(), y.as_f64()) {
            (Some(a), Some(b)) => (a, b),
            _ => return Err(bad()),
        };
        match op {
            Add => Ok(Value::Float(a + b)),
            Sub => Ok(Value::Float(a - b)),
            Mul => Ok(Value::Float(a * b)),
            Div => {
                if b == 0.0 {
                    err("float division by zero")
                } else {
                    Ok(Value::Float(a / b))
                }
            }
            FloorDiv => {
                if b == 0.0 {
                    err("float floor division by zero")
                } else {
                    Ok(Value::Float((a / b).floor()))
                }
            }
            Mod => {
                if b == 0.0 {
                    err("float modulo by zero")
                } else {
                    let r = a % b;
                    Ok(Value::Float(if r != 0.0 && (r < 0.0) != (b < 0.0) {
                        r + b
                    } else {
                        r
                    }))
                }
            }
            Pow => {
                if a == 0.0 && b < 0.0 {
                    return err("0.0 cannot be raised to a negative power");
                }
                if a < 0.0 && b.fract() != 0.0 {
                    return err("a negative number raised to a fractional power is complex");
                }
                let r = a.powf(b);
                if r.is_infinite() && a.is_finite() && b.is_finite() {
                    return err("numerical result out of range in **");
                }
                Ok(Value::Float(r))
            }
            _ => Err(bad()),
        }
    }
}

pub(super) fn is_same(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::None, Value::None) => true,
        (Value::Bool(x), Value::Bool(y)) => x == y,
        (Value::List(x), Value::List(y)) | (Value::Tuple(x), Value::Tuple(y)) => Rc::ptr_eq(x, y),
        (Value::Dict(x), Value::Dict(y)) => Rc::ptr_eq(x, y),
        (Value::Int(x), Value::Int(y)) => x == y,
        (Value::Str(x), Value::Str(y)) => x == y,
        _ => false,
    }
}

pub(super) fn slice(o: &Value, p: [Option<i64>; 3]) -> R<Value> {
    let step = p[2].unwrap_or(1);
    if step == 0 {
        return err("slice step cannot be zero");
    }
    let pick = |len: usize| -> Vec<usize> {
        let len = len as i64;
        let norm = |v: i64, lo: i64, hi: i64| {
            let v = if v < 0 { v + len } else { v };
            v.clamp(lo, hi)
        };
        let mut out = Vec::new();
        if step > 0 {
            let start = p[0].map_or(0, |v| norm(v, 0, len));
            let stop = p[1].map_or(len, |v| norm(v, 0, len));
            let mut i = start;
            while i < stop {
                out.push(i as usize);
                i += step;
            }
        } else {
            let start = p[0].map_or(len - 1, |v| norm(v, -1, len - 1));
            let stop = p[1].map_or(-1, |v| norm(v, -1, len - 1));
            let mut i = start;
            while i > stop {
                out.push(i as usize);
                i += step;
            }
        }
        out
    };
    Ok(match o {
        Value::Str(s) => {
            let chars: Vec<char> = s.chars().collect();
            Value::str(
                &pick(chars.len())
                    .into_iter()
                    .map(|i| chars[i])
                    .collect::<String>(),
            )
        }
        Value::List(l) => Value::List(Rc::new(
            pick(l.len()).into_iter().map(|i| l[i].clone()).collect(),
        )),
        Value::Tuple(l) => Value::Tuple(Rc::new(
            pick(l.len()).into_iter().map(|i| l[i].clone()).collect(),
        )),
        other => {
            return err(format!(
                "'{}' object is not subscriptable",
                other.type_name()
            ))
        }
    })
}
