//! The clip reader and the BVH parser: any bytes (plain or gzipped, read as a file's are) give
//! a clip or a typed error; a clip that parses writes and reads back with the same skeleton
//! layout and frame count.
#![no_main]

use libfuzzer_sys::fuzz_target;
use motif::codec::bvh;

fuzz_target!(|data: &[u8]| {
    // The bytes as a file's: maybe gzipped, read in pieces, lines and size bounded.
    let Ok(text) = motif::clip::read_text(data, data.len() as u64, std::path::Path::new("fuzz"))
    else {
        return;
    };
    if let Ok(parsed) = bvh::parse_bytes(&text) {
        let text = bvh::to_string(&parsed.skeleton, &parsed.motion, &Default::default());
        let again = bvh::parse(&text).expect("what motif writes, motif reads");
        assert!(again.skeleton.same_layout(&parsed.skeleton));
        assert_eq!(again.motion.len(), parsed.motion.len());
    }
});
