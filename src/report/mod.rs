//! Reports: a folder with `index.html` (tables and SVG plots) and `report.md` (the same tables
//! as Markdown, the plots as links), written by `motif eval ... --report DIR`.
//!
//! A [`Document`] is a list of sections, each with paragraphs, tables and figures; the HTML is
//! self-contained but for the SVG files beside it, needs no script, and opens from disk.

pub mod classify;
pub mod plot;
pub mod restyle;
pub mod segment;
pub mod trace;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A table of text cells.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    /// Column headings.
    pub header: Vec<String>,
    /// Rows, each as long as the header.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// A table with these headings and no rows.
    pub fn new(header: &[&str]) -> Table {
        Table {
            header: header.iter().map(|h| h.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// Adds a row.
    pub fn row(&mut self, cells: Vec<String>) {
        self.rows.push(cells);
    }

    /// As a GitHub-flavoured Markdown table (`|` in cells escaped).
    pub fn markdown(&self) -> String {
        let cell = |s: &String| s.replace('|', "\\|");
        let mut out = format!(
            "| {} |\n|{}|\n",
            self.header.iter().map(cell).collect::<Vec<_>>().join(" | "),
            self.header
                .iter()
                .enumerate()
                .map(|(i, _)| if i == 0 { "---" } else { "---:" })
                .collect::<Vec<_>>()
                .join("|")
        );
        for r in &self.rows {
            let _ = writeln!(
                out,
                "| {} |",
                r.iter().map(cell).collect::<Vec<_>>().join(" | ")
            );
        }
        out
    }

    fn html(&self) -> String {
        let mut out = String::from("<table>\n<thead><tr>");
        for h in &self.header {
            let _ = write!(out, "<th>{}</th>", escape(h));
        }
        out += "</tr></thead>\n<tbody>\n";
        for r in &self.rows {
            out += "<tr>";
            for c in r {
                let _ = write!(out, "<td>{}</td>", escape(c));
            }
            out += "</tr>\n";
        }
        out + "</tbody>\n</table>\n"
    }
}

/// One part of a section.
#[derive(Debug, Clone, PartialEq)]
enum Block {
    Text(String),
    Table(Table),
    Figure {
        file: String,
        svg: String,
        caption: String,
    },
}

/// A report being built.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Document {
    title: String,
    /// The command that made it, shown under the title.
    command: String,
    sections: Vec<(String, Vec<Block>)>,
}

/// A report that could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The folder or a file in it.
    #[error("{path}: {source}")]
    Io {
        /// The path.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// Two figures with one file name.
    #[error("two figures are named {0}")]
    Duplicate(String),
}

impl Document {
    /// An empty report; `command` is how it was made.
    pub fn new(title: &str, command: &str) -> Document {
        Document {
            title: title.to_string(),
            command: command.to_string(),
            sections: Vec::new(),
        }
    }

    /// Starts a section.
    pub fn section(&mut self, title: &str) -> &mut Self {
        self.sections.push((title.to_string(), Vec::new()));
        self
    }

    fn push(&mut self, block: Block) -> &mut Self {
        if self.sections.is_empty() {
            self.section("");
        }
        if let Some(s) = self.sections.last_mut() {
            s.1.push(block);
        }
        self
    }

    /// A paragraph (plain text).
    pub fn text(&mut self, text: &str) -> &mut Self {
        self.push(Block::Text(text.to_string()))
    }

    /// A table.
    pub fn table(&mut self, table: Table) -> &mut Self {
        self.push(Block::Table(table))
    }

    /// A figure: `svg` is written as `file` (a plain name such as `confusion.svg`).
    pub fn figure(&mut self, file: &str, svg: String, caption: &str) -> &mut Self {
        self.push(Block::Figure {
            file: file.to_string(),
            svg,
            caption: caption.to_string(),
        })
    }

    /// The SVG files' names, in order.
    pub fn figures(&self) -> Vec<&str> {
        self.blocks()
            .filter_map(|b| match b {
                Block::Figure { file, .. } => Some(file.as_str()),
                _ => None,
            })
            .collect()
    }

    fn blocks(&self) -> impl Iterator<Item = &Block> {
        self.sections.iter().flat_map(|s| s.1.iter())
    }

    /// Writes `index.html`, `report.md` and the SVGs into `dir` (made if missing); returns
    /// the path of `index.html`.
    pub fn write(&self, dir: &Path) -> Result<PathBuf, ReportError> {
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |source| ReportError::Io { path, source }
        };
        let mut names = std::collections::BTreeSet::new();
        for f in self.figures() {
            if !names.insert(f) {
                return Err(ReportError::Duplicate(f.to_string()));
            }
        }
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        for b in self.blocks() {
            if let Block::Figure { file, svg, .. } = b {
                let path = dir.join(file);
                std::fs::write(&path, svg).map_err(io(&path))?;
            }
        }
        let md = dir.join("report.md");
        std::fs::write(&md, self.markdown()).map_err(io(&md))?;
        let html = dir.join("index.html");
        std::fs::write(&html, self.html()).map_err(io(&html))?;
        Ok(html)
    }

    /// The report as Markdown.
    pub fn markdown(&self) -> String {
        let mut out = format!("# {}\n\n`{}`\n", self.title, self.command);
        for (title, blocks) in &self.sections {
            if !title.is_empty() {
                let _ = write!(out, "\n## {title}\n");
            }
            for b in blocks {
                out += "\n";
                match b {
                    Block::Text(t) => out += &format!("{t}\n"),
                    Block::Table(t) => out += &t.markdown(),
                    Block::Figure { file, caption, .. } => {
                        out += &format!("![{caption}]({file})\n")
                    }
                }
            }
        }
        out
    }

    fn html(&self) -> String {
        let mut out = format!(
            "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
             <title>{title}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>{title}</h1>\n\
             <p class=\"command\"><code>{command}</code></p>\n",
            title = escape(&self.title),
            command = escape(&self.command),
        );
        for (title, blocks) in &self.sections {
            out += "<section>\n";
            if !title.is_empty() {
                let _ = writeln!(out, "<h2>{}</h2>", escape(title));
            }
            for b in blocks {
                match b {
                    Block::Text(t) => {
                        let _ = writeln!(out, "<p>{}</p>", escape(t));
                    }
                    Block::Table(t) => out += &t.html(),
                    Block::Figure { file, caption, .. } => {
                        let _ = writeln!(
                            out,
                            "<figure><img src=\"{f}\" alt=\"{c}\"><figcaption>{c}</figcaption></figure>",
                            f = escape(file),
                            c = escape(caption)
                        );
                    }
                }
            }
            out += "</section>\n";
        }
        out + "</body>\n</html>\n"
    }
}

const STYLE: &str = "body{font-family:system-ui,sans-serif;margin:2rem auto;max-width:1000px;\
color:#222;padding:0 1rem}table{border-collapse:collapse;margin:.8rem 0;font-size:.9rem}\
th,td{border:1px solid #ddd;padding:.25rem .6rem;text-align:right}th:first-child,\
td:first-child{text-align:left}thead{background:#f4f4f2}figure{margin:1rem 0}\
img{max-width:100%;border:1px solid #eee}figcaption{color:#666;font-size:.85rem}\
.command{color:#555}";

/// Text made safe for HTML.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A percentage with one decimal.
pub fn percent(x: f64) -> String {
    format!("{:.1}%", 100.0 * x)
}

/// A summary line as a sentence: its first letter capitalised, a full stop at the end.
pub fn sentence(mut line: String) -> String {
    if let Some(first) = line.get_mut(0..1) {
        first.make_ascii_uppercase();
    }
    line.push('.');
    line
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_escape_their_cells_in_both_forms() {
        let mut t = Table::new(&["class", "a|b"]);
        t.row(vec!["<walk>".into(), "1 | 2".into()]);
        assert_eq!(
            t.markdown(),
            "| class | a\\|b |\n|---|---:|\n| <walk> | 1 \\| 2 |\n"
        );
        assert!(t.html().contains("<td>&lt;walk&gt;</td>"));
    }

    #[test]
    fn a_document_writes_its_figures_and_refuses_two_of_one_name() {
        let dir = tempfile::tempdir().unwrap();
        let mut d = Document::new("t", "motif eval");
        d.section("s").figure("a.svg", "<svg/>".into(), "A");
        let index = d.write(dir.path()).unwrap();
        let html = std::fs::read_to_string(index).unwrap();
        assert!(html.contains("<img src=\"a.svg\" alt=\"A\">"), "{html}");
        assert_eq!(
            std::fs::read_to_string(dir.path().join("a.svg")).unwrap(),
            "<svg/>"
        );
        assert!(
            std::fs::read_to_string(dir.path().join("report.md"))
                .unwrap()
                .contains("![A](a.svg)")
        );
        d.figure("a.svg", "<svg/>".into(), "again");
        assert!(matches!(
            d.write(dir.path()),
            Err(ReportError::Duplicate(_))
        ));
    }
}
