//! The report as a document: headings, paragraphs, lists, figures and tables, built once and
//! rendered by two small renderers, to Markdown ([`to_markdown`]) and to self-contained XHTML
//! ([`to_xhtml`], parses as XML; figures inline as SVG).

use std::fmt::Write as _;

/// A piece of running text.
#[derive(Debug, Clone, PartialEq)]
pub enum Inline {
    Text(String),
    /// A subscript (v_cr,k; f₁).
    Sub(String),
}

/// A block of the document.
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// A section heading (level 2 = a section, 3 = a subsection).
    Heading(u8, String),
    Paragraph(Vec<Inline>),
    List(Vec<String>),
    /// A figure: its title, its file under the report folder (for Markdown) and its SVG.
    Figure {
        title: String,
        file: String,
        svg: String,
    },
    Table(Table),
}

/// A table with a title and an optional note above it.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub title: String,
    pub note: String,
    pub head: Vec<String>,
    pub rows: Vec<Vec<String>>,
    /// The first `left_cols` columns are text (left-aligned); the rest numbers.
    pub left_cols: usize,
}

/// A report.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Document {
    pub title: String,
    pub blocks: Vec<Block>,
}

impl Document {
    pub fn new(title: impl Into<String>) -> Document {
        Document {
            title: title.into(),
            blocks: Vec::new(),
        }
    }
    pub fn heading(&mut self, text: impl Into<String>) {
        self.blocks.push(Block::Heading(2, text.into()));
    }
    pub fn text(&mut self, text: impl Into<String>) {
        self.blocks
            .push(Block::Paragraph(vec![Inline::Text(text.into())]));
    }
    pub fn paragraph(&mut self, inlines: Vec<Inline>) {
        self.blocks.push(Block::Paragraph(inlines));
    }
    pub fn list(&mut self, items: Vec<String>) {
        self.blocks.push(Block::List(items));
    }
    pub fn figure(&mut self, title: impl Into<String>, file: impl Into<String>, svg: String) {
        self.blocks.push(Block::Figure {
            title: title.into(),
            file: file.into(),
            svg,
        });
    }
    pub fn table(&mut self, t: Table) {
        self.blocks.push(Block::Table(t));
    }
}

/// Plain text for a subscript in Markdown: Unicode subscript digits, else `_x`.
fn md_sub(s: &str) -> String {
    const DIGITS: [char; 10] = ['₀', '₁', '₂', '₃', '₄', '₅', '₆', '₇', '₈', '₉'];
    if !s.is_empty() && s.chars().all(|c| c.is_ascii_digit()) {
        s.chars()
            .map(|c| DIGITS[c.to_digit(10).unwrap() as usize])
            .collect()
    } else {
        format!("_{s}")
    }
}

/// Escape the characters XML reserves.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// A Markdown table cell: `|` escaped.
fn md_cell(s: &str) -> String {
    s.replace('|', "\\|")
}

/// The document as Markdown (figures as image links to their files).
pub fn to_markdown(doc: &Document) -> String {
    let mut m = format!("# {}\n\n", doc.title);
    for b in &doc.blocks {
        match b {
            Block::Heading(level, t) => {
                let _ = writeln!(m, "{} {t}\n", "#".repeat(*level as usize));
            }
            Block::Paragraph(inl) => {
                for i in inl {
                    match i {
                        Inline::Text(t) => m.push_str(t),
                        Inline::Sub(t) => m.push_str(&md_sub(t)),
                    }
                }
                m.push_str("\n\n");
            }
            Block::List(items) => {
                for it in items {
                    let _ = writeln!(m, "- {it}");
                }
                m.push('\n');
            }
            Block::Figure { title, file, .. } => {
                let _ = writeln!(m, "## {title}\n\n![{title}]({file})\n");
            }
            Block::Table(t) => {
                let _ = writeln!(m, "## {}\n", t.title);
                if !t.note.is_empty() {
                    let _ = writeln!(m, "{}\n", t.note);
                }
                let head: Vec<String> = t.head.iter().map(|h| md_cell(h)).collect();
                let _ = writeln!(
                    m,
                    "| {} |\n|{}|",
                    head.join(" | "),
                    vec!["---"; head.len()].join("|")
                );
                for r in &t.rows {
                    let r: Vec<String> = r.iter().map(|c| md_cell(c)).collect();
                    let _ = writeln!(m, "| {} |", r.join(" | "));
                }
                m.push('\n');
            }
        }
    }
    m
}

fn strip_xml_decl(svg: &str) -> &str {
    if svg.starts_with("<?xml") {
        svg.find("?>").map_or(svg, |i| svg[i + 2..].trim_start())
    } else {
        svg
    }
}

const STYLE: &str = "body{font-family:sans-serif;max-width:1000px;margin:2em auto;color:#222}
table{border-collapse:collapse;margin:1em 0;font-size:0.9em}
th,td{border:1px solid #bbb;padding:3px 8px;text-align:right}
th{background:#eee}
td.l,th.l{text-align:left}
figure{margin:1.5em 0;page-break-inside:avoid;break-inside:avoid}
svg{max-width:100%;height:auto}
@page{size:A4;margin:14mm 12mm}
@media print{body{max-width:none;margin:0;font-size:10pt}
figure+h2{page-break-before:always;break-before:page}
h2,h3,figcaption{page-break-after:avoid;break-after:avoid}
figure,tr{page-break-inside:avoid;break-inside:avoid}
thead{display:table-header-group}
svg{max-height:120mm;width:auto}}";

/// The document as one self-contained XHTML page (inline SVG, no external reference).
pub fn to_xhtml(doc: &Document) -> String {
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n<title>{}</title>\n<style>\n{STYLE}\n</style>\n</head>\n<body>\n",
        esc(&doc.title)
    );
    let _ = writeln!(h, "<h1>{}</h1>", esc(&doc.title));
    for b in &doc.blocks {
        match b {
            Block::Heading(level, t) => {
                let _ = writeln!(h, "<h{level}>{}</h{level}>", esc(t));
            }
            Block::Paragraph(inl) => {
                h.push_str("<p>");
                for i in inl {
                    match i {
                        Inline::Text(t) => h.push_str(&esc(t)),
                        Inline::Sub(t) => {
                            let _ = write!(h, "<sub>{}</sub>", esc(t));
                        }
                    }
                }
                h.push_str("</p>\n");
            }
            Block::List(items) => {
                h.push_str("<ul>\n");
                for it in items {
                    let _ = writeln!(h, "<li>{}</li>", esc(it));
                }
                h.push_str("</ul>\n");
            }
            Block::Figure { title, svg, .. } => {
                let _ = writeln!(
                    h,
                    "<figure>\n<figcaption><b>{}</b></figcaption>\n{}\n</figure>",
                    esc(title),
                    strip_xml_decl(svg)
                );
            }
            Block::Table(t) => {
                let _ = writeln!(h, "<h2>{}</h2>", esc(&t.title));
                if !t.note.is_empty() {
                    let _ = writeln!(h, "<p>{}</p>", esc(&t.note));
                }
                let class = |i: usize| if i < t.left_cols { " class=\"l\"" } else { "" };
                // the head in <thead>, so that a printed table repeats it on every page
                h.push_str("<table>\n<thead><tr>");
                for (i, c) in t.head.iter().enumerate() {
                    let _ = write!(h, "<th{}>{}</th>", class(i), esc(c));
                }
                h.push_str("</tr></thead>\n<tbody>\n");
                for r in &t.rows {
                    h.push_str("<tr>");
                    for (i, c) in r.iter().enumerate() {
                        let _ = write!(h, "<td{}>{}</td>", class(i), esc(c));
                    }
                    h.push_str("</tr>\n");
                }
                h.push_str("</tbody>\n</table>\n");
            }
        }
    }
    h.push_str("</body>\n</html>\n");
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Document {
        let mut d = Document::new("A & B");
        d.text("x < y");
        d.paragraph(vec![
            Inline::Text("v".into()),
            Inline::Sub("cr,1".into()),
            Inline::Text(" = d·f".into()),
            Inline::Sub("1".into()),
        ]);
        d.heading("Assumptions");
        d.list(vec!["one".into(), "two".into()]);
        d.table(Table {
            title: "T".into(),
            note: "n".into(),
            head: vec!["a|b".into(), "c".into()],
            rows: vec![vec!["1".into(), "2".into()]],
            left_cols: 1,
        });
        d
    }

    #[test]
    fn markdown_renders_every_block() {
        let m = to_markdown(&sample());
        assert_eq!(
            m,
            "# A & B\n\nx < y\n\nv_cr,1 = d·f₁\n\n## Assumptions\n\n- one\n- two\n\n## T\n\nn\n\n| a\\|b | c |\n|---|---|\n| 1 | 2 |\n\n"
        );
    }

    #[test]
    fn xhtml_escapes_and_parses_as_xml() {
        let h = to_xhtml(&sample());
        assert!(h.contains("<p>x &lt; y</p>"));
        assert!(h.contains("v<sub>cr,1</sub> = d·f<sub>1</sub>"));
        assert!(h.contains("<th class=\"l\">a|b</th><th>c</th>"));
        let body = h.trim_start_matches("<!DOCTYPE html>\n");
        roxmltree::Document::parse(body).expect("well-formed XHTML");
    }
}
