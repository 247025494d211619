//! Where frames come from: the OSC/UDP and Vicon Tracker sockets ([`udp`]: the receive loop,
//! [`Router`]: what it hands datagrams to), the Vicon objects' mapping onto a skeleton
//! ([`vicon`]), and a BVH file replayed in real time ([`replay`]). Decoding the bytes is [`crate::codec`]'s; routing frames to performers is the
//! engine's.

pub mod replay;
pub mod udp;
pub mod vicon;

/// What a receive loop hands its datagrams to (the engine).
pub trait Router {
    /// One datagram from the OSC socket.
    fn datagram(&mut self, bytes: &[u8]);
    /// One datagram from the Vicon socket.
    fn vicon_datagram(&mut self, bytes: &[u8]);
    /// A receive error of the `socket` source (`"osc"` or `"vicon"`).
    fn source_error(&mut self, socket: &str, error: &std::io::Error);
    /// The longest OSC datagram taken (longer ones are rejected as oversize).
    fn max_datagram(&self) -> usize;
    /// Called every [`udp::TICK`] between datagrams (the engine retires idle performers).
    fn tick(&mut self) {}
}
