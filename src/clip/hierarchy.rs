//! A skeleton from a hierarchy's text alone, as a performer sends it over the wire
//! (`/motif/skeleton`, `docs/PROTOCOL.md`): a BVH `HIERARCHY` (its `MOTION` section and frames,
//! if any, are read and dropped) or an Acclaim ASF file. Which one is told by the first word.

use crate::codec::acclaim::{self, AcclaimError};
use crate::codec::bvh::{self, BvhError};
use crate::skeleton::Skeleton;

/// The most text a hierarchy may have: 1 MiB (a datagram holds at most 64 KiB; the 101-joint
/// Character Creator hierarchy of `replay/cmu/007_01.bvh.gz` is 34.5 KB).
pub const MAX_HIERARCHY: usize = 1 << 20;

/// Why a hierarchy's text gave no skeleton.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HierarchyError {
    /// More text than [`MAX_HIERARCHY`].
    #[error("a hierarchy of {0} bytes is longer than the {MAX_HIERARCHY} a hierarchy may have")]
    TooLong(usize),
    /// BVH text (it starts `HIERARCHY`) that does not read.
    #[error("BVH hierarchy: {0}")]
    Bvh(#[from] BvhError),
    /// ASF text (anything else) that does not read.
    #[error("ASF: {0}")]
    Asf(#[from] AcclaimError),
}

/// The skeleton of a BVH hierarchy's text or of an ASF file's.
pub fn skeleton_of_text(text: &str) -> Result<Skeleton, HierarchyError> {
    if text.len() > MAX_HIERARCHY {
        return Err(HierarchyError::TooLong(text.len()));
    }
    let first = text
        .trim_start_matches('\u{feff}')
        .split_whitespace()
        .next();
    if !first.is_some_and(|w| w.eq_ignore_ascii_case("HIERARCHY")) {
        let asf = acclaim::parse_asf(text.as_bytes())?;
        return Ok(acclaim::convert::skeleton(&asf)?);
    }
    let has_motion = text
        .split_whitespace()
        .any(|w| w.eq_ignore_ascii_case("MOTION"));
    if has_motion {
        return Ok(bvh::parse(text)?.skeleton);
    }
    // No frames: the reader wants a MOTION section, so an empty one is added after the text (the
    // text's own lines and columns are unchanged in any error).
    let whole = format!("{text}\nMOTION\nFrames: 0\nFrame Time: 0.008333\n");
    Ok(bvh::parse(&whole)?.skeleton)
}

/// `skeleton` as BVH text with no frames: what a sender puts in `/motif/skeleton`.
pub fn bvh_text(skeleton: &Skeleton) -> String {
    let none = crate::frame::Motion::empty(skeleton.channel_count());
    bvh::to_string(skeleton, &none, &bvh::WriteOptions::default())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codec::bvh::WriteOptions;

    const TINY: &str = "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition \
        Yposition Zposition Zrotation Xrotation Yrotation\n  JOINT Spine\n  {\n    OFFSET 0 10 0\n    \
        CHANNELS 3 Zrotation Xrotation Yrotation\n    End Site\n    {\n      OFFSET 0 10 0\n    }\n  \
        }\n}\n";

    #[test]
    fn a_bvh_hierarchy_reads_with_or_without_its_motion() {
        let bare = skeleton_of_text(TINY).unwrap();
        assert_eq!((bare.joints().len(), bare.channel_count()), (2, 9));
        let motion = crate::frame::Motion::new(1.0 / 120.0, 9, vec![0.5; 18]).unwrap();
        let whole = bvh::to_string(&bare, &motion, &WriteOptions::default());
        assert_eq!(skeleton_of_text(&whole).unwrap(), bare);
        assert_eq!(skeleton_of_text(&bvh_text(&bare)).unwrap(), bare);
    }

    #[test]
    fn bad_text_says_where_and_what() {
        let broken = TINY.replace(
            "OFFSET 0 10 0\n    CHANNELS",
            "OFFSET 0 ten 0\n    CHANNELS",
        );
        let e = skeleton_of_text(&broken).unwrap_err();
        assert!(matches!(e, HierarchyError::Bvh(_)), "{e}");
        assert!(e.to_string().contains("8:14: expected a number"), "{e}");
        let e = skeleton_of_text(":version 1.10\n:bonedata\n  begin\n").unwrap_err();
        assert!(matches!(e, HierarchyError::Asf(_)), "{e}");
        let long = "x".repeat(MAX_HIERARCHY + 1);
        assert_eq!(
            skeleton_of_text(&long).unwrap_err(),
            HierarchyError::TooLong(MAX_HIERARCHY + 1)
        );
    }
}
