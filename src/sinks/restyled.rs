//! Where a performer's restyled frames go: `/motif/frame` OSC to `restyle.target` (one
//! non-blocking send per frame, from a datagram buffer reused frame to frame) and
//! `{record.dir}/{performer}.restyled.bvh` when `restyle.record` is set (a tap to the recorder
//! thread, opened at the first restyled frame, so a performer that never starts leaves no
//! file).

use std::net::{SocketAddr, UdpSocket};

use super::record::Stamp;
use super::recording::Tap;
use crate::pipeline::Restyled;
use crate::pipeline::restyle::LiveRestyleConfig;

/// One performer's restyled-frame outputs.
pub struct RestyledOut {
    performer: String,
    socket: Option<(UdpSocket, SocketAddr)>,
    /// The datagram of the frame being sent.
    datagram: Vec<u8>,
    /// The recording, when `restyle.record` is set.
    recording: Option<Tap>,
    /// Frames sent, and sends that failed.
    sent: u64,
    failed: u64,
}

impl RestyledOut {
    /// The outputs `config` asks for, recording to `recording` if given.
    pub fn new(
        config: &LiveRestyleConfig,
        performer: &str,
        recording: Option<Tap>,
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
            recording,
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
        if let Some(r) = &mut self.recording {
            let stamp = Stamp {
                number: frame.number,
                capture_time: frame.capture_time,
                arrival: frame.arrival,
            };
            r.push(stamp, &frame.values);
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
