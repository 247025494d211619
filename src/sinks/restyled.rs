//! Where a performer's restyled frames go: `/motif/frame` OSC to `restyle.target` (one
//! non-blocking send per frame, from a datagram buffer reused frame to frame) and
//! `{record.dir}/{performer}.restyled.bvh` when `restyle.record` is set (opened at the first
//! restyled frame, so a performer that never starts leaves no file).

use std::net::{SocketAddr, UdpSocket};
use std::path::PathBuf;

use super::record::{Recorder, Stamp, file_stem};
use crate::pipeline::Restyled;
use crate::pipeline::restyle::LiveRestyleConfig;
use crate::skeleton::Skeleton;

/// One performer's restyled-frame outputs.
pub struct RestyledOut {
    performer: String,
    socket: Option<(UdpSocket, SocketAddr)>,
    /// The datagram of the frame being sent.
    datagram: Vec<u8>,
    /// Where to record, until the first frame opens the recorder.
    to_record: Option<(PathBuf, Skeleton)>,
    recorder: Option<Recorder>,
    /// Frames sent, and sends that failed.
    sent: u64,
    failed: u64,
}

impl RestyledOut {
    /// The outputs `config` asks for (`record_dir`: the `[record]` folder, if any).
    pub fn new(
        config: &LiveRestyleConfig,
        performer: &str,
        skeleton: &Skeleton,
        record_dir: Option<PathBuf>,
    ) -> Result<RestyledOut, String> {
        let socket = match &config.target {
            Some(t) => {
                let target: SocketAddr = t.parse().map_err(|e| format!("restyle.target: {e}"))?;
                let bind = if target.is_ipv4() {
                    "127.0.0.1:0"
                } else {
                    "[::1]:0"
                };
                let socket = UdpSocket::bind(bind).map_err(|e| format!("restyle socket: {e}"))?;
                socket
                    .set_nonblocking(true)
                    .map_err(|e| format!("restyle socket: {e}"))?;
                Some((socket, target))
            }
            None => None,
        };
        Ok(RestyledOut {
            performer: performer.to_string(),
            socket,
            datagram: Vec::new(),
            to_record: record_dir
                .filter(|_| config.record)
                .map(|dir| (dir, skeleton.clone())),
            recorder: None,
            sent: 0,
            failed: 0,
        })
    }

    /// Sends and records one restyled frame.
    pub fn send(&mut self, frame: &Restyled) {
        if let Some((socket, target)) = &self.socket {
            crate::codec::osc::encode_frame_into(
                &mut self.datagram,
                &self.performer,
                frame.number,
                &frame.values,
                frame.capture_time,
            );
            match socket.send_to(&self.datagram, target) {
                Ok(_) => self.sent += 1,
                Err(e) => {
                    if self.failed == 0 {
                        tracing::warn!(performer = %self.performer, "restyled frames: {e}");
                    }
                    self.failed += 1;
                }
            }
        }
        if let Some((dir, skeleton)) = self.to_record.take() {
            let stem = format!("{}.restyled", file_stem(&self.performer));
            match Recorder::named(&dir, &stem, &skeleton) {
                Ok(r) => self.recorder = Some(r),
                Err(e) => tracing::error!(
                    performer = %self.performer,
                    "recording the restyled frames: {e}"
                ),
            }
        }
        if let Some(r) = &mut self.recorder {
            let stamp = Stamp {
                number: frame.number,
                capture_time: frame.capture_time,
                arrival: frame.arrival,
            };
            if let Err(e) = r.push_values(stamp, &frame.values) {
                tracing::error!(performer = %self.performer, "restyled recording stopped: {e}");
                self.recorder = None;
            }
        }
    }

    /// Writes the restyled recording at `fps`.
    pub fn finish(&mut self, fps: f64) {
        if let Some(r) = self.recorder.take() {
            match r.finish(fps) {
                Ok(path) => {
                    tracing::info!(performer = %self.performer, "recorded {}", path.display())
                }
                Err(e) => tracing::error!(performer = %self.performer, "restyled recording: {e}"),
            }
        }
        if self.sent + self.failed > 0 {
            tracing::debug!(performer = %self.performer, sent = self.sent, failed = self.failed, "restyled frames");
        }
    }
}
