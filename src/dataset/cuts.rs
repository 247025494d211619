//! Cuts: labelled spans of longer takes, for data whose actions are not one to a file (CMU's
//! playground take `001_01` holds ten forward jumps between turns and pauses).
//!
//! A cuts file is CSV with a header line `file,start,end,action` and `#` comments: the motion
//! file's name (without folders, with or without `.gz`), the span's start and end in seconds
//! from the take's first frame, and the raw action name (mapped to a class like a file name's).
//! A file named in a cuts file is used only through its cuts; its own label still gives the
//! style and the performer.
//!
//! ```text
//! file,start,end,action
//! 001_01.bvh,1.37,2.67,jump
//! ```

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

pub use crate::clip::Span;

/// One cut: which file, when, and its raw action.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Cut {
    /// The span.
    pub span: Span,
    /// Raw action name.
    pub action: String,
}

/// Every cut of a set of cuts files, by file name (without `.gz`).
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Cuts {
    by_file: BTreeMap<String, Vec<Cut>>,
}

/// Why a cuts file cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum CutsError {
    /// The file cannot be read or a record cannot be parsed.
    #[error("{}: {source}", path.display())]
    Read {
        /// The cuts file.
        path: PathBuf,
        /// The CSV reader's error (it names the line).
        source: csv::Error,
    },
    /// A record's span is not a span.
    #[error("{}, line {line}: {message}", path.display())]
    Invalid {
        /// The cuts file.
        path: PathBuf,
        /// 1-based line.
        line: u64,
        /// What is wrong.
        message: String,
    },
}

#[derive(Deserialize)]
struct Record {
    file: String,
    start: f64,
    end: f64,
    action: String,
}

/// A take's name as cuts name it: no folders, no `.gz`.
fn key(name: &str) -> &str {
    name.strip_suffix(".gz").unwrap_or(name)
}

impl Cuts {
    /// Reads cuts files, in order.
    pub fn read(paths: &[PathBuf]) -> Result<Cuts, CutsError> {
        let mut cuts = Cuts::default();
        for path in paths {
            cuts.read_file(path)?;
        }
        Ok(cuts)
    }

    fn read_file(&mut self, path: &Path) -> Result<(), CutsError> {
        let read = |source| CutsError::Read {
            path: path.to_path_buf(),
            source,
        };
        let mut reader = csv::ReaderBuilder::new()
            .comment(Some(b'#'))
            .trim(csv::Trim::All)
            .from_path(path)
            .map_err(read)?;
        let headers = reader.headers().map_err(read)?.clone();
        for row in reader.records() {
            let row = row.map_err(read)?;
            let line = row.position().map_or(0, csv::Position::line);
            let record: Record = row.deserialize(Some(&headers)).map_err(read)?;
            let invalid = |line: u64, message: String| CutsError::Invalid {
                path: path.to_path_buf(),
                line,
                message,
            };
            let ms = |s: f64| (s * 1000.0).round();
            let (start, end) = (ms(record.start), ms(record.end));
            if !(start >= 0.0 && end > start && end <= u32::MAX as f64) {
                return Err(invalid(
                    line,
                    format!(
                        "span {}..{} s is not a span of a take (0 <= start < end)",
                        record.start, record.end
                    ),
                ));
            }
            if record.action.is_empty() || record.file.is_empty() {
                return Err(invalid(line, "file and action must be named".into()));
            }
            self.by_file
                .entry(key(&record.file).to_string())
                .or_default()
                .push(Cut {
                    span: Span {
                        start_ms: start as u32,
                        end_ms: end as u32,
                    },
                    action: record.action,
                });
        }
        Ok(())
    }

    /// The cuts of the file at `path`, if it has any.
    pub fn of(&self, path: &Path) -> Option<&[Cut]> {
        let name = path.file_name()?.to_str()?;
        self.by_file.get(key(name)).map(Vec::as_slice)
    }

    /// Whether there are no cuts.
    pub fn is_empty(&self) -> bool {
        self.by_file.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(text: &str) -> (tempfile::TempDir, PathBuf) {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("cuts.csv");
        std::fs::write(&path, text).expect("write");
        (dir, path)
    }

    #[test]
    fn reads_cuts_by_file_name_with_or_without_gz() {
        let (_dir, path) = write(
            "# jumps\nfile,start,end,action\n001_01.bvh.gz, 1.37, 2.67, jump\n001_01.bvh,3,4.3,jump\n",
        );
        let cuts = Cuts::read(&[path]).expect("cuts");
        let found = cuts.of(Path::new("/data/001/001_01.bvh.gz")).expect("cuts");
        assert_eq!(found.len(), 2);
        assert_eq!(
            found[0].span,
            Span {
                start_ms: 1370,
                end_ms: 2670
            }
        );
        assert_eq!(found[1].action, "jump");
        assert!(cuts.of(Path::new("001_02.bvh")).is_none());
        // 1.37 s .. 2.67 s at 30 fps: frames 41 ..< 80; clamped to the take's length.
        assert_eq!(found[0].span.frames(30.0, 1000), Some((41, 80)));
        assert_eq!(found[0].span.frames(30.0, 60), Some((41, 60)));
        assert_eq!(found[0].span.frames(30.0, 42), None);
    }

    #[test]
    fn a_backward_span_or_a_missing_column_is_an_error_with_its_line() {
        let (_dir, path) = write("file,start,end,action\na.bvh,1,2,walk\na.bvh,3,2,walk\n");
        let error = Cuts::read(&[path]).expect_err("backward span");
        assert!(error.to_string().contains("line 3"), "{error}");
        let (_dir, path) = write("file,start,end,action\na.bvh,1,walk\n");
        let error = Cuts::read(&[path]).expect_err("short record");
        assert!(matches!(error, CutsError::Read { .. }), "{error}");
        let (_dir, path) = write("file,start,end,action\na.bvh,NaN,2,walk\n");
        assert!(Cuts::read(&[path]).is_err());
    }
}
