//! `motif eval segment` counts in the model's frames whatever the clips' rate: a held-out clip
//! given at 120 fps (as Xia's and HDM05's are) is padded and scored like the same clip at
//! 30 fps. Before the clips were brought to the model rate, the 120 fps copy was never found:
//! its true frames were counted at 120 fps and the segments at 30.

mod common;

use motif::clip::Clip;
use serde_json::Value;

#[test]
fn a_held_out_clip_at_120_fps_segments_as_at_30_fps() {
    // A clip the default model held out for validation, shipped in replay/.
    let name = "dataset-1_run_tired_001.bvh.gz";
    let clip = Clip::read(common::repo().join("replay/bandai").join(name)).unwrap();
    let (at30, at120) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let exact = motif::codec::bvh::WriteOptions {
        precision: motif::codec::bvh::Precision::Exact,
    };
    let write = |dir: &std::path::Path, motion: &motif::frame::Motion| {
        let text = motif::codec::bvh::to_string(&clip.skeleton, motion, &exact);
        // The name stays (gzipped too), so the model knows it for one of its held-out clips.
        let file = std::fs::File::create(dir.join(name)).unwrap();
        let mut gz = flate2::write::GzEncoder::new(file, flate2::Compression::fast());
        std::io::Write::write_all(&mut gz, text.as_bytes()).unwrap();
        gz.finish().unwrap();
    };
    write(at30.path(), &clip.motion);
    let up = motif::transforms::resample::resample(&clip.skeleton, &clip.motion, 120.0).unwrap();
    write(at120.path(), &up);
    let trial = |dir: &std::path::Path| -> Value {
        let out = common::motif_stdout(&[
            "eval",
            "segment",
            "--model",
            "models/default.motif",
            "--data",
            dir.to_str().unwrap(),
            "--json",
        ]);
        let report: Value = serde_json::from_slice(&out).unwrap();
        let trials = report["trials"].as_array().unwrap();
        assert_eq!(trials.len(), 1, "{trials:?}");
        trials[0].clone()
    };
    let (a, b) = (trial(at30.path()), trial(at120.path()));
    println!("30 fps: {a}\n120 fps: {b}");
    assert_eq!(a["detected"], true);
    assert_eq!(b["detected"], true, "the 120 fps copy was not found");
    for key in ["start_error", "end_error"] {
        let (x, y) = (a[key].as_f64().unwrap(), b[key].as_f64().unwrap());
        assert!((x - y).abs() <= 1.0, "{key}: {x} at 30 fps, {y} at 120 fps");
    }
}
