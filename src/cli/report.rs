//! The `--report DIR` folders the evaluation commands write: an empty document titled by the
//! command line, and writing it out.

use std::path::Path;

use super::Reported;
use motif::report::Document;

/// An empty report titled `title`, made by this command line.
pub(super) fn document(title: &str) -> Document {
    let command: Vec<String> = std::iter::once("motif".to_string())
        .chain(std::env::args().skip(1))
        .collect();
    Document::new(title, &command.join(" "))
}

/// Writes `doc` into `dir` and says where.
pub(super) fn write_report(doc: &Document, dir: &Path) -> anyhow::Result<()> {
    let index = doc
        .write(dir)
        .map_err(|e| Reported(format!("--report: {e}")))?;
    eprintln!(
        "motif: wrote {} ({} plots)",
        index.display(),
        doc.figures().len()
    );
    Ok(())
}
