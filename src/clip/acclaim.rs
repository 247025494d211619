//! Reading `.amc` motion with its `.asf` skeleton (and `.asf` alone) for [`super::Clip`].
//!
//! An AMC file does not name its skeleton in a form a program can use, so the ASF is found:
//! 1. the one given for the whole run ([`use_acclaim`], the command line's `--asf`);
//! 2. beside the AMC with the same stem (`walk.amc` → `walk.asf`, gzipped or not);
//! 3. the only ASF in the AMC's folder;
//! 4. the ASF in that folder whose stem begins the AMC's name before a `_` (`01_05.amc` →
//!    `01.asf`, CMU's naming; `HDM_bd_squat1Reps_001_120.amc` → `HDM_bd.asf`, HDM05's), the
//!    longest such stem if several do.
//!
//! AMC files do not carry a frame rate: 120 frames a second (CMU's and HDM05's) unless the run
//! says otherwise (`--amc-fps`).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use super::error::ClipError;
use super::text::read_maybe_gzipped;
use crate::codec::acclaim::{self, AcclaimFile, DEFAULT_FRAME_TIME};
use crate::frame::Motion;
use crate::skeleton::Skeleton;

/// Settings for every AMC read in this run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AcclaimOptions {
    /// The skeleton for every AMC, instead of looking for one beside it.
    pub asf: Option<PathBuf>,
    /// Seconds per AMC frame (default 1/120).
    pub frame_time: Option<f64>,
}

static OPTIONS: OnceLock<AcclaimOptions> = OnceLock::new();

/// Sets the AMC settings for the rest of the run; only the first call counts (the command line
/// makes it once, before reading anything). Returns whether it was the first.
pub fn use_acclaim(options: AcclaimOptions) -> bool {
    OPTIONS.set(options).is_ok()
}

fn options() -> &'static AcclaimOptions {
    OPTIONS.get_or_init(AcclaimOptions::default)
}

/// The kind of motion file a path names, by its extension (ignoring case and a `.gz`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileKind {
    /// `.bvh` or anything else.
    Bvh,
    /// `.amc`.
    Amc,
    /// `.asf`.
    Asf,
}

/// Which reader a path goes to.
pub fn kind_of(path: &Path) -> FileKind {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let name = name.strip_suffix(".gz").unwrap_or(&name);
    if name.ends_with(".amc") {
        FileKind::Amc
    } else if name.ends_with(".asf") {
        FileKind::Asf
    } else {
        FileKind::Bvh
    }
}

/// The file name without `.gz` and the given extension (`walk.amc.gz` → `walk`).
fn stem(path: &Path) -> String {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let name = name
        .strip_suffix(".gz")
        .or_else(|| name.strip_suffix(".GZ"))
        .unwrap_or(&name);
    match name.rfind('.') {
        Some(dot) => name[..dot].to_string(),
        None => name.to_string(),
    }
}

/// The ASF for an AMC file (see the module doc for the order), or why none was found.
pub fn find_asf(amc: &Path) -> Result<PathBuf, ClipError> {
    if let Some(asf) = &options().asf {
        return Ok(asf.clone());
    }
    let folder = match amc.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let io = |source| ClipError::Io {
        path: folder.clone(),
        source,
    };
    let mut candidates: Vec<PathBuf> = std::fs::read_dir(&folder)
        .map_err(io)?
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|p| kind_of(p) == FileKind::Asf && p.is_file())
        .collect();
    candidates.sort();
    let own = stem(amc);
    let same = candidates.iter().find(|c| stem(c) == own);
    let prefix = candidates
        .iter()
        .filter(|c| {
            let s = stem(c);
            own.len() > s.len() && own.starts_with(&s) && own[s.len()..].starts_with('_')
        })
        .max_by_key(|c| stem(c).len());
    match (same, candidates.as_slice(), prefix) {
        (Some(asf), _, _) => Ok(asf.clone()),
        (None, [only], _) => Ok(only.clone()),
        (None, _, Some(asf)) => Ok(asf.clone()),
        (None, found, None) => Err(ClipError::NoAsf {
            path: amc.into(),
            found: found.len(),
        }),
    }
}

fn acclaim_error(path: &Path, error: acclaim::AcclaimError) -> ClipError {
    ClipError::Acclaim {
        path: path.into(),
        error,
    }
}

/// Reads an AMC file with the ASF found for it (see [`find_asf`]).
pub fn read_amc(amc: &Path) -> Result<(Skeleton, Motion), ClipError> {
    let asf = find_asf(amc)?;
    let frame_time = options().frame_time.unwrap_or(DEFAULT_FRAME_TIME);
    read_acclaim(amc, &asf, frame_time)
}

/// Reads an AMC file against a given ASF, at `frame_time` seconds a frame.
pub fn read_acclaim(
    amc: &Path,
    asf: &Path,
    frame_time: f64,
) -> Result<(Skeleton, Motion), ClipError> {
    let asf_bytes = read_maybe_gzipped(asf)?;
    let amc_bytes = read_maybe_gzipped(amc)?;
    acclaim::read(&asf_bytes, &amc_bytes, frame_time).map_err(|e| match e.file {
        AcclaimFile::Asf => acclaim_error(asf, e),
        AcclaimFile::Amc => acclaim_error(amc, e),
    })
}

/// Reads an ASF file alone: its skeleton and no frames.
pub fn read_asf(path: &Path) -> Result<(Skeleton, Motion), ClipError> {
    let bytes = read_maybe_gzipped(path)?;
    let asf = acclaim::parse_asf(&bytes).map_err(|e| acclaim_error(path, e))?;
    let skeleton = acclaim::convert::skeleton(&asf).map_err(|e| acclaim_error(path, e))?;
    let frame_time = options().frame_time.unwrap_or(DEFAULT_FRAME_TIME);
    let motion = Motion::new(frame_time, skeleton.channel_count(), Vec::new()).map_err(|e| {
        let error = acclaim::convert::invalid(AcclaimFile::Asf, e.to_string());
        acclaim_error(path, error)
    })?;
    Ok((skeleton, motion))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_and_stems_ignore_case_and_gzip() {
        assert_eq!(kind_of(Path::new("a/HDM_bd_x_120.AMC.gz")), FileKind::Amc);
        assert_eq!(kind_of(Path::new("HDM_bd.asf.gz")), FileKind::Asf);
        assert_eq!(kind_of(Path::new("walk.bvh")), FileKind::Bvh);
        assert_eq!(stem(Path::new("a/01_05.amc.gz")), "01_05");
    }

    #[test]
    fn the_asf_is_found_by_stem_then_alone_then_by_prefix() {
        let dir = tempfile::tempdir().unwrap();
        let touch = |name: &str| std::fs::write(dir.path().join(name), "").unwrap();
        let amc = dir.path().join("HDM_bd_squat_001_120.amc.gz");
        assert!(matches!(
            find_asf(&amc),
            Err(ClipError::NoAsf { found: 0, .. })
        ));
        touch("other.asf");
        assert_eq!(find_asf(&amc).unwrap(), dir.path().join("other.asf"));
        touch("HDM.asf");
        touch("HDM_bd.asf.gz");
        assert_eq!(find_asf(&amc).unwrap(), dir.path().join("HDM_bd.asf.gz"));
        touch("HDM_bd_squat_001_120.asf");
        assert_eq!(
            find_asf(&amc).unwrap(),
            dir.path().join("HDM_bd_squat_001_120.asf")
        );
        let lone = dir.path().join("zzz.amc");
        assert!(matches!(
            find_asf(&lone),
            Err(ClipError::NoAsf { found: 4, .. })
        ));
    }
}
