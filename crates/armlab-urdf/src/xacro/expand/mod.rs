//! The expansion: walks the xacro tree, keeps the property and macro tables, and produces the
//! output tree (plain URDF elements with their source positions).

use super::dom::{is_xacro_uri, parse_doc, Attr, Doc, Elem, Node, Src};
use super::error::{XacroError, XacroErrorKind as K};
use super::expr::{Eval, EvalError, Host, Names, MAX_LEN};
use super::files::{Access, Refusal};
use super::limits::{Limits, MAX_NESTING};
use super::scope::{MacroDef, MacroSlot, Macros, Scope, Slot};
use super::value::{py_parse_float, py_parse_int, Value, MAX_VALUE_DEPTH};
use crate::error::Warning;
use crate::resolve::SearchPath;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::rc::Rc;

mod host;
mod include;
mod macros;
mod text;

use text::*;

pub(crate) type XResult<T> = Result<T, XacroError>;

/// Where a context starts: a macro call (its element) or an include (its place).
#[derive(Debug, Clone)]
pub(crate) enum Frame {
    Top,
    /// A macro call: the macro's name and the call's place (no `Rc`: the table leaves the
    /// expansion's thread inside [`super::Expanded`]).
    Macro(String, Src),
    Include(Src),
}

/// The chain of frames from context `ctx` outwards, as text: `in macro 'm' called at f:1:2,
/// included from g:3:4`.
pub(crate) fn describe(ctxs: &[(u32, Frame)], names: &[String], mut ctx: u32) -> String {
    let place = |s: &Src| format!("{}:{}", names[s.file as usize], s.pos);
    let mut parts = Vec::new();
    while ctx != 0 {
        let (parent, frame) = &ctxs[ctx as usize];
        match frame {
            Frame::Top => {}
            Frame::Macro(name, src) => {
                parts.push(format!("in macro '{}' called at {}", name, place(src)))
            }
            Frame::Include(s) => parts.push(format!("included from {}", place(s))),
        }
        ctx = *parent;
    }
    parts.join(", ")
}

/// The state of one expansion.
pub(crate) struct Expander<'a> {
    pub limits: &'a Limits,
    pub search: &'a SearchPath,
    pub access: Access,
    /// Display names and real paths of the files read, by index.
    pub files: Vec<(String, PathBuf)>,
    /// Parsed files by real path, with their sizes in bytes.
    docs: HashMap<PathBuf, (Rc<Doc>, usize)>,
    /// The files being processed (xacro's filestack), innermost last.
    file_stack: Vec<u32>,
    /// Context table: parent index and frame (a macro call or an include, by its element).
    pub ctxs: Vec<(u32, Frame)>,
    ctx: u32,
    pub args: BTreeMap<String, String>,
    pub namespaces: BTreeMap<String, String>,
    /// Every non-xacro prefix the documents' roots declare ([`Doc::declared`]).
    pub declared: BTreeMap<String, String>,
    pub warnings: Vec<Warning>,
    macro_stack: Vec<String>,
    evaluating: Vec<String>,
    steps: usize,
    /// Levels of recursion now open (elements, evaluations): at most [`MAX_NESTING`].
    nesting: usize,
    includes: usize,
    bytes_read: usize,
    out_elems: usize,
    out_bytes: usize,
    /// Where the text being evaluated is (for warnings from `xacro.warning`).
    here: Src,
}

impl<'a> Expander<'a> {
    pub(crate) fn new(
        limits: &'a Limits,
        search: &'a SearchPath,
        access: Access,
        args: BTreeMap<String, String>,
    ) -> Self {
        Expander {
            limits,
            search,
            access,
            files: Vec::new(),
            docs: HashMap::new(),
            file_stack: Vec::new(),
            ctxs: vec![(0, Frame::Top)],
            ctx: 0,
            args,
            namespaces: BTreeMap::new(),
            declared: BTreeMap::new(),
            warnings: Vec::new(),
            macro_stack: Vec::new(),
            evaluating: Vec::new(),
            steps: 0,
            nesting: 0,
            includes: 0,
            bytes_read: 0,
            out_elems: 0,
            out_bytes: 0,
            here: Src::default(),
        }
    }

    pub(super) fn error(&self, src: Src, element: &str, kind: K) -> XacroError {
        XacroError {
            file: src.file,
            pos: src.pos,
            element: element.to_string(),
            kind,
            ctx: self.ctx,
        }
    }

    pub(super) fn at(&self, e: &Elem, kind: K) -> XacroError {
        self.error(e.src, &e.name, kind)
    }

    pub(super) fn attr_src(e: &Elem, a: &Attr) -> Src {
        Src {
            file: e.src.file,
            pos: a.pos,
            ctx: e.src.ctx,
        }
    }

    pub(super) fn push_ctx(&mut self, frame: Frame) -> u32 {
        let old = self.ctx;
        self.ctxs.push((old, frame));
        self.ctx = (self.ctxs.len() - 1) as u32;
        old
    }

    pub(super) fn current_dir(&self) -> PathBuf {
        self.file_stack
            .last()
            .and_then(|f| self.files[*f as usize].1.parent().map(Path::to_path_buf))
            .or_else(|| self.search.base_dir.clone())
            .unwrap_or_else(|| PathBuf::from("."))
    }

    pub(super) fn charge(&mut self, n: usize) -> Result<(), K> {
        add_bounded(
            &mut self.steps,
            n,
            self.limits.max_steps,
            "the expansion's work (steps)",
        )
    }

    /// Opens one level of the expansion's recursion (an element expanded, an expression node
    /// or text evaluated): refused past [`MAX_NESTING`] open levels, whatever nests
    /// (plain elements, `xacro:if`, macro calls and their blocks, property evaluations,
    /// expressions), so the expansion's stack use is bounded.
    pub(super) fn enter_level(&mut self) -> Result<(), K> {
        if self.nesting >= MAX_NESTING {
            return Err(K::Limit {
                what: "the nesting of elements, macro calls, conditions and evaluations",
                limit: MAX_NESTING,
            });
        }
        self.nesting += 1;
        Ok(())
    }

    /// Closes the level [`Expander::enter_level`] opened.
    pub(super) fn leave_level(&mut self) {
        self.nesting -= 1;
    }

    /// Loads and parses a file (once per real path), registering it in the file table.
    pub(crate) fn load(&mut self, display: &str, path: &Path) -> Result<(u32, Rc<Doc>), K> {
        let file_error = |r: Refusal| K::File {
            path: display.to_string(),
            reason: r.reason(),
        };
        let real = self.access.check(path).map_err(file_error)?;
        let idx = match self.files.iter().position(|(_, p)| *p == real) {
            Some(i) => i as u32,
            None => {
                self.files.push((display.to_string(), real.clone()));
                (self.files.len() - 1) as u32
            }
        };
        // A file included again is parsed once, but its bytes count again: 1,000 includes of
        // one 16 MiB file are 16 GB of input (they used to be read 1,000 times, uncounted).
        if let Some((d, len)) = self.docs.get(&real) {
            let (d, len) = (d.clone(), *len);
            self.count_read(len)?;
            return Ok((idx, d));
        }
        let text = self.access.read_real(&real, u64::MAX).map_err(file_error)?;
        self.count_read(text.len())?;
        let doc = parse_doc(&text, idx).map_err(|(pos, msg)| {
            // Report the XML error at its own place: a nested error carries it.
            K::Xml(format!("{}:{}: {msg}", display, pos))
        })?;
        self.add_namespaces(&doc);
        let doc = Rc::new(doc);
        self.docs.insert(real, (doc.clone(), text.len()));
        Ok((idx, doc))
    }

    /// Counts `n` more bytes read (a file, again for a file included again) against
    /// [`Limits::max_total_bytes`].
    pub(super) fn count_read(&mut self, n: usize) -> Result<(), K> {
        add_bounded(
            &mut self.bytes_read,
            n,
            self.limits.max_total_bytes,
            "the total size of the files read (each include counted)",
        )
    }

    /// Keeps the prefixes `doc` uses (the output declares them) and those it declares.
    fn add_namespaces(&mut self, doc: &Doc) {
        for (p, u) in &doc.namespaces {
            self.namespaces
                .entry(p.clone())
                .or_insert_with(|| u.clone());
        }
        for (p, u) in &doc.declared {
            self.declared.entry(p.clone()).or_insert_with(|| u.clone());
        }
    }

    /// Expands the top file's root element.
    pub(crate) fn run(&mut self, top: u32, doc: &Doc) -> XResult<Elem> {
        self.add_namespaces(doc);
        self.file_stack.push(top);
        let scope = Rc::new(Scope::default());
        let macros = Rc::new(Macros::default());
        let root = doc.root.clone();
        let mut attrs = Vec::new();
        for a in &root.attrs {
            if a.name.starts_with("xacro:") {
                continue;
            }
            let v = self.text(&a.value, &scope, Self::attr_src(&root, a), &root.name)?;
            attrs.push(Attr {
                name: a.name.clone(),
                value: v.to_py_str(),
                pos: a.pos,
            });
        }
        let mut children = Vec::new();
        self.expand_nodes(
            &root.children,
            &scope,
            &macros,
            &mut children,
            Some(&mut attrs),
        )?;
        Ok(Elem {
            name: root.name.clone(),
            attrs,
            children,
            src: root.src,
        })
    }

    /// Expands a list of nodes into `out`. `parent` is the attribute list of the output element
    /// they belong to, when they are the children of a plain element (for `xacro:attribute`).
    fn expand_nodes(
        &mut self,
        nodes: &[Node],
        scope: &Rc<Scope>,
        macros: &Rc<Macros>,
        out: &mut Vec<Node>,
        mut parent: Option<&mut Vec<Attr>>,
    ) -> XResult<()> {
        for n in nodes {
            match n {
                Node::Text(t, src) => {
                    let v = self.text(t, scope, *src, "")?;
                    let s = v.to_py_str();
                    if !s.trim().is_empty() {
                        self.out_bytes += s.len();
                        out.push(Node::Text(Rc::from(s), *src));
                    }
                }
                Node::Elem(e) => self.expand_elem(e, scope, macros, out, parent.as_deref_mut())?,
            }
        }
        Ok(())
    }

    fn req<'e>(&self, e: &'e Elem, name: &str) -> XResult<&'e Attr> {
        e.attr(name).ok_or_else(|| {
            self.at(
                e,
                K::Invalid(format!("<{}> needs the attribute '{name}'", e.name)),
            )
        })
    }

    fn str_attr(&mut self, e: &Elem, name: &str, scope: &Rc<Scope>) -> XResult<Option<String>> {
        match e.attr(name) {
            None => Ok(None),
            Some(a) => {
                let v = self.text(&a.value, scope, Self::attr_src(e, a), &e.name)?;
                Ok(Some(v.to_py_str()))
            }
        }
    }

    fn expand_elem(
        &mut self,
        e: &Rc<Elem>,
        scope: &Rc<Scope>,
        macros: &Rc<Macros>,
        out: &mut Vec<Node>,
        parent: Option<&mut Vec<Attr>>,
    ) -> XResult<()> {
        self.charge(1).map_err(|k| self.at(e, k))?;
        self.enter_level().map_err(|k| self.at(e, k))?;
        let r = self.expand_elem_inner(e, scope, macros, out, parent);
        self.leave_level();
        r
    }

    fn expand_elem_inner(
        &mut self,
        e: &Rc<Elem>,
        scope: &Rc<Scope>,
        macros: &Rc<Macros>,
        out: &mut Vec<Node>,
        parent: Option<&mut Vec<Attr>>,
    ) -> XResult<()> {
        let Some(tag) = e.xacro_tag() else {
            return self.plain(e, scope, macros, out);
        };
        match tag {
            "property" => self.property(e, scope),
            "macro" => self.define_macro(e, macros),
            "arg" => {
                let name = self.req(e, "name")?;
                let name = self
                    .text(&name.value, scope, Self::attr_src(e, name), &e.name)?
                    .to_py_str();
                let default = self.req(e, "default")?;
                let default = self
                    .text(&default.value, scope, Self::attr_src(e, default), &e.name)?
                    .to_py_str();
                self.args.entry(name).or_insert(default);
                Ok(())
            }
            "include" => self.include(e, scope, macros, out),
            "if" | "unless" => {
                let a = self.req(e, "value")?;
                let v = self.text(&a.value, scope, Self::attr_src(e, a), &e.name)?;
                let keep = boolean(&v).ok_or_else(|| {
                    self.error(
                        Self::attr_src(e, a),
                        &e.name,
                        K::NotBoolean {
                            text: excerpt(&a.value),
                            value: excerpt(&v.to_py_str()),
                        },
                    )
                })?;
                if keep == (tag == "if") {
                    self.expand_nodes(&e.children, scope, macros, out, None)?;
                }
                Ok(())
            }
            "insert_block" => {
                let a = self.req(e, "name")?;
                let name = a.value.clone();
                let (block, content_only) = match self.lookup_block(scope, &format!("**{name}"))? {
                    Some(b) => (b, true),
                    None => match self.lookup_block(scope, &format!("*{name}"))? {
                        Some(b) => (b, false),
                        None => {
                            return Err(
                                self.at(e, K::Invalid(format!("undefined block \"{name}\"")))
                            )
                        }
                    },
                };
                if content_only {
                    self.expand_nodes(&block.children, scope, macros, out, None)
                } else {
                    self.plain(&block, scope, macros, out)
                }
            }
            "element" => {
                let a = self.req(e, "xacro:name")?;
                let name = self
                    .text(&a.value, scope, Self::attr_src(e, a), &e.name)?
                    .to_py_str();
                if name.is_empty() || !is_xml_name(&name) {
                    return Err(self.at(
                        e,
                        K::Invalid(format!("xacro:element: invalid element name \"{name}\"")),
                    ));
                }
                if let Err(why) = self.declared_prefix(&name) {
                    return Err(self.at(
                        e,
                        K::Invalid(format!("xacro:element: element name \"{name}\": {why}")),
                    ));
                }
                let renamed = Rc::new(Elem {
                    name,
                    attrs: e
                        .attrs
                        .iter()
                        .filter(|a| a.name != "xacro:name")
                        .cloned()
                        .collect(),
                    children: e.children.clone(),
                    src: e.src,
                });
                self.expand_elem(&renamed, scope, macros, out, parent)
            }
            "attribute" => {
                let n = self.req(e, "name")?;
                let name = self
                    .text(&n.value, scope, Self::attr_src(e, n), &e.name)?
                    .to_py_str();
                let v = self.req(e, "value")?;
                let value = self
                    .text(&v.value, scope, Self::attr_src(e, v), &e.name)?
                    .to_py_str();
                if name.is_empty() || !is_xml_name(&name) {
                    return Err(self.at(
                        e,
                        K::Invalid(format!(
                            "xacro:attribute: invalid attribute name \"{name}\""
                        )),
                    ));
                }
                if let Err(why) = self.declared_prefix(&name) {
                    return Err(self.at(
                        e,
                        K::Invalid(format!("xacro:attribute: attribute name \"{name}\": {why}")),
                    ));
                }
                // Like xacro, the attribute goes to the enclosing element; directly inside a macro
                // body, an include or a condition there is none and it is dropped.
                if let Some(attrs) = parent {
                    self.out_bytes += name.len() + value.len();
                    match attrs.iter_mut().find(|x| x.name == name) {
                        Some(x) => x.value = value,
                        None => attrs.push(Attr {
                            name,
                            value,
                            pos: e.src.pos,
                        }),
                    }
                }
                Ok(())
            }
            "call" => {
                let a = self.req(e, "macro")?;
                let name = self
                    .text(&a.value, scope, Self::attr_src(e, a), &e.name)?
                    .to_py_str();
                let call = Rc::new(Elem {
                    name: format!("xacro:{name}"),
                    attrs: e
                        .attrs
                        .iter()
                        .filter(|x| x.name != "macro")
                        .cloned()
                        .collect(),
                    children: e.children.clone(),
                    src: e.src,
                });
                self.macro_call(&call, &name, scope, macros, out)
            }
            name => {
                let name = name.to_string();
                self.macro_call(e, &name, scope, macros, out)
            }
        }
    }

    fn lookup_block(&mut self, scope: &Rc<Scope>, key: &str) -> XResult<Option<Rc<Elem>>> {
        match scope.owner(key) {
            None => Ok(None),
            Some(t) => match t.vars.borrow().get(key) {
                Some(Slot::Val(Value::Block(b))) => Ok(Some(b.clone())),
                _ => Ok(None),
            },
        }
    }

    /// A plain element: attributes evaluated (`xacro:*` attributes dropped), children expanded.
    fn plain(
        &mut self,
        e: &Rc<Elem>,
        scope: &Rc<Scope>,
        macros: &Rc<Macros>,
        out: &mut Vec<Node>,
    ) -> XResult<()> {
        self.out_elems += 1;
        if self.out_elems > self.limits.max_elements {
            return Err(self.at(
                e,
                K::Limit {
                    what: "the number of output elements",
                    limit: self.limits.max_elements,
                },
            ));
        }
        let mut attrs = Vec::with_capacity(e.attrs.len());
        for a in &e.attrs {
            if a.name.starts_with("xacro:") {
                continue;
            }
            let v = self
                .text(&a.value, scope, Self::attr_src(e, a), &e.name)?
                .to_py_str();
            self.out_bytes += a.name.len() + v.len() + 4;
            attrs.push(Attr {
                name: a.name.clone(),
                value: v,
                pos: a.pos,
            });
        }
        self.out_bytes += e.name.len() * 2 + 5;
        if self.out_bytes > self.limits.max_output_bytes {
            return Err(self.at(
                e,
                K::Limit {
                    what: "the size of the expanded output (bytes)",
                    limit: self.limits.max_output_bytes,
                },
            ));
        }
        let mut children = Vec::new();
        self.expand_nodes(&e.children, scope, macros, &mut children, Some(&mut attrs))?;
        out.push(Node::Elem(Rc::new(Elem {
            name: e.name.clone(),
            attrs,
            children,
            src: Src {
                file: e.src.file,
                pos: e.src.pos,
                ctx: self.ctx,
            },
        })));
        Ok(())
    }
}

impl Expander<'_> {
    /// A name that `xacro:element` or `xacro:attribute` makes must be a qualified name the
    /// output can declare: no colon, or one colon after a prefix that the document declares
    /// (and that is not xacro's, whose declaration the output drops). Found by the xacro fuzz
    /// target: `xacro:name="l:nk"` made an output that was not namespace-well-formed XML.
    /// A prefix declared but not used elsewhere is then declared in the output.
    fn declared_prefix(&mut self, name: &str) -> Result<(), String> {
        let Some((prefix, local)) = name.split_once(':') else {
            return Ok(());
        };
        if prefix.is_empty() || local.is_empty() || local.contains(':') {
            return Err("not a qualified name (prefix:name)".into());
        }
        if prefix == "xacro" {
            return Err("the prefix 'xacro' is xacro's".into());
        }
        // The prefixes in use (never a xacro URI's: those elements are directives).
        if self.namespaces.contains_key(prefix) {
            return Ok(());
        }
        match self.declared.get(prefix) {
            Some(u) => {
                self.namespaces.insert(prefix.to_string(), u.clone());
                Ok(())
            }
            None => Err(format!(
                "the prefix '{prefix}' is not declared in the document"
            )),
        }
    }
}

/// Adds `n` to a counter of the expansion, refused with a limit error naming `what` past
/// `limit`.
fn add_bounded(counter: &mut usize, n: usize, limit: usize, what: &'static str) -> Result<(), K> {
    *counter = counter.saturating_add(n);
    if *counter > limit {
        return Err(K::Limit { what, limit });
    }
    Ok(())
}

/// Whether a namespace URI is xacro's (re-exported for the serializer).
pub(crate) fn xacro_uri(u: &str) -> bool {
    is_xacro_uri(u)
}

#[cfg(test)]
mod tests {
    use super::include::wildcard;
    use super::*;

    #[test]
    fn macro_parameter_lists() {
        let (p, d) =
            parse_params("a b:=1 c:=^ d:=^|2 *blk **content e:='x y' f:=${1 + 2} g=3").unwrap();
        assert_eq!(p, ["a", "b", "c", "d", "*blk", "**content", "e", "f", "g"]);
        assert_eq!(d["b"], (false, Some("1".into())));
        assert_eq!(d["c"], (true, None));
        assert_eq!(d["d"], (true, Some("2".into())));
        assert_eq!(d["e"], (false, Some("'x y'".into())));
        assert_eq!(d["f"], (false, Some("${1 + 2}".into())));
        assert_eq!(d["g"], (false, Some("3".into())));
        assert!(!d.contains_key("a"));
    }

    #[test]
    fn literals_as_xacro_reads_them() {
        assert!(matches!(literal(Value::str("12")), Value::Int(12)));
        assert!(matches!(literal(Value::str("-1.5")), Value::Float(f) if f == -1.5));
        assert!(matches!(literal(Value::str("true")), Value::Bool(true)));
        assert!(matches!(literal(Value::str("1_000")), Value::Str(_)));
        assert!(matches!(literal(Value::str("'12'")), Value::Str(s) if &*s == "12"));
        assert!(matches!(literal(Value::str("0 0 1")), Value::Str(_)));
    }

    #[test]
    fn text_lexer_pieces() {
        let p = lex_text("a${b}c$(arg d)$${e}$x$").unwrap();
        let kinds: Vec<String> = p
            .iter()
            .map(|x| match x {
                Piece::Text(t) => format!("T{t}"),
                Piece::Escaped(t) => format!("L{t}"),
                Piece::Expr(t) => format!("E{t}"),
                Piece::Ext(t) => format!("X{t}"),
            })
            .collect();
        assert_eq!(
            kinds,
            ["Ta", "Eb", "Tc", "Xarg d", "L${", "Te}", "T$x", "T$"]
        );
        assert!(lex_text("${a").is_err());
        assert!(wildcard("*.xacro", "a.urdf.xacro"));
        assert!(!wildcard("a?.xacro", "a.xacro"));
    }
}
