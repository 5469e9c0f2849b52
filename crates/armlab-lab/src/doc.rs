//! A tiny document model rendered to Markdown and to HTML from the same blocks, so the two
//! reports always say the same thing.
//!
//! Every machine-checkable number sits in a [`Block::Values`] block with an id: in Markdown a
//! fenced block preceded by `<!-- values: ID -->` whose first line is the visible tag `[ID]`
//! (the prose refers to blocks by it), in HTML a `<pre class="values"
//! data-values="ID">`. [`parse_values`] reads them back (the tests compare each with the
//! library).

use std::fmt::Write;

/// One block of the report.
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// A heading: level (1-3), text, anchor id.
    Heading(usize, String, String),
    /// A paragraph. `` `code` `` spans and `**bold**` are the only inline markup.
    Para(String),
    /// A bulleted list.
    List(Vec<String>),
    /// Preformatted text (a details table, say).
    Pre(String),
    /// A table: header and rows of cells (inline markup allowed).
    Table(Vec<String>, Vec<Vec<String>>),
    /// A numeric matrix with an id, printed with [`DECIMALS`] decimals.
    Values(String, Vec<Vec<f64>>),
    /// Small numbers (residuals, errors) with an id, printed in scientific notation with three
    /// significant digits.
    Small(String, Vec<Vec<f64>>),
    /// A figure: file stem under `figures/` (`STEM.png` in Markdown, `STEM.svg` in HTML) and a
    /// caption.
    Figure(String, String),
}

/// Decimals of every number in a values block.
pub const DECIMALS: usize = 6;

/// Formats a number as the report prints it (never `-0.000000`).
pub fn num(v: f64) -> String {
    let s = format!("{v:.DECIMALS$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

/// Formats a small number as the report prints it: `1.23e-16`.
pub fn sci(v: f64) -> String {
    format!("{v:.2e}")
}

fn values_text(rows: &[Vec<f64>]) -> String {
    table_text(rows, num)
}

fn table_text(rows: &[Vec<f64>], f: fn(f64) -> String) -> String {
    let cells: Vec<Vec<String>> = rows
        .iter()
        .map(|r| r.iter().map(|v| f(*v)).collect())
        .collect();
    let width = cells.iter().flatten().map(|c| c.len()).max().unwrap_or(1);
    let mut s = String::new();
    for r in &cells {
        let line: Vec<String> = r.iter().map(|c| format!("{c:>width$}")).collect();
        s.push_str(&line.join("  "));
        s.push('\n');
    }
    s
}

/// Renders the blocks as Markdown.
pub fn to_markdown(blocks: &[Block]) -> String {
    let mut s = String::new();
    for b in blocks {
        match b {
            Block::Heading(level, text, anchor) => {
                let _ = writeln!(
                    s,
                    "<a id=\"{anchor}\"></a>\n\n{} {text}\n",
                    "#".repeat(*level)
                );
            }
            Block::Para(t) => {
                let _ = writeln!(s, "{t}\n");
            }
            Block::List(items) => {
                for i in items {
                    let _ = writeln!(s, "- {i}");
                }
                s.push('\n');
            }
            Block::Pre(t) => {
                let _ = writeln!(s, "```text\n{}\n```\n", t.trim_end());
            }
            Block::Table(head, rows) => {
                let _ = writeln!(s, "| {} |", head.join(" | "));
                let _ = writeln!(s, "|{}|", vec!["---"; head.len()].join("|"));
                for r in rows {
                    let _ = writeln!(s, "| {} |", r.join(" | "));
                }
                s.push('\n');
            }
            Block::Values(id, rows) => {
                let _ = writeln!(
                    s,
                    "<!-- values: {id} -->\n```text\n[{id}]\n{}```\n",
                    values_text(rows)
                );
            }
            Block::Small(id, rows) => {
                let _ = writeln!(
                    s,
                    "<!-- values: {id} -->\n```text\n[{id}]\n{}```\n",
                    table_text(rows, sci)
                );
            }
            Block::Figure(stem, caption) => {
                let _ = writeln!(s, "![{caption}](figures/{stem}.png)\n\n*{caption}*\n");
            }
        }
    }
    s
}

fn esc(s: &str) -> String {
    armlab_viz::svg::escape(s)
}

/// Inline markup to HTML: `` `code` ``, `**bold**` and `[text](#anchor)` links.
fn inline(s: &str) -> String {
    let mut out = String::new();
    for (k, part) in s.split('`').enumerate() {
        if k % 2 == 1 {
            let _ = write!(out, "<code>{}</code>", esc(part));
        } else {
            for (j, p) in links(&esc(part)).split("**").enumerate() {
                if j % 2 == 1 {
                    let _ = write!(out, "<strong>{p}</strong>");
                } else {
                    out.push_str(p);
                }
            }
        }
    }
    out
}

/// `[text](#anchor)` to `<a href="#anchor">text</a>` (already escaped text).
fn links(s: &str) -> String {
    let mut out = String::new();
    let mut rest = s;
    while let Some(open) = rest.find('[') {
        let after = &rest[open + 1..];
        let parsed = after.find("](").and_then(|mid| {
            let href_start = mid + 2;
            after[href_start..].find(')').map(|end| {
                (
                    &after[..mid],
                    &after[href_start..href_start + end],
                    href_start + end + 1,
                )
            })
        });
        match parsed {
            Some((text, href, used)) if !text.contains('[') => {
                out.push_str(&rest[..open]);
                let _ = write!(out, "<a href=\"{href}\">{text}</a>");
                rest = &after[used..];
            }
            _ => {
                out.push_str(&rest[..=open]);
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

const CSS: &str = "body{font-family:sans-serif;max-width:1000px;margin:2em auto;padding:0 1em;line-height:1.45;color:#222}\
pre{background:#f5f5f5;padding:.6em;overflow-x:auto}table{border-collapse:collapse;margin:.8em 0}\
td,th{border:1px solid #ccc;padding:.25em .6em;text-align:left}figure{margin:1em 0}\
figure img{max-width:100%;border:1px solid #ddd}figcaption{font-style:italic;color:#555}\
span.tag{color:#888}blockquote{border-left:4px solid #e07b00;margin:1em 0;padding:.2em 1em;background:#fff6ea}code{background:#f2f2f2}";

/// Renders the blocks as a standalone HTML page titled `title`.
pub fn to_html(title: &str, blocks: &[Block]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n<style>{CSS}</style>\n</head>\n<body>",
        esc(title)
    );
    for b in blocks {
        match b {
            Block::Heading(level, text, anchor) => {
                let _ = writeln!(s, "<h{level} id=\"{anchor}\">{}</h{level}>", inline(text));
            }
            Block::Para(t) => {
                let _ = writeln!(s, "<p>{}</p>", inline(t));
            }
            Block::List(items) => {
                s.push_str("<ul>\n");
                for i in items {
                    let _ = writeln!(s, "<li>{}</li>", inline(i));
                }
                s.push_str("</ul>\n");
            }
            Block::Pre(t) => {
                let _ = writeln!(s, "<pre>{}</pre>", esc(t.trim_end()));
            }
            Block::Table(head, rows) => {
                s.push_str("<table>\n<tr>");
                for h in head {
                    let _ = write!(s, "<th>{}</th>", inline(h));
                }
                s.push_str("</tr>\n");
                for r in rows {
                    s.push_str("<tr>");
                    for c in r {
                        let _ = write!(s, "<td>{}</td>", inline(c));
                    }
                    s.push_str("</tr>\n");
                }
                s.push_str("</table>\n");
            }
            Block::Values(id, rows) => {
                let _ = writeln!(
                    s,
                    "<pre class=\"values\" data-values=\"{id}\"><span class=\"tag\">[{id}]</span>\n{}</pre>",
                    values_text(rows).trim_end()
                );
            }
            Block::Small(id, rows) => {
                let _ = writeln!(
                    s,
                    "<pre class=\"values\" data-values=\"{id}\"><span class=\"tag\">[{id}]</span>\n{}</pre>",
                    table_text(rows, sci).trim_end()
                );
            }
            Block::Figure(stem, caption) => {
                let _ = writeln!(
                    s,
                    "<figure><img src=\"figures/{stem}.svg\" alt=\"{c}\"><figcaption>{c}</figcaption></figure>",
                    c = esc(caption)
                );
            }
        }
    }
    s.push_str("</body>\n</html>\n");
    s
}

/// Every values block of a Markdown report, in order: `(id, rows)`.
pub fn parse_values(markdown: &str) -> Vec<(String, Vec<Vec<f64>>)> {
    let mut out = Vec::new();
    let mut lines = markdown.lines();
    while let Some(l) = lines.next() {
        let Some(id) = l
            .strip_prefix("<!-- values: ")
            .and_then(|r| r.strip_suffix(" -->"))
        else {
            continue;
        };
        let _fence = lines.next();
        let mut rows = Vec::new();
        for l in lines.by_ref() {
            if l.starts_with("```") {
                break;
            }
            if l.starts_with('[') {
                continue; // the visible tag
            }
            rows.push(
                l.split_whitespace()
                    .filter_map(|t| t.parse::<f64>().ok())
                    .collect(),
            );
        }
        out.push((id.to_string(), rows));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_round_trip_through_markdown() {
        let blocks = vec![
            Block::Para("x".into()),
            Block::Values("a.b".into(), vec![vec![1.0, -0.0000001], vec![2.5, -3.25]]),
        ];
        let md = to_markdown(&blocks);
        let v = parse_values(&md);
        assert_eq!(
            v,
            vec![("a.b".to_string(), vec![vec![1.0, 0.0], vec![2.5, -3.25]])]
        );
        let html = to_html("t", &blocks);
        assert!(html.contains("data-values=\"a.b\""));
    }

    #[test]
    fn inline_markup_is_escaped() {
        assert_eq!(
            inline("a `<b>` **c**"),
            "a <code>&lt;b&gt;</code> <strong>c</strong>"
        );
    }
}
