//! `xacro:include` (with globs and namespaces), `load_yaml`, and finding files and packages.

use super::*;

impl Expander<'_> {
    /// A file name as xacro resolves it: `package://NAME/..` through the package search,
    /// absolute as is, relative to the current file's directory.
    pub(super) fn resolve_file(&mut self, name: &str) -> Result<PathBuf, K> {
        if let Some(rest) = name.strip_prefix("package://") {
            let (pkg, sub) = rest.split_once('/').unwrap_or((rest, ""));
            let dir = self.package_dir(pkg)?;
            return Ok(dir.join(sub));
        }
        let name = name.strip_prefix("file://").unwrap_or(name);
        let p = Path::new(name);
        Ok(if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.current_dir().join(p)
        })
    }

    pub(super) fn package_dir(&self, name: &str) -> Result<PathBuf, K> {
        self.search.find_package(name).ok_or_else(|| {
            let looked: Vec<String> = self
                .search
                .dirs
                .iter()
                .map(|d| d.display().to_string())
                .collect();
            K::UnknownPackage {
                name: name.to_string(),
                looked: if looked.is_empty() {
                    String::new()
                } else {
                    format!(" ({})", looked.join(":"))
                },
            }
        })
    }

    pub(super) fn include(
        &mut self,
        e: &Rc<Elem>,
        scope: &Rc<Scope>,
        macros: &Rc<Macros>,
        out: &mut Vec<Node>,
    ) -> XResult<()> {
        let fa = self.req(e, "filename")?;
        let fsrc = Self::attr_src(e, fa);
        let spec = self.text(&fa.value, scope, fsrc, &e.name)?.to_py_str();
        let optional = match self.str_attr(e, "optional", scope)? {
            Some(o) => boolean(&Value::str(&o)).unwrap_or(false),
            None => false,
        };
        let (tscope, tmacros) = match self.str_attr(e, "ns", scope)? {
            Some(ns) if !ns.is_empty() => {
                let s = Scope::child(scope, true);
                scope.set(&ns, Value::Scope(s.clone()));
                let m = Rc::new(Macros::default());
                macros.map.borrow_mut().insert(ns, MacroSlot::Ns(m.clone()));
                (s, m)
            }
            _ => (scope.clone(), macros.clone()),
        };
        let path = self
            .resolve_file(&spec)
            .map_err(|k| self.error(fsrc, &e.name, k))?;
        let paths = if spec.contains(['*', '?', '[']) {
            // The folder is listed only when it may be read from: a folder outside is refused
            // before it is looked at, and nothing in it is named.
            let dir = path.parent().unwrap_or(Path::new("/"));
            if let Err(r @ Refusal::Outside(_)) = self.access.check_dir(dir) {
                return Err(self.error(
                    fsrc,
                    &e.name,
                    K::File {
                        path: spec.clone(),
                        reason: r.reason(),
                    },
                ));
            }
            let g = glob(&path);
            if g.is_empty() {
                self.warnings.push(Warning {
                    pos: e.src.pos,
                    element: e.name.clone(),
                    message: format!("include \"{spec}\" matched no files"),
                    file: Some(self.files[e.src.file as usize].0.clone()),
                });
            }
            g
        } else {
            vec![path]
        };
        for p in paths {
            // An optional include skips a file that is missing inside the allowed folders; one
            // outside them is refused, missing or not (the same words either way).
            if optional && self.access.check(&p) == Err(Refusal::Missing) {
                continue;
            }
            self.includes += 1;
            if self.includes > self.limits.max_includes {
                return Err(self.at(
                    e,
                    K::Limit {
                        what: "the number of includes",
                        limit: self.limits.max_includes,
                    },
                ));
            }
            if self.file_stack.len() >= self.limits.max_include_depth {
                return Err(self.at(
                    e,
                    K::Limit {
                        what: "the include nesting depth",
                        limit: self.limits.max_include_depth,
                    },
                ));
            }
            let display = p.display().to_string();
            let (idx, doc) = self
                .load(&display, &p)
                .map_err(|k| self.error(fsrc, &e.name, k))?;
            if self.file_stack.contains(&idx) {
                let chain: Vec<String> = self
                    .file_stack
                    .iter()
                    .map(|f| self.files[*f as usize].0.clone())
                    .collect();
                return Err(self.at(
                    e,
                    K::Invalid(format!("include loop: {} -> {display}", chain.join(" -> "))),
                ));
            }
            let old = self.push_ctx(Frame::Include(e.src));
            self.file_stack.push(idx);
            let r = self.expand_nodes(&doc.root.children, &tscope, &tmacros, out, None);
            self.file_stack.pop();
            self.ctx = old;
            r?;
        }
        Ok(())
    }

    pub(super) fn yaml(&mut self, file: &str) -> Result<Value, EvalError> {
        let path = self.resolve_file(file).map_err(|k| self.nested(k))?;
        let (_, text) = self.access.read(&path, u64::MAX).map_err(|r| {
            self.nested(K::File {
                path: path.display().to_string(),
                reason: r.reason(),
            })
        })?;
        self.count_read(text.len()).map_err(|k| self.nested(k))?;
        self.charge(text.len() / 16).map_err(|k| self.nested(k))?;
        crate::xacro::yaml::load(&text).map_err(|reason| {
            self.nested(K::Yaml {
                path: path.display().to_string(),
                reason,
            })
        })
    }
}

/// Files matching a glob pattern in the last path component (`*`, `?`), sorted.
pub(super) fn glob(pattern: &Path) -> Vec<PathBuf> {
    let (Some(dir), Some(pat)) = (pattern.parent(), pattern.file_name()) else {
        return Vec::new();
    };
    let pat = pat.to_string_lossy().into_owned();
    let Ok(rd) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut out: Vec<PathBuf> = rd
        .filter_map(|e| e.ok())
        .filter(|e| wildcard(&pat, &e.file_name().to_string_lossy()))
        .map(|e| e.path())
        .collect();
    out.sort();
    out
}

pub(super) fn wildcard(p: &str, s: &str) -> bool {
    let p: Vec<char> = p.chars().collect();
    let s: Vec<char> = s.chars().collect();
    // Iterative matcher with backtracking to the last '*'.
    let (mut i, mut j, mut star, mut mark) = (0, 0, None, 0);
    while j < s.len() {
        if i < p.len() && (p[i] == '?' || p[i] == s[j]) {
            i += 1;
            j += 1;
        } else if i < p.len() && p[i] == '*' {
            star = Some(i);
            mark = j;
            i += 1;
        } else if let Some(st) = star {
            i = st + 1;
            mark += 1;
            j = mark;
        } else {
            return false;
        }
    }
    while i < p.len() && p[i] == '*' {
        i += 1;
    }
    i == p.len()
}
