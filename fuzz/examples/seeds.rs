//! Writes the seed corpora (`fuzz/corpus/<target>/`) from the repository's real files: run from
//! `fuzz/` as `cargo run --release --example seeds`.

use std::path::{Path, PathBuf};

use motif::clip::Clip;
use motif::codec::bvh;
use motif::codec::osc;
use motif::codec::osc::StyleCommand;
use motif::codec::vicon::{self, ViconObject};
use motif::frame::Motion;

fn write(target: &str, name: &str, bytes: &[u8]) {
    let dir = Path::new("corpus").join(target);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(name), bytes).unwrap();
}

fn files(dir: &Path, suffix: &str) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    out.retain(|p| p.to_string_lossy().ends_with(suffix));
    out.sort();
    out
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    // BVH: the malformed test files, the rotation-order file, and the first frames of each
    // shipped clip.
    for p in files(&root.join("tests/data/bad"), ".bvh")
        .into_iter()
        .chain(files(&root.join("tests/data/fk"), ".bvh"))
    {
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        write("bvh", &name, &std::fs::read(&p).unwrap());
    }
    // ASF/AMC: the hand-written exotic pair and the HDM05 excerpt's first frames, each as
    // ASF, NUL, AMC.
    let acclaim = root.join("tests/data/acclaim");
    let hdm05 = root.join("tests/data/hdm05");
    let excerpt = motif::clip::read_maybe_gzipped(&hdm05.join("HDM_dg_hop_excerpt_120.amc.gz"))
        .unwrap();
    let three_frames = excerpt.len().min(
        String::from_utf8_lossy(&excerpt)
            .find("\n4\n")
            .unwrap_or(excerpt.len()),
    );
    for (name, asf, amc) in [
        (
            "exotic",
            std::fs::read(acclaim.join("exotic.asf")).unwrap(),
            std::fs::read(acclaim.join("exotic.amc")).unwrap(),
        ),
        (
            "hdm05",
            std::fs::read(hdm05.join("HDM_dg.asf")).unwrap(),
            excerpt[..three_frames].to_vec(),
        ),
    ] {
        write("acclaim", name, &[asf, vec![0], amc].concat());
    }
    let mut clips = Vec::new();
    for p in files(&root.join("replay/bandai"), ".bvh")
        .into_iter()
        .chain(files(&root.join("replay/bandai"), ".bvh.gz"))
    {
        let clip = Clip::read(&p).unwrap();
        let n = clip.motion.len().min(4);
        let width = clip.motion.channels();
        let head = Motion::new(
            clip.motion.frame_time(),
            width,
            clip.motion.values()[..n * width].to_vec(),
        )
        .unwrap();
        let text = bvh::to_string(&clip.skeleton, &head, &Default::default());
        let name = p.file_name().unwrap().to_string_lossy().replace(".gz", "");
        write("bvh", &name, text.as_bytes());
        clips.push(clip);
    }
    // OSC: frames as the replayer sends them (with and without a timetag), markers, a style
    // request.
    let walk = &clips[0];
    for t in 0..3 {
        let f = walk.motion.frame(t);
        write(
            "osc",
            &format!("frame-{t}"),
            &osc::encode_frame("alice", t as u64, f, None),
        );
        write(
            "osc",
            &format!("frame-timed-{t}"),
            &osc::encode_frame("bob", t as u64, f, Some(1.7e9 + t as f64 / 120.0)),
        );
    }
    write(
        "osc",
        "markers",
        &osc::encode_markers("carol", 7, &[0.0, 1.0, 2.0, 3.0, 4.0, 5.0], None),
    );
    let style = StyleCommand {
        performer: "alice".into(),
        from: "masculine".into(),
        to: "feminine".into(),
        weight: 0.5,
    };
    write("osc", "style", &osc::encode_style(&style));
    // Vicon: one and three objects.
    let object = |id: u8, name: &'static str| ViconObject {
        id,
        name: name.as_bytes(),
        translation_mm: [10.0, -20.5, 1000.0],
        rotation_rad: [0.1, -0.2, 0.3],
    };
    for (name, objects) in [
        ("one", vec![object(0, "Hips")]),
        (
            "three",
            vec![object(0, "Hips"), object(1, "LeftFoot"), object(2, "Wand")],
        ),
    ] {
        write("vicon", name, &vicon::encode(42, &objects));
    }
    // Configs: every shipped engine and training config.
    for p in files(&root.join("config"), ".toml")
        .into_iter()
        .chain(files(&root.join("config/examples"), ".toml"))
        .chain(files(&root.join("config/train"), ".toml"))
        .chain(files(&root.join("tests/data/train"), ".toml"))
    {
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        write("config", &name, &std::fs::read(&p).unwrap());
    }
    // Models: a tiny model trained on the shipped clips, whole (mode byte 0) and as its JSON
    // body (mode byte 1).
    let config = motif::train::TrainConfig::read(&root.join("tests/data/train/tiny.toml")).unwrap();
    std::env::set_current_dir(&root).unwrap();
    let (model, _) = motif::train::train(
        &config,
        &motif::skeleton::canonical::CanonicalMaps::builtin(),
        &motif::dataset::labels::LabelSchemes::builtin(),
        &|_, _| {},
    )
    .unwrap();
    std::env::set_current_dir(root.join("fuzz")).unwrap();
    let mut file = vec![0u8];
    model.write_to(&mut file).unwrap();
    write("model", "tiny-file", &file);
    let mut body = vec![1u8];
    body.extend(serde_json::to_vec(&model.document()).unwrap());
    write("model", "tiny-body", &body);
    println!("seeds written under fuzz/corpus/");
}
