//! Joins BVH clips of one skeleton into one session file, continuing the root path across each
//! join (how `replay/sessions/` files are made).
//!
//! `cargo run --release --example join_clips -- OUT.bvh CLIP.bvh[.gz]...`

use motif::clip::Clip;
use motif::codec::bvh::{Precision, WriteOptions};
use motif::eval::streams;
use motif::skeleton::canonical::CanonicalMaps;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (out, inputs) = args
        .split_first()
        .ok_or_else(|| anyhow::anyhow!("usage: join_clips OUT.bvh CLIP..."))?;
    let clips = inputs
        .iter()
        .map(Clip::read)
        .collect::<Result<Vec<_>, _>>()?;
    let first = clips.first().ok_or_else(|| anyhow::anyhow!("no clips"))?;
    let map = CanonicalMaps::builtin().resolve(&first.skeleton)?;
    let refs: Vec<&Clip> = clips.iter().collect();
    let stream = streams::join(&refs, &map);
    let file = std::fs::File::create(out)?;
    motif::codec::bvh::write(
        std::io::BufWriter::new(file),
        &first.skeleton,
        &stream.motion,
        &WriteOptions {
            precision: Precision::Exact,
        },
    )?;
    for (clip, (a, b)) in clips.iter().zip(&stream.pieces) {
        println!("{}: frames {a}-{b}", clip.file_name());
    }
    Ok(())
}
