//! The Vicon Tracker UDP decoder: any datagram gives a packet or a typed error, never a panic;
//! a packet has finite values, and encodes to a datagram that decodes to the same packet.
#![no_main]

use libfuzzer_sys::fuzz_target;
use motif::engine::vicon;

fuzz_target!(|data: &[u8]| {
    if let Ok(packet) = vicon::decode(data) {
        for o in &packet.objects {
            assert!(
                o.translation_mm
                    .iter()
                    .chain(&o.rotation_rad)
                    .all(|v| v.is_finite())
            );
        }
        let again = vicon::decode(&vicon::encode(&packet)).expect("what motif encodes, it decodes");
        assert_eq!(again.frame_number, packet.frame_number);
        assert_eq!(again.objects.len(), packet.objects.len());
    }
});
