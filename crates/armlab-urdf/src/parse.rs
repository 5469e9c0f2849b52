//! XML text to the faithful description ([`crate::desc`]), with positions.
//!
//! Checks made here are the ones a single element can answer: required attributes and elements,
//! numbers, a zero axis, lower above upper, xacro constructs. Checks that need the whole robot
//! (names, parents, roots, cycles) are in [`crate::validate`].
//!
//! # Limits
//!
//! Work and memory are bounded before and while the XML is parsed; each limit is refused with
//! an [`ErrorKind::Limit`] naming it:
//!
//! | limit | value | checked |
//! |---|---|---|
//! | file size | [`MAX_URDF_BYTES`] (64 MiB) | [`crate::import_file`], before reading (regular files only) |
//! | element nesting depth | [`MAX_DEPTH`] (256) | by a scan of the text before the XML parser (which recurses per level) runs |
//! | XML nodes (elements, texts, comments) | [`MAX_NODES`] (2,000,000) | by the XML parser |
//! | entity expansion | [`MAX_ENTITY_EXPANSION`] (1 MiB of replacement text in all) | from the DTD, before the XML parser runs; an entity value may not contain markup (`<`) |
//! | warnings of one kind (unknown elements) | [`MAX_SAME_WARNINGS`] (100), then one summary | while reading |

use crate::desc::*;
use crate::error::{ErrorKind, Pos, Result, UrdfError, Warning};
use crate::pos::LineIndex;
use roxmltree::{Document, Node, ParsingOptions};

const XACRO_NS_HINT: &str = "xacro";

/// Largest URDF file [`crate::import_file`] reads, bytes (64 MiB; the Mover6's is 9 KB, a
/// 100,000-link chain about 30 MB).
pub const MAX_URDF_BYTES: u64 = 64 << 20;

/// Deepest element nesting accepted (a URDF needs 5 levels; xacro output the same).
pub const MAX_DEPTH: usize = 256;

/// Most XML nodes (elements, text runs, comments, processing instructions) in one document.
pub const MAX_NODES: u32 = 2_000_000;

/// Most replacement text all entity references of a document may expand to, bytes (1 MiB).
pub const MAX_ENTITY_EXPANSION: u64 = 1 << 20;

/// Most warnings of one kind (an unknown element in `<robot>`) listed one by one; the rest
/// are counted in one last warning.
pub const MAX_SAME_WARNINGS: usize = 100;

/// Finds the end of `pat` searched from `from`: the index just past it, or `None`.
fn find_from(b: &[u8], from: usize, pat: &[u8]) -> Option<usize> {
    b.get(from..)?
        .windows(pat.len())
        .position(|w| w == pat)
        .map(|k| from + k + pat.len())
}

/// The index just past the `>` closing a tag or declaration that starts at `from`, skipping
/// quoted values (and, with `brackets`, a `[...]` internal subset). `None` if unterminated.
fn tag_end(b: &[u8], from: usize, brackets: bool) -> Option<usize> {
    let mut i = from;
    let mut quote = 0u8;
    let mut depth = 0usize;
    while i < b.len() {
        let c = b[i];
        if quote != 0 {
            if c == quote {
                quote = 0;
            }
        } else {
            match c {
                b'"' | b'\'' => quote = c,
                b'[' if brackets => depth += 1,
                b']' if brackets => depth = depth.saturating_sub(1),
                b'<' if brackets && depth > 0 && b[i..].starts_with(b"<!--") => {
                    i = find_from(b, i + 4, b"-->")?;
                    continue;
                }
                b'>' if depth == 0 => return Some(i + 1),
                _ => {}
            }
        }
        i += 1;
    }
    None
}

/// The general entities a DTD internal subset declares: name and literal value.
fn dtd_entities(dtd: &str) -> Vec<(&str, &str)> {
    let mut out = Vec::new();
    let mut rest = dtd;
    while let Some(k) = rest.find("<!ENTITY") {
        rest = &rest[k + 8..];
        let t = rest.trim_start();
        if t.starts_with('%') {
            continue; // parameter entities are not expanded in content
        }
        let name_end = t
            .find(|c: char| c.is_whitespace() || c == '"' || c == '\'' || c == '>')
            .unwrap_or(t.len());
        let name = &t[..name_end];
        let after = t[name_end..].trim_start();
        let Some(q) = after.chars().next().filter(|c| *c == '"' || *c == '\'') else {
            continue; // SYSTEM / PUBLIC: external, refused by the XML parser
        };
        let body = &after[1..];
        let value = body.find(q).map_or(body, |e| &body[..e]);
        out.push((name, value));
    }
    out
}

/// The `&name;` references in `text`, by entity index (predefined and character references
/// are not counted).
fn count_refs(text: &str, names: &std::collections::HashMap<&str, usize>, counts: &mut [u64]) {
    let mut rest = text;
    while let Some(k) = rest.find('&') {
        rest = &rest[k + 1..];
        if let Some(e) = rest.find(';') {
            if let Some(&i) = names.get(&rest[..e]) {
                counts[i] = counts[i].saturating_add(1);
            }
        }
    }
}

/// Checks, before the XML parser runs, the nesting depth ([`MAX_DEPTH`]) and the entity
/// expansion ([`MAX_ENTITY_EXPANSION`]): a scan that skips comments, CDATA, processing
/// instructions, quoted attribute values and the DOCTYPE. It only bounds what the parser will
/// do; malformed text is left to the parser to report.
pub(crate) fn precheck(text: &str, file: &str, lines: &LineIndex) -> Result<()> {
    let b = text.as_bytes();
    let mut depth = 0usize;
    let mut i = 0usize;
    let mut dtd: Option<&str> = None;
    let mut body_start = 0usize;
    while let Some(k) = b[i..].iter().position(|&c| c == b'<') {
        let s = i + k;
        let rest = &b[s..];
        let end = if rest.starts_with(b"<!--") {
            find_from(b, s + 4, b"-->")
        } else if rest.starts_with(b"<![CDATA[") {
            find_from(b, s + 9, b"]]>")
        } else if rest.starts_with(b"<?") {
            find_from(b, s + 2, b"?>")
        } else if rest.starts_with(b"<!DOCTYPE") {
            let e = tag_end(b, s + 9, true);
            if let Some(e) = e {
                dtd = Some(&text[s..e]);
                body_start = e;
            }
            e
        } else if rest.starts_with(b"</") {
            depth = depth.saturating_sub(1);
            tag_end(b, s + 2, false)
        } else {
            let e = tag_end(b, s + 1, false);
            if let Some(e) = e {
                if b[e - 2] != b'/' {
                    depth += 1;
                    if depth > MAX_DEPTH {
                        return Err(UrdfError::new(
                            file,
                            lines.pos(s),
                            "",
                            ErrorKind::Limit {
                                what: "element nesting depth".into(),
                                limit: MAX_DEPTH as u64,
                            },
                        ));
                    }
                }
            }
            e
        };
        match end {
            Some(e) => i = e,
            None => break,
        }
    }
    let Some(dtd) = dtd else {
        return Ok(());
    };
    let ents = dtd_entities(dtd);
    if ents.is_empty() {
        return Ok(());
    }
    let dtd_pos = lines.pos(text.find("<!DOCTYPE").unwrap_or(0));
    let limit_err = |what: String| {
        UrdfError::new(
            file,
            dtd_pos,
            "",
            ErrorKind::Limit {
                what,
                limit: MAX_ENTITY_EXPANSION,
            },
        )
    };
    let names: std::collections::HashMap<&str, usize> =
        ents.iter().enumerate().map(|(i, (n, _))| (*n, i)).collect();
    if let Some((name, _)) = ents.iter().find(|(_, v)| v.contains('<')) {
        return Err(UrdfError::new(
            file,
            dtd_pos,
            "",
            ErrorKind::Xml(format!(
                "entity '{name}' holds markup ('<'), which armlab's importer does not expand"
            )),
        ));
    }
    // expanded[i]: bytes entity i expands to, its references expanded (a cycle counts as
    // over the limit; the XML parser refuses loops too).
    let n = ents.len();
    let mut expanded: Vec<Option<u64>> = vec![None; n];
    let mut refs: Vec<Vec<u64>> = Vec::with_capacity(n);
    for (_, v) in &ents {
        let mut c = vec![0u64; n];
        count_refs(v, &names, &mut c);
        refs.push(c);
    }
    fn size(
        i: usize,
        ents: &[(&str, &str)],
        refs: &[Vec<u64>],
        expanded: &mut [Option<u64>],
        visiting: &mut Vec<bool>,
    ) -> u64 {
        if let Some(x) = expanded[i] {
            return x;
        }
        if visiting[i] {
            return u64::MAX;
        }
        visiting[i] = true;
        // The value's own text, each reference `&name;` replaced by what it expands to.
        let mut total = ents[i].1.len() as u64;
        for (j, &c) in refs[i].iter().enumerate() {
            if c > 0 {
                let sj = size(j, ents, refs, expanded, visiting);
                let written = (ents[j].0.len() as u64 + 2).saturating_mul(c);
                total = total
                    .saturating_sub(written)
                    .saturating_add(sj.saturating_mul(c));
            }
        }
        visiting[i] = false;
        expanded[i] = Some(total);
        total
    }
    let mut visiting = vec![false; n];
    let mut top = vec![0u64; n];
    count_refs(&text[body_start..], &names, &mut top);
    let mut total = 0u64;
    for (i, &c) in top.iter().enumerate() {
        if c > 0 {
            let si = size(i, &ents, &refs, &mut expanded, &mut visiting);
            total = total.saturating_add(si.saturating_mul(c));
        }
    }
    if total > MAX_ENTITY_EXPANSION {
        let what = if total == u64::MAX {
            "entity expansion (unbounded)".to_string()
        } else {
            format!("entity expansion {total} bytes")
        };
        return Err(limit_err(what));
    }
    Ok(())
}

struct Parser<'a> {
    file: &'a str,
    lines: LineIndex<'a>,
    warnings: Vec<Warning>,
}

type N<'a, 'i> = Node<'a, 'i>;

impl<'t> Parser<'t> {
    fn npos(&self, n: N) -> Pos {
        self.lines.pos(n.range().start)
    }

    fn tag(n: N) -> String {
        n.tag_name().name().to_string()
    }

    fn err(&self, n: N, kind: ErrorKind) -> UrdfError {
        UrdfError::new(self.file, self.npos(n), Self::tag(n), kind)
    }

    fn attr_pos(&self, n: N, name: &str) -> Pos {
        n.attributes()
            .find(|a| a.name() == name && a.namespace().is_none())
            .map_or_else(|| self.npos(n), |a| self.lines.pos(a.range_qname().start))
    }

    fn attr_err(&self, n: N, name: &str, kind: ErrorKind) -> UrdfError {
        UrdfError::new(self.file, self.attr_pos(n, name), Self::tag(n), kind)
    }

    fn warn(&mut self, n: N, message: String) {
        self.warnings.push(Warning {
            file: None,
            pos: self.npos(n),
            element: Self::tag(n),
            message,
        });
    }

    fn req<'n>(&self, n: N<'n, '_>, name: &'static str) -> Result<&'n str> {
        n.attribute(name)
            .ok_or_else(|| self.err(n, ErrorKind::MissingAttribute(name)))
    }

    fn numbers<const K: usize>(
        &self,
        n: N,
        name: &'static str,
        expected: &'static str,
        allow_inf: bool,
    ) -> Result<Option<[f64; K]>> {
        let Some(text) = n.attribute(name) else {
            return Ok(None);
        };
        let bad = || {
            self.attr_err(
                n,
                name,
                ErrorKind::NotANumber {
                    attribute: name,
                    value: text.to_string(),
                    expected,
                },
            )
        };
        let mut out = [0.0; K];
        let mut it = text.split_ascii_whitespace();
        for slot in out.iter_mut() {
            let item = it.next().ok_or_else(bad)?;
            let v: f64 = item.parse().map_err(|_| bad())?;
            if v.is_nan() || (!allow_inf && v.is_infinite()) {
                return Err(self.attr_err(
                    n,
                    name,
                    ErrorKind::BadValue {
                        attribute: name,
                        value: v,
                        reason: "is not finite",
                    },
                ));
            }
            *slot = v;
        }
        if it.next().is_some() {
            return Err(bad());
        }
        Ok(Some(out))
    }

    fn num(&self, n: N, name: &'static str) -> Result<Option<f64>> {
        Ok(self.numbers::<1>(n, name, "a number", false)?.map(|v| v[0]))
    }

    fn num_inf(&self, n: N, name: &'static str) -> Result<Option<f64>> {
        Ok(self.numbers::<1>(n, name, "a number", true)?.map(|v| v[0]))
    }

    fn req_num(&self, n: N, name: &'static str) -> Result<f64> {
        self.req(n, name)?;
        Ok(self.num(n, name)?.expect("present"))
    }

    fn vec3(&self, n: N, name: &'static str) -> Result<Option<[f64; 3]>> {
        self.numbers::<3>(n, name, "3 numbers", false)
    }

    fn positive(&self, n: N, name: &'static str, v: f64) -> Result<f64> {
        if v > 0.0 {
            Ok(v)
        } else {
            Err(self.attr_err(
                n,
                name,
                ErrorKind::BadValue {
                    attribute: name,
                    value: v,
                    reason: "must be positive",
                },
            ))
        }
    }

    fn origin(&self, parent: N) -> Result<Origin> {
        match child(parent, "origin") {
            None => Ok(Origin::default()),
            Some(o) => Ok(Origin {
                xyz: self.vec3(o, "xyz")?.unwrap_or([0.0; 3]),
                rpy: self.vec3(o, "rpy")?.unwrap_or([0.0; 3]),
            }),
        }
    }

    fn material(&mut self, m: N) -> Result<MaterialDesc> {
        let rgba = match child(m, "color") {
            None => None,
            Some(c) => {
                self.req(c, "rgba")?;
                self.numbers::<4>(c, "rgba", "4 numbers", false)?
            }
        };
        // A `<texture/>` without a file name says nothing; urdfdom accepts it, so it is a
        // warning here, not an error.
        let texture = match child(m, "texture") {
            None => None,
            Some(t) => match t.attribute("filename") {
                Some(f) => Some(f.to_string()),
                None => {
                    self.warn(t, "<texture> without 'filename' is ignored".into());
                    None
                }
            },
        };
        Ok(MaterialDesc {
            pos: self.npos(m),
            name: m.attribute("name").unwrap_or("").to_string(),
            rgba,
            texture,
        })
    }

    fn geometry(&self, g: N) -> Result<GeometryDesc> {
        let Some(shape) = g.children().find(|c| c.is_element()) else {
            return Err(self.err(
                g,
                ErrorKind::MissingElement("box, cylinder, sphere or mesh"),
            ));
        };
        Ok(match shape.tag_name().name() {
            "box" => {
                self.req(shape, "size")?;
                let size = self.vec3(shape, "size")?.expect("present");
                for s in size {
                    self.positive(shape, "size", s)?;
                }
                GeometryDesc::Box { size }
            }
            "cylinder" => GeometryDesc::Cylinder {
                radius: self.positive(shape, "radius", self.req_num(shape, "radius")?)?,
                length: self.positive(shape, "length", self.req_num(shape, "length")?)?,
            },
            "sphere" => GeometryDesc::Sphere {
                radius: self.positive(shape, "radius", self.req_num(shape, "radius")?)?,
            },
            "mesh" => GeometryDesc::Mesh {
                filename: self.req(shape, "filename")?.to_string(),
                scale: self.vec3(shape, "scale")?,
            },
            other => {
                return Err(self.err(
                    shape,
                    ErrorKind::Core(format!(
                        "unknown geometry <{other}> (URDF has box, cylinder, sphere, mesh)"
                    )),
                ))
            }
        })
    }

    fn visual(&mut self, v: N, with_material: bool) -> Result<Visual> {
        let g = child(v, "geometry")
            .ok_or_else(|| self.err(v, ErrorKind::MissingElement("geometry")))?;
        let material = match (with_material, child(v, "material")) {
            (true, Some(m)) => Some(self.material(m)?),
            _ => None,
        };
        Ok(Visual {
            pos: self.npos(v),
            name: v.attribute("name").map(str::to_string),
            origin: self.origin(v)?,
            geometry: self.geometry(g)?,
            material,
        })
    }

    fn link(&mut self, l: N) -> Result<Link> {
        let name = self.req(l, "name")?.to_string();
        let mut inertial = None;
        let mut visuals = Vec::new();
        let mut collisions = Vec::new();
        for c in l.children().filter(|c| c.is_element()) {
            match c.tag_name().name() {
                "inertial" => {
                    if inertial.is_some() {
                        self.warn(
                            c,
                            format!("link '{name}' has a second <inertial>; it is ignored"),
                        );
                        continue;
                    }
                    let m = child(c, "mass")
                        .ok_or_else(|| self.err(c, ErrorKind::MissingElement("mass")))?;
                    let mass = self.req_num(m, "value")?;
                    if mass < 0.0 {
                        return Err(self.attr_err(
                            m,
                            "value",
                            ErrorKind::BadValue {
                                attribute: "value",
                                value: mass,
                                reason: "is a negative mass",
                            },
                        ));
                    }
                    let i = child(c, "inertia")
                        .ok_or_else(|| self.err(c, ErrorKind::MissingElement("inertia")))?;
                    let mut inertia = [0.0; 6];
                    for (k, a) in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]
                        .into_iter()
                        .enumerate()
                    {
                        inertia[k] = self.req_num(i, a)?;
                    }
                    inertial = Some(Inertial {
                        pos: self.npos(c),
                        origin: self.origin(c)?,
                        mass,
                        inertia,
                    });
                }
                "visual" => visuals.push(self.visual(c, true)?),
                "collision" => collisions.push(self.visual(c, false)?),
                _ => {}
            }
        }
        Ok(Link {
            name,
            pos: self.npos(l),
            inertial,
            visuals,
            collisions,
        })
    }

    fn joint(&mut self, j: N) -> Result<JointDesc> {
        let name = self.req(j, "name")?.to_string();
        let ty = self.req(j, "type")?;
        let kind = JointKind::parse(ty)
            .ok_or_else(|| self.attr_err(j, "type", ErrorKind::UnknownJointType(ty.to_string())))?;
        let link_of = |role: &'static str| -> Result<(String, Pos)> {
            let e = child(j, role).ok_or_else(|| self.err(j, ErrorKind::MissingElement(role)))?;
            Ok((self.req(e, "link")?.to_string(), self.npos(e)))
        };
        let (parent, parent_pos) = link_of("parent")?;
        let (child_link, child_pos) = link_of("child")?;
        let axis = match child(j, "axis") {
            None => None,
            Some(a) => {
                self.req(a, "xyz")?;
                let v = self.vec3(a, "xyz")?.expect("present");
                if kind != JointKind::Fixed && v.iter().all(|x| *x == 0.0) {
                    return Err(self.attr_err(a, "xyz", ErrorKind::ZeroAxis(name.clone())));
                }
                Some(v)
            }
        };
        let limit = match child(j, "limit") {
            None => None,
            Some(l) => {
                let lim = Limit {
                    pos: self.npos(l),
                    lower: self.num_inf(l, "lower")?,
                    upper: self.num_inf(l, "upper")?,
                    effort: self.num(l, "effort")?,
                    velocity: self.num(l, "velocity")?,
                };
                for (attribute, v, bad) in [
                    ("lower", lim.lower, f64::INFINITY),
                    ("upper", lim.upper, f64::NEG_INFINITY),
                ] {
                    if v == Some(bad) {
                        return Err(self.attr_err(
                            l,
                            attribute,
                            ErrorKind::BadValue {
                                attribute,
                                value: bad,
                                reason: "leaves no position (a bound may be infinite only on its own side)",
                            },
                        ));
                    }
                }
                if let (Some(lo), Some(hi)) = (lim.lower, lim.upper) {
                    if lo > hi && matches!(kind, JointKind::Revolute | JointKind::Prismatic) {
                        return Err(self.err(
                            l,
                            ErrorKind::LowerAboveUpper {
                                joint: name.clone(),
                                lower: lo,
                                upper: hi,
                            },
                        ));
                    }
                }
                Some(lim)
            }
        };
        let mimic = match child(j, "mimic") {
            None => None,
            Some(m) => Some(MimicDesc {
                pos: self.npos(m),
                joint: self.req(m, "joint")?.to_string(),
                multiplier: self.num(m, "multiplier")?,
                offset: self.num(m, "offset")?,
            }),
        };
        let dynamics = match child(j, "dynamics") {
            None => None,
            Some(d) => Some([
                self.num(d, "damping")?.unwrap_or(0.0),
                self.num(d, "friction")?.unwrap_or(0.0),
            ]),
        };
        Ok(JointDesc {
            name,
            pos: self.npos(j),
            kind,
            origin: self.origin(j)?,
            parent,
            parent_pos,
            child: child_link,
            child_pos,
            axis,
            limit,
            mimic,
            dynamics,
        })
    }

    /// Refuses xacro elements anywhere and `${..}` / `$(..)` expressions in the attributes of the
    /// robot's own elements (plugin blocks such as `<gazebo>` are not read).
    fn check_xacro(&self, n: N) -> Result<()> {
        for d in n.descendants().filter(|d| d.is_element()) {
            if d.tag_name()
                .namespace()
                .is_some_and(|ns| ns.contains(XACRO_NS_HINT))
            {
                return Err(self.err(
                    d,
                    ErrorKind::Xacro(format!("element <xacro:{}>", d.tag_name().name())),
                ));
            }
        }
        let mut stack = vec![n];
        while let Some(e) = stack.pop() {
            for a in e.attributes() {
                let v = a.value();
                if v.contains("${") || v.contains("$(") {
                    return Err(UrdfError::new(
                        self.file,
                        self.lines.pos(a.range_qname().start),
                        Self::tag(e),
                        ErrorKind::Xacro(format!("attribute {}=\"{}\"", a.name(), v)),
                    ));
                }
            }
            stack.extend(
                e.children()
                    .filter(|c| c.is_element())
                    .filter(|c| !matches!(c.tag_name().name(), "gazebo" | "transmission")),
            );
        }
        Ok(())
    }
}

fn child<'a, 'i>(n: N<'a, 'i>, tag: &str) -> Option<N<'a, 'i>> {
    n.children().find(|c| {
        c.is_element() && c.tag_name().name() == tag && c.tag_name().namespace().is_none()
    })
}

/// Parses URDF text into the faithful description plus the parser's warnings. `file` names the
/// source in errors. Only element-local checks are made; see [`crate::validate`] for the rest.
pub fn parse_str(text: &str, file: &str) -> Result<(Robot, Vec<Warning>)> {
    let lines = LineIndex::new(text);
    precheck(text, file, &lines)?;
    let opts = ParsingOptions {
        allow_dtd: true,
        nodes_limit: MAX_NODES,
    };
    let doc = Document::parse_with_options(text, opts).map_err(|e| {
        let p = e.pos();
        let pos = match e {
            // roxmltree reports these at 1:1: the text ended where it is cut off.
            roxmltree::Error::UnexpectedEndOfStream | roxmltree::Error::UnclosedRootNode => {
                lines.pos(text.len())
            }
            _ => Pos {
                line: p.row,
                column: p.col,
            },
        };
        match &e {
            roxmltree::Error::UnknownNamespace(prefix, _) if prefix == "xacro" => UrdfError::new(
                file,
                pos,
                "",
                ErrorKind::Xacro("a 'xacro:' element or attribute".into()),
            ),
            roxmltree::Error::NodesLimitReached => UrdfError::new(
                file,
                pos,
                "",
                ErrorKind::Limit {
                    what: "XML nodes (elements, texts, comments)".into(),
                    limit: MAX_NODES.into(),
                },
            ),
            _ => UrdfError::new(file, pos, "", ErrorKind::Xml(e.to_string())),
        }
    })?;
    let mut p = Parser {
        file,
        lines,
        warnings: Vec::new(),
    };
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(p.err(root, ErrorKind::NotARobot(Parser::tag(root))));
    }
    p.check_xacro(root)?;
    let mut robot = Robot {
        name: root.attribute("name").unwrap_or("").to_string(),
        pos: p.npos(root),
        links: Vec::new(),
        joints: Vec::new(),
        materials: Vec::new(),
    };
    let mut unknown = 0usize;
    let mut last_unknown = None;
    for c in root.children().filter(|c| c.is_element()) {
        if c.tag_name().namespace().is_some() {
            continue;
        }
        match c.tag_name().name() {
            "link" => robot.links.push(p.link(c)?),
            "joint" => robot.joints.push(p.joint(c)?),
            "material" => {
                p.req(c, "name")?;
                robot.materials.push(p.material(c)?)
            }
            "gazebo" | "transmission" | "sensor" => {}
            other => {
                unknown += 1;
                last_unknown = Some(c);
                if unknown <= MAX_SAME_WARNINGS {
                    let msg = format!("unknown element <{other}> in <robot> is ignored");
                    p.warn(c, msg)
                }
            }
        }
    }
    if unknown > MAX_SAME_WARNINGS {
        let msg = format!(
            "{} more unknown elements in <robot> are ignored (only the first {MAX_SAME_WARNINGS} are listed)",
            unknown - MAX_SAME_WARNINGS
        );
        p.warn(last_unknown.unwrap_or(root), msg);
    }
    Ok((robot, p.warnings))
}
