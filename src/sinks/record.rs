//! Recording what a performer sent: `{name}.bvh` (the performer's skeleton and every frame taken
//! into its pipeline, values written exactly) and `{name}.frames.csv` (per frame: the sender's
//! number, capture time and arrival time), so `motif replay {name}.bvh` sends the same frames
//! with the same numbers and times and the engine gives the same events.
//!
//! Rows are streamed to `{name}.rows.tmp` as they come (a long session is not held in memory);
//! [`Recorder::finish`] writes the BVH around them once the count and rate are known.

use std::fs::File;
use std::io::{self, BufRead, BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::codec::bvh::{self, Precision, WriteOptions};
use crate::frame::Motion;
use crate::pipeline::Restyled;
use crate::pipeline::input::Input;
use crate::skeleton::Skeleton;

/// The sidecar file next to a recorded BVH.
pub fn sidecar_path(bvh: &Path) -> PathBuf {
    let name = bvh.file_name().and_then(|n| n.to_str()).unwrap_or("");
    let stem = name
        .strip_suffix(".bvh.gz")
        .or_else(|| name.strip_suffix(".bvh"))
        .unwrap_or(name);
    bvh.with_file_name(format!("{stem}.frames.csv"))
}

/// A file name for a performer: letters, digits, `-` and `_` kept, anything else `_`.
pub fn file_stem(performer: &str) -> String {
    performer
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The file stems a run has given out, so two performers never share a file: `a/b` and
/// `a_b` both make the stem `a_b`, and a performer retired and back again records anew. A
/// stem already given (compared without case, for file systems that ignore it) gets `-2`,
/// `-3`, … after it.
#[derive(Debug, Default)]
pub struct Stems {
    given: std::collections::HashSet<String>,
}

impl Stems {
    /// A stem for `performer` that no earlier performer of this run has.
    pub fn claim(&mut self, performer: &str) -> String {
        let base = file_stem(performer);
        let mut stem = base.clone();
        let mut n = 1;
        while !self.given.insert(stem.to_lowercase()) {
            n += 1;
            stem = format!("{base}-{n}");
        }
        stem
    }
}

/// One performer's recording.
pub struct Recorder {
    bvh: PathBuf,
    rows_path: PathBuf,
    rows: BufWriter<File>,
    sidecar: BufWriter<File>,
    skeleton: Skeleton,
    count: u64,
    number: ryu::Buffer,
}

impl Recorder {
    /// Starts recording `performer` into `dir` (created if needed).
    pub fn new(dir: &Path, performer: &str, skeleton: &Skeleton) -> io::Result<Recorder> {
        Recorder::named(dir, &file_stem(performer), skeleton)
    }

    /// Starts recording into `dir/{stem}.bvh` (and its sidecar).
    pub fn named(dir: &Path, stem: &str, skeleton: &Skeleton) -> io::Result<Recorder> {
        std::fs::create_dir_all(dir)?;
        let bvh = dir.join(format!("{stem}.bvh"));
        let rows_path = dir.join(format!("{stem}.rows.tmp"));
        let rows = BufWriter::new(File::create(&rows_path)?);
        let mut sidecar = BufWriter::new(File::create(sidecar_path(&bvh))?);
        writeln!(sidecar, "number,capture_time,arrival_s")?;
        Ok(Recorder {
            bvh,
            rows_path,
            rows,
            sidecar,
            skeleton: skeleton.clone(),
            count: 0,
            number: ryu::Buffer::new(),
        })
    }

    /// Appends one frame stamped with its number and times.
    pub fn push_values(&mut self, stamp: Stamp, values: &[f64]) -> io::Result<()> {
        for (i, v) in values.iter().enumerate() {
            if i > 0 {
                self.rows.write_all(b" ")?;
            }
            self.rows.write_all(self.number.format(*v).as_bytes())?;
        }
        self.rows.write_all(b"\n")?;
        match stamp.capture_time {
            Some(t) => writeln!(self.sidecar, "{},{t},{}", stamp.number, stamp.arrival)?,
            None => writeln!(self.sidecar, "{},,{}", stamp.number, stamp.arrival)?,
        }
        self.count += 1;
        Ok(())
    }

    /// Writes `{name}.bvh` at `fps` and removes the temporary rows; returns the BVH's path.
    pub fn finish(mut self, fps: f64) -> io::Result<PathBuf> {
        self.rows.flush()?;
        self.sidecar.flush()?;
        let channels = self.skeleton.channel_count();
        let empty = Motion::new(1.0 / fps, channels, Vec::new())
            .map_err(|e| io::Error::new(io::ErrorKind::InvalidInput, e.to_string()))?;
        let text = bvh::to_string(
            &self.skeleton,
            &empty,
            &WriteOptions {
                precision: Precision::Exact,
            },
        );
        let hierarchy = text.split("MOTION").next().unwrap_or("");
        let mut out = BufWriter::new(File::create(&self.bvh)?);
        out.write_all(hierarchy.as_bytes())?;
        writeln!(out, "MOTION")?;
        writeln!(out, "Frames: {}", self.count)?;
        writeln!(out, "Frame Time: {}", self.number.format(1.0 / fps))?;
        let rows = io::BufReader::new(File::open(&self.rows_path)?);
        for line in rows.lines() {
            writeln!(out, "{}", line?)?;
        }
        out.flush()?;
        std::fs::remove_file(&self.rows_path)?;
        Ok(self.bvh)
    }
}

/// One row of a sidecar.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stamp {
    /// The sender's frame number.
    pub number: u64,
    /// Capture time, if the sender gave one.
    pub capture_time: Option<f64>,
    /// Arrival time (seconds on the engine's clock).
    pub arrival: f64,
}

impl From<&Input> for Stamp {
    fn from(input: &Input) -> Stamp {
        Stamp {
            number: input.number,
            capture_time: input.capture_time,
            arrival: input.arrival,
        }
    }
}

impl From<&Restyled> for Stamp {
    fn from(frame: &Restyled) -> Stamp {
        Stamp {
            number: frame.number,
            capture_time: frame.capture_time,
            arrival: frame.arrival,
        }
    }
}

/// Reads a sidecar written by [`Recorder`].
pub fn read_sidecar(path: &Path) -> io::Result<Vec<Stamp>> {
    let bad = |line: usize, what: &str| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!("{}:{line}: {what}", path.display()),
        )
    };
    let mut stamps = Vec::new();
    for (i, line) in io::BufReader::new(File::open(path)?)
        .lines()
        .enumerate()
        .skip(1)
    {
        let line = line?;
        let mut parts = line.split(',');
        let (Some(n), Some(c), Some(a), None) =
            (parts.next(), parts.next(), parts.next(), parts.next())
        else {
            return Err(bad(i + 1, "expected number,capture_time,arrival_s"));
        };
        let number = n.parse().map_err(|_| bad(i + 1, "bad frame number"))?;
        let capture_time = if c.is_empty() {
            None
        } else {
            Some(c.parse().map_err(|_| bad(i + 1, "bad capture time"))?)
        };
        let arrival = a.parse().map_err(|_| bad(i + 1, "bad arrival time"))?;
        stamps.push(Stamp {
            number,
            capture_time,
            arrival,
        });
    }
    Ok(stamps)
}
