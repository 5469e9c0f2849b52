//! Properties (`xacro:property`, lazy and eager) and macros (definition, lookup, call with
//! parameters and blocks).

use super::*;

impl Expander<'_> {
    pub(super) fn property(&mut self, e: &Rc<Elem>, scope: &Rc<Scope>) -> XResult<()> {
        let a = self.req(e, "name")?;
        let name = self
            .text(&a.value, scope, Self::attr_src(e, a), &e.name)?
            .to_py_str();
        if !is_identifier(&name) || name.starts_with("__") {
            return Err(self.error(
                Self::attr_src(e, a),
                &e.name,
                K::Invalid(format!("property names must be Python identifiers (not keywords, not starting with __): \"{name}\"")),
            ));
        }
        let value = e.attr("value");
        let default = e.attr("default");
        let remove = match self.str_attr(e, "remove", scope)? {
            Some(r) => boolean(&Value::str(&r)).ok_or_else(|| {
                self.at(
                    e,
                    K::NotBoolean {
                        text: r.clone(),
                        value: r.clone(),
                    },
                )
            })?,
            None => false,
        };
        if usize::from(value.is_some()) + usize::from(default.is_some()) + usize::from(remove) > 1 {
            return Err(self.at(
                e,
                K::Invalid(format!(
                    "property '{name}': value, default and remove exclude each other"
                )),
            ));
        }
        if remove {
            scope.remove(&name);
            return Ok(());
        }
        let lazy = match self.str_attr(e, "lazy_eval", scope)? {
            Some(r) => boolean(&Value::str(&r)).ok_or_else(|| {
                self.at(
                    e,
                    K::NotBoolean {
                        text: r.clone(),
                        value: r.clone(),
                    },
                )
            })?,
            None => true,
        };
        let scope_attr = self.str_attr(e, "scope", scope)?;
        let mut text = value.map(|a| (a.value.clone(), Self::attr_src(e, a)));
        if let Some(d) = default {
            if scope.owner(&name).is_some() {
                return Ok(());
            }
            text = Some((d.value.clone(), Self::attr_src(e, d)));
        }
        let (target, lazy) = match scope_attr.as_deref() {
            Some("global") => (scope.top(), false),
            Some("parent") => {
                match &scope.parent {
                    Some(p) => {
                        let mut t = p.clone();
                        if !scope.is_ns {
                            while t.is_ns {
                                match &t.parent {
                                    Some(pp) => t = pp.clone(),
                                    None => break,
                                }
                            }
                        }
                        (t, false)
                    }
                    None => {
                        self.warnings.push(Warning {
                        pos: e.src.pos,
                        element: e.name.clone(),
                        message: format!("property '{name}': scope=\"parent\" at the global scope is ignored"),
                        file: Some(self.files[e.src.file as usize].0.clone()),
                    });
                        return Ok(());
                    }
                }
            }
            _ => (scope.clone(), lazy),
        };
        match text {
            None => {
                // A property block: its content is inserted with xacro:insert_block.
                target.set(&format!("**{name}"), Value::Block(e.clone()));
            }
            Some((t, src)) => {
                if lazy {
                    let v = literal(Value::str(&t));
                    if matches!(&v, Value::Str(s) if s.contains('$')) {
                        target
                            .vars
                            .borrow_mut()
                            .insert(name, Slot::Lazy(Rc::from(t.as_str()), src));
                    } else {
                        target.set(&name, v);
                    }
                } else {
                    let v = self.text(&t, scope, src, &e.name)?;
                    target.set(&name, literal(v));
                }
            }
        }
        Ok(())
    }

    pub(super) fn define_macro(&mut self, e: &Rc<Elem>, macros: &Rc<Macros>) -> XResult<()> {
        let a = self.req(e, "name")?;
        let mut name = a.value.clone();
        if let Some(n) = name.strip_prefix("xacro:") {
            name = n.to_string();
        }
        if name == "call" || name.contains('.') || name.is_empty() {
            return Err(self.at(
                e,
                K::Invalid(format!(
                    "invalid macro name \"{name}\" ('call' is reserved, '.' separates namespaces)"
                )),
            ));
        }
        let (params, defaults) = parse_params(e.attr("params").map_or("", |p| p.value.as_str()))
            .map_err(|m| self.at(e, K::Invalid(m)))?;
        macros.map.borrow_mut().insert(
            name,
            MacroSlot::Def(Rc::new(MacroDef {
                body: e.clone(),
                params,
                defaults,
            })),
        );
        Ok(())
    }

    /// Finds macro `name` (possibly `ns.name`), with the property and macro tables it runs in.
    pub(super) fn resolve_macro(
        &mut self,
        name: &str,
        scope: &Rc<Scope>,
        macros: &Rc<Macros>,
    ) -> Option<(Rc<MacroDef>, Rc<Scope>, Rc<Macros>)> {
        if let Some(MacroSlot::Def(m)) = macros.get(name) {
            return Some((m, scope.clone(), macros.clone()));
        }
        let mut parts: Vec<&str> = name.split('.').collect();
        let last = parts.pop()?;
        if parts.is_empty() {
            return None;
        }
        let mut m = macros.clone();
        let mut s = scope.clone();
        for ns in parts {
            m = match m.get(ns)? {
                MacroSlot::Ns(t) => t,
                MacroSlot::Def(_) => return None,
            };
            s = match self.get(&s, ns).ok()?? {
                Value::Scope(t) => t,
                _ => return None,
            };
        }
        match m.get(last)? {
            MacroSlot::Def(d) => Some((d, s, m)),
            MacroSlot::Ns(_) => None,
        }
    }

    pub(super) fn macro_call(
        &mut self,
        e: &Rc<Elem>,
        name: &str,
        scope: &Rc<Scope>,
        macros: &Rc<Macros>,
        out: &mut Vec<Node>,
    ) -> XResult<()> {
        let Some((m, mscope, mmacros)) = self.resolve_macro(name, scope, macros) else {
            return Err(self.at(e, K::UnknownMacro(name.to_string())));
        };
        if self.macro_stack.len() >= self.limits.max_macro_depth {
            let n = self.macro_stack.len();
            let chain = self.macro_stack[n.saturating_sub(5)..].join(" -> ");
            return Err(self.at(
                e,
                K::MacroDepth {
                    limit: self.limits.max_macro_depth,
                    chain: format!("... -> {chain} -> {name}"),
                },
            ));
        }
        let bad = |reason: String| K::MacroCall {
            name: name.to_string(),
            reason,
        };
        let local = Scope::child(&mscope, false);
        let local_macros = Macros::child(&mmacros);
        let mut remaining: Vec<&str> = m.params.iter().map(String::as_str).collect();
        for a in &e.attrs {
            let Some(k) = remaining.iter().position(|p| *p == a.name) else {
                return Err(self.error(
                    Self::attr_src(e, a),
                    &e.name,
                    bad(format!(
                        "invalid parameter \"{}\" (the macro's parameters are: {})",
                        a.name,
                        m.params.join(" ")
                    )),
                ));
            };
            remaining.remove(k);
            let v = self.text(&a.value, scope, Self::attr_src(e, a), &e.name)?;
            local.set(&a.name, literal(v));
        }
        // The call's content is evaluated in the caller's scope; its elements are the blocks.
        let mut content = Vec::new();
        self.expand_nodes(&e.children, scope, macros, &mut content, None)?;
        let mut blocks = content.into_iter().filter_map(|n| match n {
            Node::Elem(b) => Some(b),
            Node::Text(..) => None,
        });
        let mut still = Vec::new();
        for p in remaining {
            if p.starts_with('*') {
                match blocks.next() {
                    Some(b) => local.set(p, Value::Block(b)),
                    None => {
                        return Err(self.at(
                            e,
                            bad(format!(
                                "not enough blocks (missing the one for parameter {p})"
                            )),
                        ))
                    }
                }
            } else {
                still.push(p);
            }
        }
        if let Some(b) = blocks.next() {
            return Err(self.at(e, bad(format!("unused block <{}>", b.name))));
        }
        let mut undefined = Vec::new();
        for p in still {
            match m.defaults.get(p) {
                Some((forward, default)) => {
                    let v = if *forward {
                        self.get(scope, p)
                            .map_err(|x| self.eval_error(x, p, e.src, &e.name))?
                    } else {
                        None
                    };
                    let v = match (v, default) {
                        (Some(v), _) => v,
                        (None, Some(d)) => self.text(d, scope, e.src, &e.name)?,
                        (None, None) => {
                            return Err(
                                self.at(e, bad(format!("undefined property to forward: {p}")))
                            );
                        }
                    };
                    local.set(p, literal(v));
                }
                None => undefined.push(p),
            }
        }
        if !undefined.is_empty() {
            return Err(self.at(
                e,
                bad(format!("missing parameters: {}", undefined.join(", "))),
            ));
        }
        let old = self.push_ctx(Frame::Macro(
            e.xacro_tag().unwrap_or(&e.name).to_string(),
            e.src,
        ));
        self.macro_stack.push(name.to_string());
        let r = self.expand_nodes(&m.body.children, &local, &local_macros, out, None);
        self.macro_stack.pop();
        self.ctx = old;
        r
    }
}
