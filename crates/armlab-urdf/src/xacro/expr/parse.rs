//! The syntax tree and its recursive-descent parser (nesting depth at most [`MAX_DEPTH`]).

use super::*;

pub(super) struct Parser {
    toks: Vec<(Tok, usize)>,
    i: usize,
    depth: usize,
}

/// Parses a whole expression.
pub(crate) fn parse(src: &str) -> R<Expr> {
    let mut p = Parser {
        toks: lex(src)?,
        i: 0,
        depth: 0,
    };
    let e = p.expr_list()?;
    if p.peek() != &Tok::End {
        return err(format!(
            "unexpected {} at column {}",
            p.describe(),
            p.pos() + 1
        ));
    }
    Ok(e)
}

impl Parser {
    pub(super) fn peek(&self) -> &Tok {
        &self.toks[self.i].0
    }
    pub(super) fn pos(&self) -> usize {
        self.toks[self.i].1
    }
    pub(super) fn describe(&self) -> String {
        match self.peek() {
            Tok::End => "end of expression".into(),
            Tok::Op(o) => format!("'{o}'"),
            Tok::Name(n) => format!("'{n}'"),
            Tok::Int(i) => format!("number {i}"),
            Tok::Float(f) => format!("number {}", py_float_repr(*f)),
            Tok::Str(_) => "string".into(),
        }
    }
    pub(super) fn next(&mut self) -> Tok {
        let t = self.toks[self.i].0.clone();
        if self.i + 1 < self.toks.len() {
            self.i += 1;
        }
        t
    }
    pub(super) fn is_op(&self, op: &str) -> bool {
        matches!(self.peek(), Tok::Op(o) if *o == op)
    }
    pub(super) fn is_kw(&self, kw: &str) -> bool {
        matches!(self.peek(), Tok::Name(n) if n == kw)
    }
    pub(super) fn eat_op(&mut self, op: &str) -> bool {
        if self.is_op(op) {
            self.next();
            true
        } else {
            false
        }
    }
    pub(super) fn eat_kw(&mut self, kw: &str) -> bool {
        if self.is_kw(kw) {
            self.next();
            true
        } else {
            false
        }
    }
    pub(super) fn expect_op(&mut self, op: &str) -> R<()> {
        if self.eat_op(op) {
            Ok(())
        } else {
            err(format!(
                "expected '{op}' but found {} at column {}",
                self.describe(),
                self.pos() + 1
            ))
        }
    }
    pub(super) fn enter(&mut self) -> R<()> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return err(format!("expression nested deeper than {MAX_DEPTH}"));
        }
        Ok(())
    }

    /// `a, b, c` (a tuple when there is a comma).
    pub(super) fn expr_list(&mut self) -> R<Expr> {
        let first = self.test()?;
        if !self.is_op(",") {
            return Ok(first);
        }
        let mut items = vec![first];
        while self.eat_op(",") {
            if matches!(self.peek(), Tok::End) || self.is_op(")") {
                break;
            }
            items.push(self.test()?);
        }
        Ok(Expr::Tuple(items))
    }

    /// `lambda`, `x if c else y`, or an `or` expression.
    pub(super) fn test(&mut self) -> R<Expr> {
        self.enter()?;
        let r = self.test_inner();
        self.depth -= 1;
        r
    }

    pub(super) fn test_inner(&mut self) -> R<Expr> {
        if self.eat_kw("lambda") {
            let mut params = Vec::new();
            while !self.is_op(":") {
                match self.next() {
                    Tok::Name(n) => params.push(n),
                    _ => return err("lambda parameters must be names"),
                }
                if !self.eat_op(",") {
                    break;
                }
            }
            self.expect_op(":")?;
            let body = self.test()?;
            return Ok(Expr::Lambda(Rc::new((params, body))));
        }
        let e = self.or_test()?;
        if self.eat_kw("if") {
            let cond = self.or_test()?;
            if !self.eat_kw("else") {
                return err("expected 'else' in a conditional expression");
            }
            let other = self.test()?;
            return Ok(Expr::IfElse(Box::new(cond), Box::new(e), Box::new(other)));
        }
        Ok(e)
    }

    pub(super) fn or_test(&mut self) -> R<Expr> {
        let mark = self.depth;
        let mut e = self.and_test()?;
        while self.eat_kw("or") {
            // Each operator of a chain nests the tree one level deeper (`a or b or c` is
            // `(a or b) or c`): a chain counts against the depth as brackets do.
            self.enter()?;
            e = Expr::Or(Box::new(e), Box::new(self.and_test()?));
        }
        self.depth = mark;
        Ok(e)
    }

    pub(super) fn and_test(&mut self) -> R<Expr> {
        let mark = self.depth;
        let mut e = self.not_test()?;
        while self.eat_kw("and") {
            self.enter()?;
            e = Expr::And(Box::new(e), Box::new(self.not_test()?));
        }
        self.depth = mark;
        Ok(e)
    }

    pub(super) fn not_test(&mut self) -> R<Expr> {
        if self.eat_kw("not") {
            self.enter()?;
            let e = self.not_test();
            self.depth -= 1;
            return Ok(Expr::Not(Box::new(e?)));
        }
        self.comparison()
    }

    pub(super) fn comparison(&mut self) -> R<Expr> {
        let first = self.bitor()?;
        let mut rest = Vec::new();
        loop {
            let op = match self.peek() {
                Tok::Op("<") => CmpOp::Lt,
                Tok::Op("<=") => CmpOp::Le,
                Tok::Op(">") => CmpOp::Gt,
                Tok::Op(">=") => CmpOp::Ge,
                Tok::Op("==") => CmpOp::Eq,
                Tok::Op("!=") => CmpOp::Ne,
                Tok::Name(n) if n == "in" => CmpOp::In,
                Tok::Name(n) if n == "is" => CmpOp::Is,
                Tok::Name(n) if n == "not" => {
                    if matches!(self.toks.get(self.i + 1), Some((Tok::Name(m), _)) if m == "in") {
                        self.next();
                        CmpOp::NotIn
                    } else {
                        break;
                    }
                }
                _ => break,
            };
            self.next();
            let op = if op == CmpOp::Is && self.eat_kw("not") {
                CmpOp::IsNot
            } else {
                op
            };
            rest.push((op, self.bitor()?));
        }
        Ok(if rest.is_empty() {
            first
        } else {
            Expr::Cmp(Box::new(first), rest)
        })
    }

    pub(super) fn binary(
        &mut self,
        ops: &[(&str, BinOp)],
        next: fn(&mut Self) -> R<Expr>,
    ) -> R<Expr> {
        let mark = self.depth;
        let mut e = next(self)?;
        'outer: loop {
            for (s, op) in ops {
                if self.eat_op(s) {
                    self.enter()?;
                    e = Expr::Bin(*op, Box::new(e), Box::new(next(self)?));
                    continue 'outer;
                }
            }
            self.depth = mark;
            return Ok(e);
        }
    }

    pub(super) fn bitor(&mut self) -> R<Expr> {
        self.binary(&[("|", BinOp::BitOr)], Self::bitxor)
    }
    pub(super) fn bitxor(&mut self) -> R<Expr> {
        self.binary(&[("^", BinOp::BitXor)], Self::bitand)
    }
    pub(super) fn bitand(&mut self) -> R<Expr> {
        self.binary(&[("&", BinOp::BitAnd)], Self::shift)
    }
    pub(super) fn shift(&mut self) -> R<Expr> {
        self.binary(&[("<<", BinOp::Shl), (">>", BinOp::Shr)], Self::arith)
    }
    pub(super) fn arith(&mut self) -> R<Expr> {
        self.binary(&[("+", BinOp::Add), ("-", BinOp::Sub)], Self::term)
    }
    pub(super) fn term(&mut self) -> R<Expr> {
        self.binary(
            &[
                ("*", BinOp::Mul),
                ("//", BinOp::FloorDiv),
                ("/", BinOp::Div),
                ("%", BinOp::Mod),
            ],
            Self::factor,
        )
    }

    pub(super) fn factor(&mut self) -> R<Expr> {
        self.enter()?;
        let r = if self.eat_op("-") {
            self.factor().map(|e| match e {
                Expr::Lit(Value::Int(i)) if i != i64::MIN => Expr::Lit(Value::Int(-i)),
                Expr::Lit(Value::Float(f)) => Expr::Lit(Value::Float(-f)),
                e => Expr::Neg(Box::new(e)),
            })
        } else if self.eat_op("+") {
            self.factor().map(|e| Expr::Pos(Box::new(e)))
        } else if self.eat_op("~") {
            self.factor().map(|e| Expr::Invert(Box::new(e)))
        } else {
            self.power()
        };
        self.depth -= 1;
        r
    }

    pub(super) fn power(&mut self) -> R<Expr> {
        let base = self.postfix()?;
        if self.eat_op("**") {
            let exp = self.factor()?;
            return Ok(Expr::Bin(BinOp::Pow, Box::new(base), Box::new(exp)));
        }
        Ok(base)
    }

    pub(super) fn postfix(&mut self) -> R<Expr> {
        let mark = self.depth;
        let mut e = self.atom()?;
        loop {
            // Each `.name`, call and subscript of a chain (`x.y.y`, `f()()`, `l[0][0]`) nests
            // the tree one level deeper: it counts against the depth until the chain ends.
            if self.eat_op(".") {
                self.enter()?;
                match self.next() {
                    Tok::Name(n) => e = Expr::Attr(Box::new(e), n),
                    _ => return err("expected a name after '.'"),
                }
            } else if self.eat_op("(") {
                self.enter()?;
                let mut args = Vec::new();
                let mut kwargs = Vec::new();
                while !self.is_op(")") {
                    if let (Tok::Name(n), Some((Tok::Op("="), _))) =
                        (self.peek().clone(), self.toks.get(self.i + 1))
                    {
                        self.next();
                        self.next();
                        kwargs.push((n, self.test()?));
                    } else {
                        if self.eat_op("*") {
                            return err("argument unpacking (*args) is not supported");
                        }
                        args.push(self.test()?);
                    }
                    if !self.eat_op(",") {
                        break;
                    }
                }
                self.expect_op(")")?;
                e = Expr::Call(Box::new(e), args, kwargs);
            } else if self.eat_op("[") {
                self.enter()?;
                let mut parts: [Option<Box<Expr>>; 3] = [None, None, None];
                let mut is_slice = false;
                let mut k = 0;
                loop {
                    if self.is_op(":") {
                        self.next();
                        is_slice = true;
                        k += 1;
                        if k > 2 {
                            return err("a slice has at most 3 parts");
                        }
                        continue;
                    }
                    if self.is_op("]") {
                        break;
                    }
                    parts[k] = Some(Box::new(self.test()?));
                    if !self.is_op(":") {
                        break;
                    }
                }
                self.expect_op("]")?;
                e = if is_slice {
                    Expr::Slice(Box::new(e), parts)
                } else {
                    match parts[0].take() {
                        Some(ix) => Expr::Index(Box::new(e), ix),
                        None => return err("empty subscript"),
                    }
                };
            } else {
                self.depth = mark;
                return Ok(e);
            }
        }
    }

    pub(super) fn atom(&mut self) -> R<Expr> {
        let pos = self.pos();
        match self.next() {
            Tok::Int(i) => Ok(Expr::Lit(Value::Int(i))),
            Tok::Float(f) => Ok(Expr::Lit(Value::Float(f))),
            Tok::Str(s) => {
                let mut s = s;
                while let Tok::Str(more) = self.peek().clone() {
                    self.next();
                    s.push_str(&more);
                }
                Ok(Expr::Lit(Value::str(&s)))
            }
            Tok::Name(n) => match n.as_str() {
                "True" => Ok(Expr::Lit(Value::Bool(true))),
                "False" => Ok(Expr::Lit(Value::Bool(false))),
                "None" => Ok(Expr::Lit(Value::None)),
                "and" | "or" | "not" | "in" | "is" | "if" | "else" | "for" | "lambda"
                | "import" | "def" | "class" | "return" | "yield" | "while" | "with" | "del"
                | "global" | "await" | "async" | "from" | "pass" | "raise" | "try" | "except"
                | "finally" | "assert" | "break" | "continue" | "elif" | "nonlocal" => {
                    err(format!("unexpected keyword '{n}' at column {}", pos + 1))
                }
                _ => Ok(Expr::Name(n)),
            },
            Tok::Op("(") => {
                self.enter()?;
                if self.eat_op(")") {
                    self.depth -= 1;
                    return Ok(Expr::Tuple(Vec::new()));
                }
                let first = self.test()?;
                let e = if self.is_op(",") {
                    let mut items = vec![first];
                    while self.eat_op(",") {
                        if self.is_op(")") {
                            break;
                        }
                        items.push(self.test()?);
                    }
                    Expr::Tuple(items)
                } else {
                    first
                };
                self.expect_op(")")?;
                self.depth -= 1;
                Ok(e)
            }
            Tok::Op("[") => {
                self.enter()?;
                let mut items = Vec::new();
                if !self.is_op("]") {
                    let first = self.test()?;
                    if self.eat_kw("for") {
                        let var = match self.next() {
                            Tok::Name(n) => n,
                            _ => return err("expected a name after 'for'"),
                        };
                        if !self.eat_kw("in") {
                            return err("expected 'in' in a list comprehension");
                        }
                        let it = self.or_test()?;
                        let cond = if self.eat_kw("if") {
                            Some(Box::new(self.or_test()?))
                        } else {
                            None
                        };
                        self.expect_op("]")?;
                        self.depth -= 1;
                        return Ok(Expr::Comp(Box::new(first), var, Box::new(it), cond));
                    }
                    items.push(first);
                    while self.eat_op(",") {
                        if self.is_op("]") {
                            break;
                        }
                        items.push(self.test()?);
                    }
                }
                self.expect_op("]")?;
                self.depth -= 1;
                Ok(Expr::List(items))
            }
            Tok::Op("{") => {
                self.enter()?;
                let mut items = Vec::new();
                while !self.is_op("}") {
                    let k = self.test()?;
                    self.expect_op(":")?;
                    let v = self.test()?;
                    items.push((k, v));
                    if !self.eat_op(",") {
                        break;
                    }
                }
                self.expect_op("}")?;
                self.depth -= 1;
                Ok(Expr::Dict(items))
            }
            Tok::End => err("unexpected end of expression"),
            Tok::Op(o) => err(format!("unexpected '{o}' at column {}", pos + 1)),
        }
    }
}
