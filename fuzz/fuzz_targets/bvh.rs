//! The BVH parser: any bytes give a clip or a typed error; a clip that parses writes and
//! reads back with the same skeleton layout and frame count.
#![no_main]

use libfuzzer_sys::fuzz_target;
use motif::codec::bvh;

fuzz_target!(|data: &[u8]| {
    if let Ok(parsed) = bvh::parse_bytes(data) {
        let text = bvh::to_string(&parsed.skeleton, &parsed.motion, &Default::default());
        let again = bvh::parse(&text).expect("what motif writes, motif reads");
        assert!(again.skeleton.same_layout(&parsed.skeleton));
        assert_eq!(again.motion.len(), parsed.motion.len());
    }
});
