//! Labelled clips on disk: list a folder's motion files with the labels their names give.
//!
//! [`scan`] walks a folder (recursively, in sorted order) for `.bvh` and `.amc` files (each
//! maybe gzipped; an `.amc` is read with its `.asf`, see [`crate::clip::acclaim`]) and labels
//! each with [`labels::LabelSchemes`]; it reads no motion, so listing 2,500 files is fast.
//! [`Entry::read`] loads one clip when it is needed.

pub mod cuts;
pub mod labels;
pub mod selection;

use std::path::{Path, PathBuf};

use crate::clip::{Clip, ClipError};
use labels::{Label, LabelSchemes};

/// One motion file of a data set.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Entry {
    /// The file.
    pub path: PathBuf,
    /// What its name says, if a scheme matches.
    pub label: Option<Label>,
}

impl Entry {
    /// Reads the clip.
    pub fn read(&self) -> Result<Clip, ClipError> {
        Clip::read(&self.path)
    }
}

/// Whether a path names a motion file: `.bvh` or `.amc`, maybe `.gz`, any case.
pub fn is_motion_path(path: &Path) -> bool {
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let name = name.strip_suffix(".gz").unwrap_or(&name);
    name.ends_with(".bvh") || name.ends_with(".amc")
}

/// A folder that could not be listed.
#[derive(Debug, thiserror::Error)]
#[error("{}: {source}", path.display())]
pub struct ScanError {
    /// The folder or file that failed.
    pub path: PathBuf,
    /// The underlying error.
    pub source: walkdir::Error,
}

/// Every motion file under `root`, sorted by path, with its label.
pub fn scan(root: &Path, schemes: &LabelSchemes) -> Result<Vec<Entry>, ScanError> {
    let mut entries = Vec::new();
    for item in walkdir::WalkDir::new(root)
        .follow_links(true)
        .sort_by_file_name()
    {
        let item = item.map_err(|source| ScanError {
            path: source.path().unwrap_or(root).to_path_buf(),
            source,
        })?;
        if item.file_type().is_file() && is_motion_path(item.path()) {
            let path = item.into_path();
            let label = schemes.label(&path);
            entries.push(Entry { path, label });
        }
    }
    Ok(entries)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scan_lists_bvh_files_recursively_in_order_with_labels() {
        let dir = tempfile::tempdir().unwrap();
        let sub = dir.path().join("data");
        std::fs::create_dir(&sub).unwrap();
        for name in [
            "dataset-2_run_active_002.bvh.gz",
            "dataset-2_run_active_001.bvh",
            "x.json.gz",
        ] {
            std::fs::write(sub.join(name), "").unwrap();
        }
        std::fs::write(dir.path().join("other.BVH"), "").unwrap();
        let entries = scan(dir.path(), &LabelSchemes::builtin()).unwrap();
        let names: Vec<_> = entries
            .iter()
            .map(|e| e.path.file_name().unwrap().to_str().unwrap())
            .collect();
        assert_eq!(
            names,
            [
                "dataset-2_run_active_001.bvh",
                "dataset-2_run_active_002.bvh.gz",
                "other.BVH"
            ]
        );
        assert_eq!(
            entries[1].label.as_ref().unwrap().take.as_deref(),
            Some("002")
        );
        assert_eq!(entries[2].label, None);
        assert!(scan(&dir.path().join("missing"), &LabelSchemes::builtin()).is_err());
    }
}
