//! The BVH writer: a skeleton and its motion to any `io::Write`, in the layout most tools read
//! (tab indents, `End Site` as a joint's last child, one frame per line).

use std::io::{self, Write};

use crate::frame::Motion;
use nalgebra::Vector3;

use crate::skeleton::{Joint, Skeleton};

/// How numbers (offsets and motion values) are written. The frame time is always written in
/// full (shortest exact form, up to 17 significant digits), since rounding it would shift every
/// timestamp of a long clip.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Precision {
    /// A fixed number of decimals (`12.345600`). Reading back gives each value rounded to
    /// that many decimals.
    Decimals(u8),
    /// The shortest text that reads back to the identical `f64` (`5.1072e-6`, `90.2704`).
    Exact,
}

impl Default for Precision {
    /// Six decimals, as most exporters write.
    fn default() -> Self {
        Precision::Decimals(6)
    }
}

/// Writer settings.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct WriteOptions {
    /// How offsets and motion values are written.
    pub precision: Precision,
}

/// Formats numbers into a reused buffer.
struct NumberFormat {
    precision: Precision,
    ryu: ryu::Buffer,
    text: String,
}

impl NumberFormat {
    fn write(&mut self, out: &mut impl Write, value: f64) -> io::Result<()> {
        match self.precision {
            Precision::Exact => out.write_all(self.ryu.format(value).as_bytes()),
            Precision::Decimals(d) => {
                use std::fmt::Write as _;
                self.text.clear();
                // Writing to a String cannot fail.
                let _ = write!(self.text, "{value:.*}", usize::from(d));
                out.write_all(self.text.as_bytes())
            }
        }
    }
}

fn indent(out: &mut impl Write, depth: usize) -> io::Result<()> {
    for _ in 0..depth {
        out.write_all(b"\t")?;
    }
    Ok(())
}

fn write_offset(
    out: &mut impl Write,
    number: &mut NumberFormat,
    offset: &Vector3<f64>,
    depth: usize,
) -> io::Result<()> {
    indent(out, depth)?;
    out.write_all(b"OFFSET")?;
    for v in offset.iter() {
        out.write_all(b" ")?;
        number.write(out, *v)?;
    }
    out.write_all(b"\n")
}

/// Writes a joint's end site, if any, and its closing brace.
fn close_joint(
    out: &mut impl Write,
    number: &mut NumberFormat,
    joint: &Joint,
    depth: usize,
) -> io::Result<()> {
    if let Some(site) = &joint.end_site {
        indent(out, depth + 1)?;
        out.write_all(b"End Site\n")?;
        indent(out, depth + 1)?;
        out.write_all(b"{\n")?;
        write_offset(out, number, site, depth + 2)?;
        indent(out, depth + 1)?;
        out.write_all(b"}\n")?;
    }
    indent(out, depth)?;
    out.write_all(b"}\n")
}

/// Writes `skeleton` and `motion` as BVH text.
///
/// The caller makes sure `motion` has the skeleton's channel count (a [`crate::clip::Clip`]
/// always does); if it does not, this returns an `InvalidInput` error before writing.
pub fn write(
    mut out: impl Write,
    skeleton: &Skeleton,
    motion: &Motion,
    options: &WriteOptions,
) -> io::Result<()> {
    if motion.channels() != skeleton.channel_count() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "motion has {} channels but the skeleton has {}",
                motion.channels(),
                skeleton.channel_count()
            ),
        ));
    }
    let mut number = NumberFormat {
        precision: options.precision,
        ryu: ryu::Buffer::new(),
        text: String::new(),
    };
    let out = &mut out;
    out.write_all(b"HIERARCHY\n")?;
    // Joints are in pre-order; `open` holds the chain from the current root to the last joint.
    let mut open: Vec<usize> = Vec::new();
    let joints = skeleton.joints();
    for (index, joint) in joints.iter().enumerate() {
        while open.last().is_some_and(|&top| Some(top) != joint.parent) {
            let top = open.pop().unwrap_or_default();
            close_joint(out, &mut number, &joints[top], open.len())?;
        }
        let depth = open.len();
        indent(out, depth)?;
        out.write_all(if joint.parent.is_none() {
            b"ROOT "
        } else {
            b"JOINT "
        })?;
        out.write_all(joint.name.as_bytes())?;
        out.write_all(b"\n")?;
        indent(out, depth)?;
        out.write_all(b"{\n")?;
        write_offset(out, &mut number, &joint.offset, depth + 1)?;
        indent(out, depth + 1)?;
        write!(out, "CHANNELS {}", joint.channels.len())?;
        for channel in &joint.channels {
            out.write_all(b" ")?;
            out.write_all(channel.bvh_name().as_bytes())?;
        }
        out.write_all(b"\n")?;
        open.push(index);
    }
    while let Some(top) = open.pop() {
        close_joint(out, &mut number, &joints[top], open.len())?;
    }
    write!(out, "MOTION\nFrames: {}\nFrame Time: ", motion.len())?;
    out.write_all(ryu::Buffer::new().format(motion.frame_time()).as_bytes())?;
    out.write_all(b"\n")?;
    for frame in motion.frames() {
        for (i, v) in frame.iter().enumerate() {
            if i > 0 {
                out.write_all(b" ")?;
            }
            number.write(out, *v)?;
        }
        out.write_all(b"\n")?;
    }
    out.flush()
}

/// [`write()`] into a `String`.
pub fn to_string(skeleton: &Skeleton, motion: &Motion, options: &WriteOptions) -> String {
    let mut bytes = Vec::new();
    // Writing to a Vec only fails on a channel mismatch, which yields the empty string here.
    if write(&mut bytes, skeleton, motion, options).is_err() {
        return String::new();
    }
    // The writer emits joint names (valid UTF-8 Strings) and ASCII only.
    String::from_utf8(bytes).unwrap_or_default()
}
