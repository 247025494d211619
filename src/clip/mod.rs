//! A clip: a skeleton, its frames and the file they came from.
//!
//! [`Clip::read`] opens `.bvh` and gzipped `.bvh.gz` files alike: gzip is recognised by its
//! magic bytes, not by the name, so a renamed file still reads. An `.amc` (Acclaim motion) is
//! read with its `.asf` skeleton, found as [`acclaim`] says, and an `.asf` alone gives the
//! skeleton with no frames.

pub mod acclaim;
mod error;
pub mod hierarchy;
mod span;
mod text;

pub use error::ClipError;
pub use span::Span;
pub use text::{MAX_DECOMPRESSED, MAX_LINE, max_decompressed, read_maybe_gzipped, read_text};

use std::path::{Path, PathBuf};

use nalgebra::Vector3;

use crate::codec::bvh::{self, BvhWarning, ParseOptions, WriteOptions};
use crate::frame::Motion;
use crate::skeleton::Skeleton;
use crate::skeleton::kinematics::ForwardKinematics;

/// Motion capture read from one file.
#[derive(Debug, Clone, PartialEq)]
pub struct Clip {
    /// The hierarchy.
    pub skeleton: Skeleton,
    /// The frames (with `skeleton.channel_count()` values each) and frame time.
    pub motion: Motion,
    /// The file the clip was read from, if any.
    pub source: Option<PathBuf>,
    /// Oddities the reader accepted (see [`BvhWarning`]).
    pub warnings: Vec<BvhWarning>,
}

impl Clip {
    /// Reads a `.bvh`, `.amc` or `.asf` file (each maybe gzipped) with the default BVH reader
    /// options.
    pub fn read(path: impl AsRef<Path>) -> Result<Clip, ClipError> {
        Clip::read_with(path, &ParseOptions::default())
    }

    /// Reads a `.bvh`, `.amc` or `.asf` file (each maybe gzipped); `options` apply to BVH.
    pub fn read_with(path: impl AsRef<Path>, options: &ParseOptions) -> Result<Clip, ClipError> {
        let path = path.as_ref();
        let acclaim = match acclaim::kind_of(path) {
            acclaim::FileKind::Amc => acclaim::read_amc(path)?,
            acclaim::FileKind::Asf => acclaim::read_asf(path)?,
            acclaim::FileKind::Bvh => return Clip::read_bvh(path, options),
        };
        Ok(Clip::from_parts(acclaim, path))
    }

    /// Reads an AMC file against a given ASF, at `frame_time` seconds a frame.
    pub fn read_acclaim(amc: &Path, asf: &Path, frame_time: f64) -> Result<Clip, ClipError> {
        let parts = acclaim::read_acclaim(amc, asf, frame_time)?;
        Ok(Clip::from_parts(parts, amc))
    }

    fn from_parts((skeleton, motion): (Skeleton, Motion), path: &Path) -> Clip {
        Clip {
            skeleton,
            motion,
            source: Some(path.into()),
            warnings: Vec::new(),
        }
    }

    fn read_bvh(path: &Path, options: &ParseOptions) -> Result<Clip, ClipError> {
        let bytes = read_maybe_gzipped(path)?;
        let parsed = bvh::parse_with(&bytes, options).map_err(|error| ClipError::Bvh {
            path: path.into(),
            error,
        })?;
        Ok(Clip::from_bvh(parsed, Some(path.into())))
    }

    /// A clip from parsed BVH.
    pub fn from_bvh(parsed: bvh::Bvh, source: Option<PathBuf>) -> Clip {
        Clip {
            skeleton: parsed.skeleton,
            motion: parsed.motion,
            source,
            warnings: parsed.warnings,
        }
    }

    /// The file name without folders, or `""` for a clip not read from a file.
    pub fn file_name(&self) -> &str {
        self.source
            .as_deref()
            .and_then(Path::file_name)
            .and_then(|n| n.to_str())
            .unwrap_or("")
    }

    /// Writes the clip as BVH.
    pub fn write(&self, out: impl std::io::Write, options: &WriteOptions) -> std::io::Result<()> {
        bvh::write(out, &self.skeleton, &self.motion, options)
    }

    /// The frames of `span` alone (a cut of a longer take), with the same skeleton and source.
    pub fn excerpt(&self, span: Span) -> Result<Clip, ClipError> {
        let fps = self.motion.fps();
        let Some((first, last)) = span.frames(fps, self.motion.len()) else {
            return Err(ClipError::Span {
                path: self.source.clone().unwrap_or_default(),
                start_s: span.start_ms as f64 / 1000.0,
                end_s: span.end_ms as f64 / 1000.0,
                duration_s: self.motion.duration(),
            });
        };
        Ok(Clip {
            skeleton: self.skeleton.clone(),
            motion: self.motion.excerpt(first, last),
            source: self.source.clone(),
            warnings: self.warnings.clone(),
        })
    }

    /// The global position of `joint` in every frame, composed through all its ancestors (so a
    /// dummy root above the hips, such as Bandai's `joint_Root` or CC's `RL_BoneRoot`, moves it).
    pub fn trajectory(&self, joint: usize) -> Vec<Vector3<f64>> {
        let fk = ForwardKinematics::new(&self.skeleton);
        self.motion
            .frames()
            .map(|frame| fk.solve_joint(frame, joint).1)
            .collect()
    }
}

/// Total length of a path: the sum of distances between consecutive points.
pub fn path_length(points: &[Vector3<f64>]) -> f64 {
    points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    const TEXT: &str = "HIERARCHY\nROOT R\n{\n OFFSET 0 0 0\n CHANNELS 1 Zposition\n \
        JOINT H\n {\n  OFFSET 0 90 0\n  CHANNELS 1 Xposition\n }\n}\nMOTION\nFrames: 3\n\
        Frame Time: 0.5\n0 0\n3 4\n3 4\n";

    #[test]
    fn reads_plain_and_gzipped_files_alike_and_composes_the_dummy_root() {
        let dir = tempfile::tempdir().unwrap();
        let plain = dir.path().join("a.bvh");
        std::fs::write(&plain, TEXT).unwrap();
        // A gzipped file with a misleading name still reads.
        let gz = dir.path().join("b.bvh");
        let mut encoder =
            flate2::write::GzEncoder::new(std::fs::File::create(&gz).unwrap(), Default::default());
        encoder.write_all(TEXT.as_bytes()).unwrap();
        encoder.finish().unwrap();
        let a = Clip::read(&plain).unwrap();
        let b = Clip::read(&gz).unwrap();
        assert_eq!(
            (a.skeleton.clone(), a.motion.clone()),
            (b.skeleton, b.motion)
        );
        assert_eq!(a.file_name(), "a.bvh");
        let path = a.trajectory(1);
        assert_eq!(path[1], Vector3::new(4.0, 90.0, 3.0));
        assert_eq!(path_length(&path), 5.0);
    }

    #[test]
    fn errors_carry_the_path() {
        let dir = tempfile::tempdir().unwrap();
        let bad = dir.path().join("bad.bvh");
        std::fs::write(&bad, "HIERARCHY\nROOT\n").unwrap();
        let message = Clip::read(&bad).unwrap_err().to_string();
        assert!(
            message.ends_with("bad.bvh:2:5: missing joint name"),
            "{message}"
        );
        let gz = dir.path().join("bad.bvh.gz");
        std::fs::write(&gz, [0x1f, 0x8b, 1, 2, 3]).unwrap();
        assert!(matches!(Clip::read(&gz), Err(ClipError::Gzip { .. })));
        assert!(matches!(
            Clip::read(dir.path().join("none")),
            Err(ClipError::Io { .. })
        ));
    }
}
