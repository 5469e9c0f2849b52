//! What the expression evaluator asks of the expander ([`Host`]): names, arguments, files,
//! messages and the work budget.

use super::*;

impl Host for Expander<'_> {
    fn get(&mut self, scope: &Rc<Scope>, name: &str) -> Result<Option<Value>, EvalError> {
        let Some(t) = scope.owner(name) else {
            return Ok(None);
        };
        let slot = t.vars.borrow().get(name).cloned();
        match slot {
            None => Ok(None),
            Some(Slot::Val(v)) => Ok(Some(v)),
            Some(Slot::Evaluating) => {
                let mut chain = self.evaluating.clone();
                chain.push(name.to_string());
                Err(EvalError::Nested(Box::new(self.error(
                    self.here,
                    "",
                    K::Circular(chain.join(" -> ")),
                ))))
            }
            Some(Slot::Lazy(text, src)) => {
                if self.evaluating.len() >= self.limits.max_macro_depth {
                    return Err(EvalError::Nested(Box::new(self.error(
                        src,
                        "xacro:property",
                        K::Limit {
                            what: "the nesting of property evaluations",
                            limit: self.limits.max_macro_depth,
                        },
                    ))));
                }
                t.vars
                    .borrow_mut()
                    .insert(name.to_string(), Slot::Evaluating);
                self.evaluating.push(name.to_string());
                let here = self.here;
                self.here = src;
                let r = self.eval_text(&text, &t);
                self.here = here;
                self.evaluating.pop();
                let r = r.and_then(|v| self.bounded_value(v).map_err(|k| self.nested(k)));
                match r {
                    Ok(v) => {
                        let v = literal(v);
                        t.vars
                            .borrow_mut()
                            .insert(name.to_string(), Slot::Val(v.clone()));
                        Ok(Some(v))
                    }
                    Err(e) => {
                        t.vars
                            .borrow_mut()
                            .insert(name.to_string(), Slot::Lazy(text.clone(), src));
                        Err(EvalError::Nested(Box::new(self.eval_error(
                            e,
                            &format!("{name} = {text}"),
                            src,
                            "xacro:property",
                        ))))
                    }
                }
            }
        }
    }

    fn load_yaml(&mut self, file: &str) -> Result<Value, EvalError> {
        self.yaml(file)
    }

    fn arg(&mut self, name: &str) -> Result<String, EvalError> {
        self.args
            .get(name)
            .cloned()
            .ok_or_else(|| self.nested(K::UndefinedArg(name.to_string())))
    }

    fn arg_opt(&mut self, name: &str) -> Option<String> {
        self.args.get(name).cloned()
    }

    fn abs_filename(&mut self, f: &str) -> String {
        let p = Path::new(f);
        if p.is_absolute() {
            f.to_string()
        } else {
            self.current_dir().join(p).display().to_string()
        }
    }

    fn find(&mut self, name: &str) -> Result<String, EvalError> {
        // An absolute path, as ROS's `$(find)` gives: a mesh named `$(find pkg)/meshes/x.stl`
        // then resolves inside the package whatever the current directory.
        self.package_dir(name)
            .map(|d| std::path::absolute(&d).unwrap_or(d).display().to_string())
            .map_err(|k| self.nested(k))
    }

    fn dirname(&mut self) -> String {
        let d = self.current_dir();
        std::fs::canonicalize(&d).unwrap_or(d).display().to_string()
    }

    fn message(&mut self, level: &str, text: String) {
        if matches!(level, "warning" | "error") {
            let here = self.here;
            self.warnings.push(Warning {
                pos: here.pos,
                element: String::new(),
                message: format!("xacro.{level}: {text}"),
                file: self.files.get(here.file as usize).map(|f| f.0.clone()),
            });
        }
    }

    fn tick(&mut self, n: usize) -> Result<(), EvalError> {
        self.charge(n).map_err(|k| self.nested(k))
    }

    fn enter(&mut self) -> Result<(), EvalError> {
        self.enter_level().map_err(|k| self.nested(k))
    }

    fn leave(&mut self) {
        self.leave_level();
    }
}
