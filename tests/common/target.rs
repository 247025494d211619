//! Where the engine sends restyled frames in the tests: a UDP socket on loopback, and frames
//! sent to the engine one at a time, each waiting for its restyled frame.

/// Where the engine sends restyled frames: a UDP socket on loopback.
pub struct Target {
    socket: std::net::UdpSocket,
}

impl Target {
    pub fn bind() -> Target {
        let socket = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
        socket
            .set_read_timeout(Some(std::time::Duration::from_secs(5)))
            .unwrap();
        Target { socket }
    }

    pub fn port(&self) -> u16 {
        self.socket.local_addr().unwrap().port()
    }

    /// The next restyled frame: (performer, number, values).
    pub fn next(&self) -> (String, u64, Vec<f64>) {
        let mut buf = vec![0u8; 65_536];
        let n = self
            .socket
            .recv(&mut buf)
            .expect("no restyled frame within 5 s");
        let mut d = motif::codec::osc::decode(&buf[..n], 65_536);
        assert_eq!(d.frames.len(), 1, "{:?}", d.rejected);
        let f = d.frames.remove(0);
        (f.performer, f.number, f.values)
    }
}

/// Sends frame `number` of `values` for `performer` and waits for its restyled frame: a stage
/// that held a frame back for a later one would stall here.
pub fn lock_step(
    engine: &std::net::UdpSocket,
    port: u16,
    target: &Target,
    performer: &str,
    number: u64,
    values: &[f64],
) -> Vec<f64> {
    let bytes = motif::codec::osc::encode_frame(performer, number, values, None);
    engine.send_to(&bytes, ("127.0.0.1", port)).unwrap();
    let (who, got, out) = target.next();
    assert_eq!((who.as_str(), got), (performer, number));
    out
}
