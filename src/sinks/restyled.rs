//! Where a performer's restyled frames go: `/motif/frame` OSC to `restyle.target` (one
//! non-blocking send per frame, from a datagram buffer reused frame to frame, on one socket
//! that every performer shares: [`Target`], built once from the config) and
//! `{record.dir}/{performer}.restyled.bvh` when `restyle.record` is set (a tap to the recorder
//! thread, opened at the first restyled frame, so a performer that never starts leaves no
//! file).

use std::net::{SocketAddr, UdpSocket};
use std::sync::Arc;

use super::record::Stamp;
use super::recording::Tap;
use crate::pipeline::Restyled;
use crate::pipeline::restyle::LiveRestyleConfig;

/// Where every performer's restyled frames are sent: `restyle.target`, parsed once, and a
/// non-blocking socket bound to loopback's address family.
#[derive(Debug)]
pub struct Target {
    socket: UdpSocket,
    to: SocketAddr,
}

impl Target {
    /// The target of `config`, if it has one.
    pub fn of(config: &LiveRestyleConfig) -> Result<Option<Arc<Target>>, String> {
        let Some(t) = &config.target else {
            return Ok(None);
        };
        let to: SocketAddr = t.parse().map_err(|e| format!("restyle.target: {e}"))?;
        let bind = if to.is_ipv4() {
            "127.0.0.1:0"
        } else {
            "[::1]:0"
        };
        let socket = UdpSocket::bind(bind).map_err(|e| format!("restyle socket: {e}"))?;
        socket
            .set_nonblocking(true)
            .map_err(|e| format!("restyle socket: {e}"))?;
        Ok(Some(Arc::new(Target { socket, to })))
    }
}

/// One performer's restyled-frame outputs.
pub struct RestyledOut {
    performer: String,
    target: Option<Arc<Target>>,
    /// The datagram of the frame being sent.
    datagram: Vec<u8>,
    /// The recording, when `restyle.record` is set.
    recording: Option<Tap>,
    /// Frames sent, and sends that failed.
    sent: u64,
    failed: u64,
}

impl RestyledOut {
    /// Outputs for `performer`: sent to `target` and recorded to `recording`, where given.
    pub fn new(
        performer: &str,
        target: Option<Arc<Target>>,
        recording: Option<Tap>,
    ) -> RestyledOut {
        RestyledOut {
            performer: performer.to_string(),
            target,
            datagram: Vec::new(),
            recording,
            sent: 0,
            failed: 0,
        }
    }

    /// Sends and records one restyled frame.
    pub fn send(&mut self, frame: &Restyled) {
        if let Some(target) = &self.target {
            crate::codec::osc::encode_frame_into(
                &mut self.datagram,
                &self.performer,
                frame.number,
                &frame.values,
                frame.capture_time,
            );
            match target.socket.send_to(&self.datagram, target.to) {
                Ok(_) => self.sent += 1,
                Err(e) => {
                    if self.failed == 0 {
                        tracing::warn!(performer = %self.performer, "restyled frames: {e}");
                    }
                    self.failed += 1;
                }
            }
        }
        if let Some(r) = &mut self.recording {
            r.push(Stamp::from(frame), &frame.values);
        }
    }

    /// Writes the restyled recording at `fps`.
    pub fn finish(&mut self, fps: f64) {
        if let Some(r) = self.recording.take() {
            r.finish(fps);
        }
        if self.sent + self.failed > 0 {
            tracing::debug!(performer = %self.performer, sent = self.sent, failed = self.failed, "restyled frames");
        }
    }
}
