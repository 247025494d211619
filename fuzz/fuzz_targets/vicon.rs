//! The Vicon Tracker UDP decoder: any datagram gives a packet or a typed error, never a panic;
//! a packet has finite values, and encodes to a datagram that decodes to the same packet.
#![no_main]

use libfuzzer_sys::fuzz_target;
use motif::codec::vicon;

fuzz_target!(|data: &[u8]| {
    if let Ok(packet) = vicon::decode(data) {
        let objects: Vec<vicon::ViconObject> = packet.objects().collect();
        assert_eq!(objects.len(), packet.len());
        for o in &objects {
            assert!(
                o.translation_mm
                    .iter()
                    .chain(&o.rotation_rad)
                    .all(|v| v.is_finite())
            );
        }
        let bytes = vicon::encode(packet.frame_number, &objects);
        let again = vicon::decode(&bytes).expect("what motif encodes, it decodes");
        assert_eq!(again.frame_number, packet.frame_number);
        assert!(again.objects().eq(objects.iter().copied()));
    }
});
