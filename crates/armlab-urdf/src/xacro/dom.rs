//! The XML tree the expander works on: elements with qualified names as written
//! (`xacro:if`, `link`, `gazebo:plugin`), attributes and text, each with its source position.

use crate::pos::{LineIndex, Pos};
use roxmltree::{Document, Node as XNode, ParsingOptions};
use std::collections::BTreeMap;
use std::rc::Rc;

/// Where a node comes from: a file (index into the expander's file table) and a position, plus
/// the macro-call / include context it was produced in (index into the context table; 0 at the
/// top level).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(crate) struct Src {
    pub file: u32,
    pub pos: Pos,
    pub ctx: u32,
}

/// An attribute: qualified name, value, position of its name.
#[derive(Debug, Clone)]
pub(crate) struct Attr {
    pub name: String,
    pub value: String,
    pub pos: Pos,
}

/// An element.
#[derive(Debug, Clone)]
pub(crate) struct Elem {
    pub name: String,
    pub attrs: Vec<Attr>,
    pub children: Vec<Node>,
    pub src: Src,
}

impl Elem {
    pub(crate) fn attr(&self, name: &str) -> Option<&Attr> {
        self.attrs.iter().find(|a| a.name == name)
    }

    /// The local name of a `xacro:` element, `None` for other elements.
    pub(crate) fn xacro_tag(&self) -> Option<&str> {
        self.name.strip_prefix("xacro:")
    }
}

/// A child node.
#[derive(Debug, Clone)]
pub(crate) enum Node {
    Elem(Rc<Elem>),
    Text(Rc<str>, Src),
}

/// A parsed document: its root element and the namespace prefixes it declares (other than
/// xacro's).
pub(crate) struct Doc {
    pub root: Rc<Elem>,
    pub namespaces: BTreeMap<String, String>,
    /// Every prefix the root element has in scope (used or not), other than xacro's: those a
    /// name made by `xacro:element` or `xacro:attribute` may use.
    pub declared: BTreeMap<String, String>,
}

/// A namespace URI is xacro's when it names xacro (`http://www.ros.org/wiki/xacro` and its
/// variants).
pub(crate) fn is_xacro_uri(uri: &str) -> bool {
    uri.contains("xacro")
}

/// Parses `text` (file index `file`). XML errors come back as `(position, message)`.
pub(crate) fn parse_doc(text: &str, file: u32) -> Result<Doc, (Pos, String)> {
    let lines = LineIndex::new(text);
    // The URDF importer's scan before the XML parser (nesting depth at most
    // `parse::MAX_DEPTH`, entity expansion): roxmltree and `convert` below recurse once per
    // level (20,000 nested elements overflowed the stack).
    crate::parse::precheck(text, "", &lines).map_err(|e| (e.pos(), e.kind().to_string()))?;
    let opts = ParsingOptions {
        allow_dtd: true,
        nodes_limit: 50_000_000,
    };
    let doc = Document::parse_with_options(text, opts).map_err(|e| {
        let p = e.pos();
        let msg = match &e {
            roxmltree::Error::UnknownNamespace(prefix, _) if prefix == "xacro" => {
                "the 'xacro:' prefix is used but not declared: add xmlns:xacro=\"http://www.ros.org/wiki/xacro\" to the root element".to_string()
            }
            _ => format!("not well-formed XML: {e}"),
        };
        (
            Pos {
                line: p.row,
                column: p.col,
            },
            msg,
        )
    })?;
    let mut namespaces = BTreeMap::new();
    let root = convert(doc.root_element(), file, &lines, &mut namespaces);
    let declared = doc
        .root_element()
        .namespaces()
        .filter_map(|ns| Some((ns.name()?.to_string(), ns.uri().to_string())))
        .filter(|(_, u)| !is_xacro_uri(u))
        .collect();
    Ok(Doc {
        root: Rc::new(root),
        namespaces,
        declared,
    })
}

fn qualified(
    n: XNode,
    uri: Option<&str>,
    local: &str,
    namespaces: &mut BTreeMap<String, String>,
) -> String {
    match uri {
        None => local.to_string(),
        Some(u) if is_xacro_uri(u) => format!("xacro:{local}"),
        Some(u) => match n.lookup_prefix(u) {
            Some(p) => {
                namespaces.insert(p.to_string(), u.to_string());
                format!("{p}:{local}")
            }
            None => local.to_string(),
        },
    }
}

/// Whether element `n` is written as `prefix:name` in its source.
fn written_with_prefix(n: XNode) -> bool {
    let text = n.document().input_text();
    text.get(n.range().start + 1..)
        .and_then(|t| {
            t.split(|c: char| c.is_whitespace() || c == '>' || c == '/')
                .next()
        })
        .is_some_and(|qname| qname.contains(':'))
}

fn convert(
    n: XNode,
    file: u32,
    lines: &LineIndex,
    namespaces: &mut BTreeMap<String, String>,
) -> Elem {
    let tag = n.tag_name();
    // An unprefixed name is never xacro's, even where the default namespace (`xmlns="..."`)
    // is a xacro URI: xacro itself reads the prefix (found by the xacro fuzz target: the root
    // became `<xacro:robot>` in an output that no longer declared the prefix).
    let uri = tag
        .namespace()
        .filter(|u| !is_xacro_uri(u) || written_with_prefix(n));
    let name = qualified(n, uri, tag.name(), namespaces);
    let src = Src {
        file,
        pos: lines.pos(n.range().start),
        ctx: 0,
    };
    let attrs = n
        .attributes()
        .map(|a| Attr {
            name: qualified(n, a.namespace(), a.name(), namespaces),
            value: a.value().to_string(),
            pos: lines.pos(a.range_qname().start),
        })
        .collect();
    let mut children = Vec::new();
    // Adjacent text pieces (text and CDATA, and text split by comments) are merged into one
    // buffer, copied once when the run ends (`format!("{prev}{t}")` on every piece was
    // quadratic: 40,000 lines of `xxx<!---->` took 42 s).
    let mut pending: Option<(String, Src)> = None;
    let flush = |pending: &mut Option<(String, Src)>, children: &mut Vec<Node>| {
        if let Some((t, src)) = pending.take() {
            children.push(Node::Text(Rc::from(t), src));
        }
    };
    for c in n.children() {
        if c.is_element() {
            flush(&mut pending, &mut children);
            children.push(Node::Elem(Rc::new(convert(c, file, lines, namespaces))));
        } else if c.is_text() {
            let t = c.text().unwrap_or("");
            match &mut pending {
                Some((buf, _)) => buf.push_str(t),
                None => {
                    let src = Src {
                        file,
                        pos: lines.pos(c.range().start),
                        ctx: 0,
                    };
                    pending = Some((t.to_string(), src));
                }
            }
        }
    }
    flush(&mut pending, &mut children);
    Elem {
        name,
        attrs,
        children,
        src,
    }
}
