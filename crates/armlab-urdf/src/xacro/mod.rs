//! xacro expansion without ROS: `.xacro` / `.urdf.xacro` files expanded in-process to URDF,
//! following ROS's `xacro` 2.x (the PyPI `xacro` package).
//!
//! Supported: properties (lazy, `default`, `remove`, `scope="parent|global"`,
//! `lazy_eval="false"`) and property blocks; macros with plain, default (`p:=1`), forwarded
//! (`p:=^`, `p:=^|1`) and block (`*b`, `**b`) parameters, `xacro:call`, nested and namespaced
//! macros; `xacro:include` (relative, absolute, `$(find pkg)/..`, `package://pkg/..`, globs,
//! `ns=".."`, `optional`); `xacro:if` / `xacro:unless`; `xacro:arg`; `xacro:insert_block`;
//! `xacro:element` and `xacro:attribute`; `${..}` expressions (a bounded subset of Python, listed in
//! docs/urdf.md), `$$` escapes; substitutions `$(arg)`, `$(find)`,
//! `$(env)`, `$(optenv)`, `$(dirname)`, `$(cwd)`, `$(eval)`; `load_yaml` with unit tags.
//!
//! Errors name the xacro file, line and column, the element, and the macro calls and includes
//! that led there. The expansion is bounded by [`Limits`]: no input makes it run for minutes or
//! use gigabytes.
//!
//! Packages (`$(find NAME)`, `package://NAME/..`) are found, in this order, among the packages
//! named in [`SearchPath::packages`] (`--package NAME=DIR`), the file's own package (the nearest
//! ancestor directory with a `package.xml`), and along [`SearchPath::dirs`]
//! (`ROS_PACKAGE_PATH`). Files are read only from those directories and the top file's own
//! directory (all reads go through one function, `files.rs`'s `Access::read`, so that a
//! file-access policy can hook in).
//!
//! ```
//! use armlab_urdf::xacro::{expand_str, XacroOptions};
//! use armlab_urdf::SearchPath;
//! let text = r#"<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">
//!   <xacro:property name="len" value="0.5"/>
//!   <xacro:macro name="link" params="name">
//!     <link name="${name}"/>
//!   </xacro:macro>
//!   <xacro:link name="base"/>
//!   <xacro:link name="arm"/>
//!   <joint name="j" type="continuous">
//!     <parent link="base"/><child link="arm"/><origin xyz="0 0 ${len * 2}"/>
//!   </joint>
//! </robot>"#;
//! let exp = expand_str(text, "r.urdf.xacro", &SearchPath::new(), &XacroOptions::default()).unwrap();
//! assert!(exp.urdf.contains(r#"xyz="0 0 1.0""#));
//! ```

mod dom;
pub(crate) mod error;
mod expand;
mod expr;
mod files;
mod limits;
mod model;
mod scope;
mod value;
mod yaml;

pub use error::XacroErrorKind;
pub use limits::{Limits, EXPANSION_STACK_BYTES, MAX_NESTING};

use crate::error::{ErrorKind, Pos, UrdfError, Warning};
use crate::resolve::{own_package, SearchPath};
use dom::{Elem, Node, Src};
use error::XacroError;
use expand::Expander;
use files::Access;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Runs `f` on a thread with [`EXPANSION_STACK_BYTES`] of stack.
fn on_expansion_stack<T: Send>(
    f: impl FnOnce() -> Result<T, UrdfError> + Send,
) -> Result<T, UrdfError> {
    std::thread::scope(|s| {
        match std::thread::Builder::new()
            .name("xacro".into())
            .stack_size(EXPANSION_STACK_BYTES)
            .spawn_scoped(s, f)
        {
            Ok(h) => h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)),
            Err(e) => Err(UrdfError::new(
                "<xacro>",
                Pos::default(),
                "",
                ErrorKind::Expand(XacroErrorKind::Invalid(format!(
                    "cannot start the expansion's thread: {e}"
                ))),
            )),
        }
    })
}

/// Options of an expansion.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct XacroOptions {
    /// Values of `$(arg NAME)` (`--xacro-arg NAME=VALUE`); they override `xacro:arg` defaults.
    pub args: BTreeMap<String, String>,
    /// The bounds.
    pub limits: Limits,
}

/// The result of an expansion: URDF text, and where each of its lines comes from.
#[derive(Debug, Clone)]
pub struct Expanded {
    /// The URDF: one element start tag or attribute per line (so that each line maps back to
    /// one place in the xacro sources).
    pub urdf: String,
    /// Every file read (the top file first), as real paths.
    pub files: Vec<PathBuf>,
    /// Warnings of the expansion (an include that matched no files, `xacro.warning(..)`).
    pub warnings: Vec<Warning>,
    names: Vec<String>,
    origins: Vec<Src>,
    ctxs: Vec<(u32, expand::Frame)>,
}

/// Whether a path names a xacro file: it ends in `.xacro` (`robot.urdf.xacro`, `arm.xacro`).
pub fn is_xacro_path(path: impl AsRef<Path>) -> bool {
    path.as_ref()
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("xacro"))
}

impl Expanded {
    fn context(&self, ctx: u32) -> String {
        expand::describe(&self.ctxs, &self.names, ctx)
    }

    /// The source of line `line` of [`Expanded::urdf`]: file, position, context.
    pub fn source_of(&self, line: u32) -> Option<(String, Pos, String)> {
        let o = self.origins.get((line as usize).checked_sub(1)?)?;
        Some((
            self.names[o.file as usize].clone(),
            o.pos,
            self.context(o.ctx),
        ))
    }

    /// Moves an importer error from the expanded text to the xacro source.
    pub(crate) fn relocate(&self, e: UrdfError) -> UrdfError {
        let Some((file, pos, ctx)) = self.source_of(e.line()) else {
            return e;
        };
        let mut e = e.relocated(&file, pos).with_context(ctx);
        let map = |l: &mut u32| {
            if let Some((_, p, _)) = self.source_of(*l) {
                *l = p.line;
            }
        };
        match e.kind_mut() {
            ErrorKind::Duplicate { first_line, .. } | ErrorKind::TwoParents { first_line, .. } => {
                map(first_line)
            }
            _ => {}
        }
        e
    }

    /// Moves importer warnings from the expanded text to the xacro source.
    pub(crate) fn relocate_warning(&self, w: &mut Warning, top: &str) {
        if let Some((file, pos, _)) = self.source_of(w.pos.line) {
            w.pos = pos;
            if file != top {
                w.file = Some(file);
            }
        }
    }
}

fn to_urdf_error(exp: &Expander, e: XacroError) -> UrdfError {
    let file = exp
        .files
        .get(e.file as usize)
        .map_or_else(|| "<xacro>".to_string(), |f| f.0.clone());
    let names: Vec<String> = exp.files.iter().map(|f| f.0.clone()).collect();
    let context = expand::describe(&exp.ctxs, &names, e.ctx);
    let element = e.element.clone();
    UrdfError::new(&file, e.pos, element, ErrorKind::Expand(e.kind)).with_context(context)
}

fn escape(s: &str, out: &mut String, attr: bool) {
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' if attr => out.push_str("&quot;"),
            '\n' => out.push_str("&#10;"),
            '\r' => out.push_str("&#13;"),
            '\t' if attr => out.push_str("&#9;"),
            c => out.push(c),
        }
    }
}

struct Writer {
    out: String,
    origins: Vec<Src>,
}

impl Writer {
    fn newline(&mut self, o: Src) {
        self.out.push('\n');
        self.origins.push(o);
    }

    fn elem(&mut self, e: &Elem, namespaces: &BTreeMap<String, String>) {
        self.out.push('<');
        self.out.push_str(&e.name);
        for (p, u) in namespaces {
            self.newline(e.src);
            self.out.push_str(&format!(" xmlns:{p}=\""));
            escape(u, &mut self.out, true);
            self.out.push('"');
        }
        for a in &e.attrs {
            self.newline(Src {
                file: e.src.file,
                pos: a.pos,
                ctx: e.src.ctx,
            });
            self.out.push(' ');
            self.out.push_str(&a.name);
            self.out.push_str("=\"");
            escape(&a.value, &mut self.out, true);
            self.out.push('"');
        }
        if e.children.is_empty() {
            self.out.push_str("/>");
            return;
        }
        self.out.push('>');
        let none = BTreeMap::new();
        for c in &e.children {
            match c {
                Node::Elem(c) => {
                    self.newline(c.src);
                    self.elem(c, &none);
                }
                Node::Text(t, _) => escape(t, &mut self.out, false),
            }
        }
        self.newline(e.src);
        self.out.push_str("</");
        self.out.push_str(&e.name);
        self.out.push('>');
    }
}

fn finish(mut ex: Expander, root: Elem) -> Expanded {
    let ns: BTreeMap<String, String> = ex
        .namespaces
        .iter()
        .filter(|(_, u)| !expand::xacro_uri(u))
        .map(|(p, u)| (p.clone(), u.clone()))
        .collect();
    let mut w = Writer {
        out: String::new(),
        origins: vec![root.src],
    };
    w.elem(&root, &ns);
    w.out.push('\n');
    Expanded {
        urdf: w.out,
        files: ex.files.iter().map(|f| f.1.clone()).collect(),
        warnings: std::mem::take(&mut ex.warnings),
        names: ex.files.iter().map(|f| f.0.clone()).collect(),
        origins: w.origins,
        ctxs: std::mem::take(&mut ex.ctxs),
    }
}

/// The search path with the file's own package added (after the packages named explicitly).
pub(crate) fn with_own_package(search: &SearchPath, file: &Path) -> SearchPath {
    let mut s = search.clone();
    if let Some((name, dir)) = own_package(file) {
        s.packages.push((name, dir));
    }
    if s.base_dir.is_none() {
        s.base_dir = file.parent().map(Path::to_path_buf);
    }
    s
}

/// The search path [`expand_file`] uses for `file`: `search` plus the file's own package (the
/// nearest ancestor directory with a `package.xml`), and the file's directory as the base.
pub fn with_own_package_of(search: &SearchPath, file: impl AsRef<Path>) -> SearchPath {
    with_own_package(search, file.as_ref())
}

fn roots(search: &SearchPath, extra: Option<&Path>) -> Vec<PathBuf> {
    let mut r: Vec<PathBuf> = Vec::new();
    if let Some(e) = extra {
        r.push(e.to_path_buf());
    }
    r.extend(search.base_dir.iter().cloned());
    r.extend(search.packages.iter().map(|(_, d)| d.clone()));
    r.extend(search.dirs.iter().cloned());
    r
}

/// Expands the xacro file at `path`. `search` gives the packages (`--package`) and the
/// `ROS_PACKAGE_PATH` directories; the file's own package is added.
pub fn expand_file(
    path: impl AsRef<Path>,
    search: &SearchPath,
    opts: &XacroOptions,
) -> Result<Expanded, UrdfError> {
    let path = path.as_ref();
    on_expansion_stack(|| expand_file_here(path, search, opts))
}

fn expand_file_here(
    path: &Path,
    search: &SearchPath,
    opts: &XacroOptions,
) -> Result<Expanded, UrdfError> {
    let display = path.display().to_string();
    let search = with_own_package(search, path);
    let dir = path.parent().map(|p| {
        if p.as_os_str().is_empty() {
            Path::new(".")
        } else {
            p
        }
    });
    let access = Access::new(
        roots(&search, dir).iter().map(PathBuf::as_path),
        opts.limits.max_file_bytes,
    );
    let mut ex = Expander::new(&opts.limits, &search, access, opts.args.clone());
    let (top, doc) = ex.load(&display, path).map_err(|k| {
        let (pos, kind) = split_xml(k);
        UrdfError::new(&display, pos, "", ErrorKind::Expand(kind))
    })?;
    let root = ex.run(top, &doc).map_err(|e| to_urdf_error(&ex, e))?;
    Ok(finish(ex, root))
}

/// Expands xacro text; `name` names it in errors. Includes and YAML files resolve against
/// `search.base_dir` (the current directory when `None`), which with the search path's packages
/// and directories is where files may be read from.
pub fn expand_str(
    text: &str,
    name: &str,
    search: &SearchPath,
    opts: &XacroOptions,
) -> Result<Expanded, UrdfError> {
    on_expansion_stack(|| expand_str_here(text, name, search, opts))
}

fn expand_str_here(
    text: &str,
    name: &str,
    search: &SearchPath,
    opts: &XacroOptions,
) -> Result<Expanded, UrdfError> {
    let base = search
        .base_dir
        .clone()
        .unwrap_or_else(|| PathBuf::from("."));
    let access = Access::new(
        roots(search, Some(&base)).iter().map(PathBuf::as_path),
        opts.limits.max_file_bytes,
    );
    let mut ex = Expander::new(&opts.limits, search, access, opts.args.clone());
    if text.len() as u64 > opts.limits.max_file_bytes {
        return Err(UrdfError::new(
            name,
            Pos::default(),
            "",
            ErrorKind::Expand(XacroErrorKind::Limit {
                what: "the size of the xacro text (bytes)",
                limit: opts.limits.max_file_bytes as usize,
            }),
        ));
    }
    ex.files.push((name.to_string(), base.join(name)));
    let doc = dom::parse_doc(text, 0).map_err(|(pos, msg)| {
        UrdfError::new(name, pos, "", ErrorKind::Expand(XacroErrorKind::Xml(msg)))
    })?;
    let root = ex.run(0, &doc).map_err(|e| to_urdf_error(&ex, e))?;
    Ok(finish(ex, root))
}

/// Reads YAML text as `load_yaml` does (one document, collections nested at most 64 deep,
/// 64-bit integers, xacro's unit tags) and gives the value as Python's `str()` prints it, or
/// the one-line reason it is refused (also a value whose printed form would pass 16 MiB, such
/// as an alias bomb). For tools and the `yaml` fuzz target.
///
/// ```
/// let v = armlab_urdf::xacro::yaml_to_python_str("a: [1, x, !degrees 180]").unwrap();
/// assert_eq!(v, "{'a': [1, 'x', 3.141592653589793]}");
/// ```
pub fn yaml_to_python_str(text: &str) -> Result<String, String> {
    let v = yaml::load(text)?;
    let mut visited = 0;
    match v.printed_len(false, expr::MAX_LEN, &mut visited) {
        Some(_) => Ok(v.to_py_str()),
        None => Err(format!(
            "the value prints in more than {} bytes",
            expr::MAX_LEN
        )),
    }
}

/// An XML error message of the form `FILE:LINE:COL: MESSAGE` split into its position.
fn split_xml(k: XacroErrorKind) -> (Pos, XacroErrorKind) {
    if let XacroErrorKind::Xml(m) = &k {
        let mut it = m.splitn(4, ':');
        let (_, l, c, rest) = (it.next(), it.next(), it.next(), it.next());
        if let (Some(Ok(line)), Some(Ok(column)), Some(rest)) =
            (l.map(str::parse), c.map(|c| c.trim().parse()), rest)
        {
            return (
                Pos { line, column },
                XacroErrorKind::Xml(rest.trim().to_string()),
            );
        }
    }
    (Pos::default(), k)
}

#[cfg(test)]
mod tests;
