//! The recorder sink: one thread that writes every recording ([`Recorder`]: each performer's
//! frames as received, and its restyled frames), so no worker writes a file.
//!
//! A worker hands each frame to its performer's [`Tap`], which copies the values into a buffer
//! the thread gives back once written, and sends it on a bounded queue. When the queue is full
//! the worker waits: a recording never loses a frame (a disk slower than the stream slows the
//! performers down, and their own queues then count what they drop). Each recording is
//! finished (its BVH written around the streamed rows) when its tap is, and
//! [`Recordings::finish`] returns once every recording is on disk.

use std::path::PathBuf;
use std::sync::Arc;
use std::thread::JoinHandle;

use crossbeam_channel::{Receiver, Sender, bounded};

use super::record::{Recorder, Stamp};
use crate::skeleton::Skeleton;

/// Frames waiting for the recorder thread before the workers wait for it.
pub const RECORD_QUEUE: usize = 8192;

/// Buffers a tap keeps for frames on their way to the thread.
const SPARE: usize = 64;

/// What the thread is told.
enum Take {
    /// A recording whose files are open, or one to open at its first frame.
    Start(u64, Box<Entry>, Option<(PathBuf, String, Skeleton)>),
    /// One frame of a recording.
    Frame(u64, Stamp, Vec<f64>),
    /// The recording is complete, at this rate.
    Close(u64, f64),
    /// Every recording is closed: the thread ends.
    End,
}

/// One recording as the thread holds it.
struct Entry {
    performer: Arc<str>,
    /// `recording` or `restyled recording`, for the log.
    what: &'static str,
    recorder: Option<Recorder>,
    /// Where the written frames' buffers go back.
    back: Sender<Vec<f64>>,
}

/// The recorder thread.
pub struct Recordings {
    takes: Sender<Take>,
    next: u64,
    thread: JoinHandle<()>,
}

impl Recordings {
    /// Starts the thread.
    pub fn start() -> std::io::Result<Recordings> {
        let (takes, rx) = bounded(RECORD_QUEUE);
        let thread = std::thread::Builder::new()
            .name("motif-record".into())
            .spawn(move || write(rx))?;
        Ok(Recordings {
            takes,
            next: 0,
            thread,
        })
    }

    /// Records `performer`'s frames with `recorder`, already open (so a folder that cannot be
    /// written to is the caller's error, not a log line).
    pub fn open(&mut self, performer: &str, recorder: Recorder) -> Tap {
        self.tap(performer, "recording", Some(recorder), None)
    }

    /// Records into `dir/{stem}.bvh`, opened at the first frame (a performer that never gives
    /// one leaves no file; a failure to open is logged and the recording skipped).
    pub fn open_later(
        &mut self,
        performer: &str,
        dir: PathBuf,
        stem: String,
        skeleton: Skeleton,
    ) -> Tap {
        self.tap(
            performer,
            "restyled recording",
            None,
            Some((dir, stem, skeleton)),
        )
    }

    fn tap(
        &mut self,
        performer: &str,
        what: &'static str,
        recorder: Option<Recorder>,
        later: Option<(PathBuf, String, Skeleton)>,
    ) -> Tap {
        let (back, spare) = bounded(SPARE);
        let id = self.next;
        self.next += 1;
        let entry = Box::new(Entry {
            performer: Arc::from(performer),
            what,
            recorder,
            back,
        });
        let opens_now = later.is_none();
        let mut tap = Tap {
            id,
            takes: self.takes.clone(),
            spare,
            start: Some(Take::Start(id, entry, later)),
            lost: 0,
        };
        if opens_now {
            tap.begin();
        }
        tap
    }

    /// Waits until every recording finished before is written (a tap finished after this
    /// call is not: finish every performer first).
    pub fn finish(self) {
        let _ = self.takes.send(Take::End);
        if self.thread.join().is_err() {
            tracing::error!("the recorder thread panicked");
        }
    }
}

/// One recording's end on a worker.
pub struct Tap {
    id: u64,
    takes: Sender<Take>,
    spare: Receiver<Vec<f64>>,
    /// The start, until it is sent (at the first frame for a recording opened then).
    start: Option<Take>,
    /// Frames the recorder thread could not take (it is gone: after a panic there, or for
    /// frames pushed after [`Recordings::finish`]).
    lost: u64,
}

impl Tap {
    fn begin(&mut self) {
        if let Some(start) = self.start.take() {
            let _ = self.takes.send(start);
        }
    }

    /// Records one frame (waits while the thread's queue is full).
    pub fn push(&mut self, stamp: Stamp, values: &[f64]) {
        self.begin();
        let mut buffer = self.spare.try_recv().unwrap_or_default();
        buffer.clear();
        buffer.extend_from_slice(values);
        if self
            .takes
            .send(Take::Frame(self.id, stamp, buffer))
            .is_err()
        {
            self.lost += 1;
            if self.lost == 1 {
                tracing::error!("the recorder thread has stopped: this recording loses its frames");
            }
        }
    }

    /// Completes the recording at `fps` (nothing, if it never had a frame to open it).
    pub fn finish(self, fps: f64) {
        if self.lost > 0 {
            tracing::error!(lost = self.lost, "frames not recorded");
        }
        if self.start.is_none() {
            let _ = self.takes.send(Take::Close(self.id, fps));
        }
    }
}

/// The thread: every take in order, until every sender is gone.
fn write(takes: Receiver<Take>) {
    let mut open: foldhash::HashMap<u64, Box<Entry>> = Default::default();
    for take in takes {
        match take {
            Take::End => break,
            Take::Start(id, mut entry, later) => {
                if let Some((dir, stem, skeleton)) = later {
                    match Recorder::named(&dir, &stem, &skeleton) {
                        Ok(r) => entry.recorder = Some(r),
                        Err(e) => {
                            tracing::error!(performer = %entry.performer, "{}: {e}", entry.what)
                        }
                    }
                }
                open.insert(id, entry);
            }
            Take::Frame(id, stamp, values) => {
                let Some(entry) = open.get_mut(&id) else {
                    continue;
                };
                if let Some(r) = &mut entry.recorder
                    && let Err(e) = r.push_values(stamp, &values)
                {
                    tracing::error!(performer = %entry.performer, "{} stopped: {e}", entry.what);
                    entry.recorder = None;
                }
                let _ = entry.back.try_send(values);
            }
            Take::Close(id, fps) => {
                let Some(entry) = open.remove(&id) else {
                    continue;
                };
                if let Some(r) = entry.recorder {
                    match r.finish(fps) {
                        Ok(path) => {
                            tracing::info!(performer = %entry.performer, "recorded {}", path.display())
                        }
                        Err(e) => {
                            tracing::error!(performer = %entry.performer, "{}: {e}", entry.what)
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A shipped clip, a folder, the recorder thread and a recording of performer `p1` open.
    fn one_recording() -> (crate::clip::Clip, tempfile::TempDir, Recordings, Tap) {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let clip =
            crate::clip::Clip::read(root.join("replay/bandai/dataset-2_walk_masculine_002.bvh.gz"))
                .unwrap();
        let dir = tempfile::tempdir().unwrap();
        let mut recordings = Recordings::start().unwrap();
        let now = Recorder::new(dir.path(), "p1", &clip.skeleton).unwrap();
        let tap = recordings.open("p1", now);
        (clip, dir, recordings, tap)
    }

    /// Frames pushed on two workers' taps land in their files in order, the lazy one only
    /// once it has a frame, and `finish` returns with both BVHs written.
    #[test]
    fn taps_record_every_frame_in_order_and_finish_writes_the_files() {
        let (clip, dir, mut recordings, mut a) = one_recording();
        let mut b = recordings.open_later(
            "p1",
            dir.path().to_path_buf(),
            "p1.restyled".into(),
            clip.skeleton.clone(),
        );
        let never = recordings.open_later(
            "p2",
            dir.path().to_path_buf(),
            "p2.restyled".into(),
            clip.skeleton.clone(),
        );
        let frames = clip.motion.len().min(300);
        std::thread::scope(|s| {
            for tap in [&mut a, &mut b] {
                let clip = &clip;
                s.spawn(move || {
                    for (i, frame) in clip.motion.frames().take(frames).enumerate() {
                        let stamp = Stamp {
                            number: i as u64,
                            capture_time: None,
                            arrival: i as f64 / 120.0,
                        };
                        tap.push(stamp, frame);
                    }
                });
            }
        });
        a.finish(120.0);
        b.finish(120.0);
        never.finish(120.0);
        recordings.finish();
        for name in ["p1.bvh", "p1.restyled.bvh"] {
            let back = crate::clip::Clip::read(dir.path().join(name)).unwrap();
            assert_eq!(back.motion.len(), frames, "{name}");
            for (i, f) in back.motion.frames().enumerate() {
                assert_eq!(f, clip.motion.frame(i), "{name} frame {i}");
            }
        }
        assert!(!dir.path().join("p2.restyled.bvh").exists());
    }

    /// A tap whose recorder thread has gone counts the frames it could not hand over.
    #[test]
    fn a_tap_counts_the_frames_a_stopped_recorder_thread_did_not_take() {
        let (clip, _dir, recordings, mut tap) = one_recording();
        recordings.finish();
        for i in 0..3 {
            let stamp = Stamp {
                number: i,
                capture_time: None,
                arrival: 0.0,
            };
            tap.push(stamp, clip.motion.frame(i as usize));
        }
        assert_eq!(tap.lost, 3);
    }
}
