//! A small document model written out twice: as Markdown with linked figures (`report.md`) and
//! as one self-contained HTML page with the figures inline (`report.html`). The reproduction
//! report is built once as a [`Doc`], so the two files always say the same thing.

use base64::Engine as _;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One block of a document.
#[derive(Clone, Debug)]
pub enum Block {
    /// A heading of level 1-4, with an anchor id.
    Heading(u8, String, String),
    /// A paragraph of plain text (`**bold**` and `` `code` `` are kept in Markdown and rendered
    /// in HTML).
    Para(String),
    /// A table: header cells, then rows.
    Table(Vec<String>, Vec<Vec<String>>),
    /// A figure: an image file (PNG; the HTML takes the SVG beside it when that is smaller)
    /// and its caption.
    Figure(PathBuf, String),
    /// Figures side by side.
    Figures(Vec<(PathBuf, String)>),
    /// Preformatted text.
    Code(String),
    /// HTML only (the interactive replay); Markdown gets the note instead.
    Html(String, String),
}

/// A document: a title and blocks.
#[derive(Clone, Debug, Default)]
pub struct Doc {
    /// The page title.
    pub title: String,
    /// The content.
    pub blocks: Vec<Block>,
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// A path as the target of a link: relative, `/`-separated, and percent-encoded, so that
/// spaces and other characters outside a URL's plain set keep the link working.
pub fn url_path(path: &Path) -> String {
    let text = path.to_string_lossy().replace('\\', "/");
    let mut out = String::new();
    for b in text.bytes() {
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) {
            out.push(char::from(b));
        } else {
            let _ = write!(out, "%{b:02X}");
        }
    }
    out
}

/// A Markdown link to `path` (relative to the report) showing `text`.
pub fn link(text: &str, path: &Path) -> String {
    format!("[{text}]({})", url_path(path))
}

/// Inline markup of a text run: HTML-escaped, `**bold**`, `` `code` `` and `[text](url)` links
/// (as [`link`] writes them: the URL holds no spaces) rendered.
fn inline(s: &str) -> String {
    let mut out = String::new();
    let (mut bold, mut code) = (false, false);
    let mut rest = escape(s);
    while !rest.is_empty() {
        if !code
            && rest.starts_with('[')
            && let Some((text, url, len)) = parse_link(&rest)
        {
            let _ = write!(out, "<a href=\"{url}\">{text}</a>");
            rest.drain(..len);
            continue;
        }
        if !code && rest.starts_with("**") {
            out.push_str(if bold { "</b>" } else { "<b>" });
            bold = !bold;
            rest.drain(..2);
        } else if rest.starts_with('`') {
            out.push_str(if code { "</code>" } else { "<code>" });
            code = !code;
            rest.drain(..1);
        } else {
            let c = rest.remove(0);
            out.push(c);
        }
    }
    if code {
        out.push_str("</code>");
    }
    if bold {
        out.push_str("</b>");
    }
    out
}

/// `[text](url)` at the start of `s` (escaped text): the text, the URL and the length taken.
fn parse_link(s: &str) -> Option<(&str, &str, usize)> {
    let close = s.find("](")?;
    let text = &s[1..close];
    let rest = &s[close + 2..];
    let end = rest.find(')')?;
    let url = &rest[..end];
    let plain = !text.contains('[') && !url.is_empty() && !url.contains(char::is_whitespace);
    plain.then_some((text, url, close + 2 + end + 1))
}

fn relative(path: &Path, base: &Path) -> String {
    url_path(path.strip_prefix(base).unwrap_or(path))
}

impl Doc {
    /// The Markdown text, figures linked relative to `base` (the folder the file is written to).
    pub fn markdown(&self, base: &Path) -> String {
        let mut out = format!("# {}\n\n", self.title);
        for block in &self.blocks {
            match block {
                Block::Heading(level, text, _) => {
                    let _ = writeln!(out, "{} {text}\n", "#".repeat(usize::from(*level)));
                }
                Block::Para(text) => {
                    let _ = writeln!(out, "{text}\n");
                }
                Block::Table(head, rows) => {
                    let cell = |s: &String| s.replace('|', "\\|");
                    let _ = writeln!(out, "| {} |", head.iter().map(cell).collect::<Vec<_>>().join(" | "));
                    let _ = writeln!(out, "|{}", "---|".repeat(head.len()));
                    for row in rows {
                        let _ = writeln!(out, "| {} |", row.iter().map(cell).collect::<Vec<_>>().join(" | "));
                    }
                    out.push('\n');
                }
                Block::Figure(path, caption) => {
                    let _ = writeln!(out, "![{caption}]({})\n\n*{caption}*\n", relative(path, base));
                }
                Block::Figures(figs) => {
                    for (path, caption) in figs {
                        let _ = writeln!(out, "![{caption}]({})", relative(path, base));
                    }
                    let captions: Vec<&str> = figs.iter().map(|f| f.1.as_str()).collect();
                    let _ = writeln!(out, "\n*{}*\n", captions.join("; "));
                }
                Block::Code(text) => {
                    let _ = writeln!(out, "```\n{}\n```\n", text.trim_end());
                }
                Block::Html(_, note) => {
                    let _ = writeln!(out, "{note}\n");
                }
            }
        }
        out
    }

    /// The HTML page, every figure inline as a data URL, with `style` and `script` inlined.
    pub fn html(&self, style: &str, script: &str) -> std::io::Result<String> {
        let img = |path: &Path, caption: &str| -> std::io::Result<String> {
            let bytes = std::fs::read(path)
                .map_err(|e| std::io::Error::new(e.kind(), format!("{}: {e}", path.display())))?;
            // The SVG beside a PNG, when smaller (line plots: a quarter of the bytes), keeps the
            // page light.
            let svg = std::fs::read(path.with_extension("svg")).ok().filter(|svg| svg.len() < bytes.len());
            let (mime, bytes) = match svg {
                Some(svg) => ("image/svg+xml", svg),
                None => ("image/png", bytes),
            };
            let data = base64::engine::general_purpose::STANDARD.encode(bytes);
            Ok(format!(
                "<figure><img alt=\"{c}\" src=\"data:{mime};base64,{data}\"><figcaption>{c}</figcaption></figure>",
                c = escape(caption)
            ))
        };
        let mut toc = String::from("<nav><ul>");
        let mut body = String::new();
        for block in &self.blocks {
            match block {
                Block::Heading(level, text, id) => {
                    if *level <= 2 {
                        let _ =
                            write!(toc, "<li class=\"l{level}\"><a href=\"#{id}\">{}</a></li>", escape(text));
                    }
                    let _ = writeln!(body, "<h{level} id=\"{id}\">{}</h{level}>", escape(text));
                }
                Block::Para(text) => {
                    let _ = writeln!(body, "<p>{}</p>", inline(text));
                }
                Block::Table(head, rows) => {
                    body.push_str("<table><thead><tr>");
                    for h in head {
                        let _ = write!(body, "<th>{}</th>", inline(h));
                    }
                    body.push_str("</tr></thead><tbody>\n");
                    for row in rows {
                        body.push_str("<tr>");
                        for c in row {
                            let _ = write!(body, "<td>{}</td>", inline(c));
                        }
                        body.push_str("</tr>\n");
                    }
                    body.push_str("</tbody></table>\n");
                }
                Block::Figure(path, caption) => {
                    body.push_str(&img(path, caption)?);
                    body.push('\n');
                }
                Block::Figures(figs) => {
                    body.push_str("<div class=\"row\">");
                    for (path, caption) in figs {
                        body.push_str(&img(path, caption)?);
                    }
                    body.push_str("</div>\n");
                }
                Block::Code(text) => {
                    let _ = writeln!(body, "<pre>{}</pre>", escape(text.trim_end()));
                }
                Block::Html(html, _) => {
                    body.push_str(html);
                    body.push('\n');
                }
            }
        }
        toc.push_str("</ul></nav>");
        Ok(format!(
            "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{t}</title>\n<style>{style}</style></head>\n<body>\n<h1>{t}</h1>\n{toc}\n<main>\n{body}</main>\n<script>{script}</script>\n</body></html>\n",
            t = escape(&self.title)
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_renderings_carry_every_block() {
        let dir = tempfile::tempdir().unwrap();
        let png = dir.path().join("f.png");
        std::fs::write(&png, [0x89, b'P', b'N', b'G']).unwrap();
        let doc = Doc {
            title: "T <1>".into(),
            blocks: vec![
                Block::Heading(2, "Head".into(), "head".into()),
                Block::Para(format!("a **b** `c|d` {}", link("the details", Path::new("my run/a (1).md")))),
                Block::Table(vec!["x".into(), "y".into()], vec![vec!["1".into(), "a|b".into()]]),
                Block::Figure(png.clone(), "cap".into()),
                Block::Html("<div id=\"r\"></div>".into(), "see the HTML".into()),
            ],
        };
        let md = doc.markdown(dir.path());
        assert!(md.contains("## Head") && md.contains("| 1 | a\\|b |") && md.contains("![cap](f.png)"));
        assert!(md.contains("see the HTML") && !md.contains("<div"));
        assert!(md.contains("[the details](my%20run/a%20%281%29.md)"), "{md}");
        let html = doc.html("body{}", "let x = 1;").unwrap();
        assert!(html.contains("<title>T &lt;1&gt;</title>") && html.contains("<b>b</b> <code>c|d</code>"));
        assert!(html.contains("data:image/png;base64,iVBORw==") && html.contains("<div id=\"r\"></div>"));
        assert!(html.contains("<a href=\"#head\">Head</a>") && html.contains("<script>let x = 1;</script>"));
        assert!(html.contains("<a href=\"my%20run/a%20%281%29.md\">the details</a>"), "{html}");
        // A missing figure is an error naming the file.
        let bad =
            Doc { title: "t".into(), blocks: vec![Block::Figure(dir.path().join("no.png"), "c".into())] };
        assert!(bad.html("", "").unwrap_err().to_string().contains("no.png"));
    }
}
