//! Model-file loading: any bytes give a recogniser or a typed error, never a panic. The first
//! byte picks what is fuzzed: even, the whole file (magic, version, length, checksum, gzip,
//! body); odd, the JSON body alone (past the checksum a mutated file rarely gets), taken as an
//! untrusted document. A model that loads writes and loads back the same.
#![no_main]

use libfuzzer_sys::fuzz_target;
use motif::recognizer::Recognizer;
use motif::recognizer::file::ModelDocument;

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let loaded = if mode % 2 == 0 {
        Recognizer::read_from(rest).ok()
    } else {
        serde_json::from_slice::<ModelDocument>(rest)
            .ok()
            .and_then(|doc| Recognizer::from_document(doc).ok())
    };
    if let Some(model) = loaded {
        let mut bytes = Vec::new();
        model.write_to(&mut bytes).expect("a loaded model writes");
        let again = Recognizer::read_from(&bytes).expect("what motif writes, motif reads");
        assert_eq!(again.document(), model.document());
    }
});
