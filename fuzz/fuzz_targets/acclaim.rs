//! The ASF/AMC reader: any bytes, split at the first NUL into an ASF and an AMC, give a
//! skeleton and frames or a typed error; what reads writes as BVH and reads back with the same
//! layout and frame count.
#![no_main]

use libfuzzer_sys::fuzz_target;
use motif::codec::{acclaim, bvh};

fuzz_target!(|data: &[u8]| {
    let (asf, amc) = match data.iter().position(|&b| b == 0) {
        Some(at) => (&data[..at], &data[at + 1..]),
        None => (data, &[][..]),
    };
    if let Ok((skeleton, motion)) = acclaim::read(asf, amc, acclaim::DEFAULT_FRAME_TIME) {
        assert_eq!(skeleton.channel_count(), motion.channels());
        let text = bvh::to_string(&skeleton, &motion, &Default::default());
        let again = bvh::parse(&text).expect("what motif writes, motif reads");
        assert!(again.skeleton.same_layout(&skeleton));
        assert_eq!(again.motion.len(), motion.len());
    }
});
