//! What `motif inspect` reports about a clip: size, rate, duration, skeleton and label.

use serde::Serialize;

use crate::clip::{Clip, path_length};
use crate::dataset::labels::{Label, LabelSchemes};
use crate::frame::nominal_fps;
use crate::skeleton::canonical::{CanonicalJoint, CanonicalMaps, Found};

/// One joint, for the `--joints` listing.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointSummary {
    /// The joint's name.
    pub name: String,
    /// Depth below its root (0 for a root).
    pub depth: usize,
    /// Its channels in file order (`Zrotation Xrotation Yrotation`).
    pub channels: Vec<&'static str>,
    /// The canonical part it plays, if any.
    pub canonical: Option<&'static str>,
    /// How that part was found: `named in map <name>`, or the shape rule that placed it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub found: Option<String>,
}

/// A clip's summary. Serialised as the `--json` output.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClipSummary {
    /// The path as given.
    pub file: String,
    /// Number of joints (end sites not counted).
    pub joints: usize,
    /// Number of end sites.
    pub end_sites: usize,
    /// Values per frame.
    pub channels: usize,
    /// Number of frames.
    pub frames: usize,
    /// Seconds between frames, as the file states it.
    pub frame_time: f64,
    /// Frames per second, snapped to the nominal rate (`0.008333` s → 120).
    pub fps: f64,
    /// frames × frame time, in seconds.
    pub duration_s: f64,
    /// The canonical joint map that fits the skeleton (`bandai`, `cmu`, `character-creator`).
    pub skeleton: Option<String>,
    /// For a map found from the skeleton's shape: the up axis, unit and how left and right
    /// were told apart.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mapping: Option<String>,
    /// The joint whose path is measured: the canonical hips, else the first root.
    pub root_joint: String,
    /// Length of that joint's path over the clip, in the file's length unit, composed through
    /// any dummy root above it.
    pub root_path_length: f64,
    /// What the file name says, or null.
    pub label: Option<Label>,
    /// Oddities the reader accepted.
    pub warnings: Vec<String>,
    /// Every joint, when asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joint_list: Option<Vec<JointSummary>>,
}

impl ClipSummary {
    /// Summarises `clip`; `file` is the path as the user gave it.
    pub fn new(
        clip: &Clip,
        file: &str,
        maps: &CanonicalMaps,
        schemes: &LabelSchemes,
        with_joints: bool,
    ) -> ClipSummary {
        let canonical = maps.resolve_with(&clip.skeleton, Some(&clip.motion)).ok();
        let root = canonical
            .as_ref()
            .and_then(|m| m.get(CanonicalJoint::Hips))
            .unwrap_or(0);
        let joints = clip.skeleton.joints();
        let root_path_length = if joints.is_empty() {
            0.0
        } else {
            path_length(&clip.trajectory(root))
        };
        let part = |i: usize| {
            let map = canonical.as_ref()?;
            CanonicalJoint::ALL
                .into_iter()
                .find(|c| map.get(*c) == Some(i))
        };
        let joint_list = with_joints.then(|| {
            joints
                .iter()
                .enumerate()
                .map(|(i, joint)| JointSummary {
                    name: joint.name.clone(),
                    depth: clip.skeleton.depth(i),
                    channels: joint.channels.iter().map(|c| c.bvh_name()).collect(),
                    canonical: part(i).map(|c| c.name()),
                    found: canonical.as_ref().zip(part(i)).and_then(|(m, c)| m.how(c)),
                })
                .collect()
        });
        let label = clip.source.as_deref().and_then(|p| schemes.label(p));
        ClipSummary {
            file: file.to_string(),
            joints: joints.len(),
            end_sites: clip.skeleton.end_site_count(),
            channels: clip.skeleton.channel_count(),
            frames: clip.motion.len(),
            frame_time: clip.motion.frame_time(),
            fps: nominal_fps(clip.motion.fps()),
            duration_s: clip.motion.duration(),
            mapping: canonical.as_ref().and_then(|m| match &m.found {
                Found::Named => None,
                Found::Shape(auto) => Some(format!(
                    "from its shape: up {:?}, {} cm a unit (guessed from the legs), left and \
                     right by {}",
                    auto.up.axis().letter(),
                    auto.length_unit_cm,
                    auto.sides_by
                )),
            }),
            skeleton: canonical.map(|m| m.name),
            root_joint: joints.get(root).map(|j| j.name.clone()).unwrap_or_default(),
            root_path_length,
            label,
            warnings: clip.warnings.iter().map(ToString::to_string).collect(),
            joint_list,
        }
    }

    /// The human-readable report.
    pub fn to_text(&self) -> String {
        use std::fmt::Write as _;
        let mut s = String::new();
        let none = "-".to_string();
        // Writing to a String cannot fail.
        let _ = writeln!(s, "file:        {}", self.file);
        let _ = writeln!(
            s,
            "skeleton:    {} joints, {} end sites ({})",
            self.joints,
            self.end_sites,
            self.skeleton.as_ref().unwrap_or(&"unknown map".to_string())
        );
        if let Some(mapping) = &self.mapping {
            let _ = writeln!(s, "mapping:     {mapping}");
        }
        let _ = writeln!(s, "channels:    {} per frame", self.channels);
        let _ = writeln!(s, "frames:      {}", self.frames);
        let _ = writeln!(s, "frame time:  {} s ({} fps)", self.frame_time, self.fps);
        let _ = writeln!(s, "duration:    {:.3} s", self.duration_s);
        let _ = writeln!(
            s,
            "root path:   {:.2} (file units, joint {})",
            self.root_path_length, self.root_joint
        );
        match &self.label {
            Some(l) => {
                let _ = writeln!(
                    s,
                    "label:       action {}, style {}{}, take {} (scheme {})",
                    l.action.as_ref().unwrap_or(&none),
                    l.style.as_ref().unwrap_or(&none),
                    match (&l.raw_style, &l.style) {
                        (Some(raw), Some(style)) if raw != style => format!(" (file: {raw})"),
                        _ => String::new(),
                    },
                    l.take.as_ref().unwrap_or(&none),
                    l.scheme
                );
                if let Some(d) = &l.description {
                    let _ = writeln!(s, "description: {d}");
                }
            }
            None => {
                let _ = writeln!(s, "label:       none (no scheme matches the file name)");
            }
        }
        for w in &self.warnings {
            let _ = writeln!(s, "warning:     {w}");
        }
        for j in self.joint_list.iter().flatten() {
            let _ = writeln!(
                s,
                "  {}{}{}  [{}]{}",
                "  ".repeat(j.depth),
                j.name,
                j.canonical.map(|c| format!(" = {c}")).unwrap_or_default(),
                j.channels.join(" "),
                j.found
                    .as_ref()
                    .map(|f| format!("  ({f})"))
                    .unwrap_or_default()
            );
        }
        s
    }
}
