//! The OSC frame decoder: any datagram gives frames, style requests and rejections, never a
//! panic; every frame it takes has finite values (x, y, z triples for markers), every style
//! request a finite weight.
#![no_main]

use libfuzzer_sys::fuzz_target;
use motif::codec::osc;

fuzz_target!(|data: &[u8]| {
    let d = osc::decode(data, 65_507);
    for f in &d.frames {
        assert!(f.values.iter().all(|v| v.is_finite()));
        if f.markers {
            assert_eq!(f.values.len() % 3, 0);
        }
    }
    for s in &d.styles {
        assert!(s.weight.is_finite());
    }
});
