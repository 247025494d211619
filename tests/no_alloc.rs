//! The per-frame paths allocate nothing once built: a counting global allocator watches every
//! `process` call of the filters, the stream resampler, the feature extractor, forward
//! kinematics, the quantisers and the segmenter on a real clip, and a performer's whole
//! pipeline with its typed events (and their JSON lines) once warm.
//!
//! Counting is per thread (a `const` thread-local, which itself never allocates), so tests
//! running in parallel do not disturb each other.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use motif::clip::Clip;
use motif::skeleton::canonical::CanonicalMaps;
use motif::skeleton::kinematics::ForwardKinematics;
use motif::transforms::features::{FeatureConfig, FeatureExtractor, FeatureKind, JointSelection};
use motif::transforms::filter::FilterConfig;
use motif::transforms::quantize::{Codebook, FixedBins};
use motif::transforms::resample::StreamResampler;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|n| n.set(n.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|n| n.set(n.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by `f` on this thread.
fn allocations(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

#[test]
fn per_frame_paths_allocate_nothing_after_build() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let clip = Clip::read(root.join("replay/bandai/dataset-2_walk_masculine_002.bvh.gz")).unwrap();
    let map = CanonicalMaps::builtin().resolve(&clip.skeleton).unwrap();
    let fps = 30.0;
    let channels = clip.skeleton.channel_count();
    // The counter sees a real allocation, so the zeros below mean something.
    assert!(allocations(|| drop(std::hint::black_box(vec![0u8; 16]))) >= 1);

    for filter in ["none", "butter4:6", "oneeuro:1,0.007"] {
        let config: FilterConfig = filter.parse().unwrap();
        let mut f = config.build(&clip.skeleton, fps).unwrap();
        let mut out = vec![0.0; channels];
        let n = allocations(|| {
            for frame in clip.motion.frames() {
                f.process(frame, &mut out);
            }
            f.reset();
            f.process(clip.motion.frame(0), &mut out);
        });
        assert_eq!(n, 0, "filter {filter}");
    }

    for kind in [
        FeatureKind::Thesis,
        FeatureKind::Rotvec,
        FeatureKind::Position,
        FeatureKind::Velocity,
    ] {
        let config = FeatureConfig {
            kind,
            joints: JointSelection::All,
            root: true,
            body: true,
            heading: Default::default(),
        };
        let mut extractor = FeatureExtractor::new(&config, &clip.skeleton, &map, fps).unwrap();
        let mut row = vec![0.0; extractor.columns().len()];
        let mut rows = 0;
        let n = allocations(|| {
            for frame in clip.motion.frames() {
                rows += usize::from(extractor.process(frame, &mut row));
            }
        });
        assert_eq!(n, 0, "features {kind:?}");
        assert_eq!(rows, clip.motion.len() - 1);
    }

    for target in [120.0, 24.0] {
        let mut resampler = StreamResampler::new(&clip.skeleton, fps, target).unwrap();
        let mut emitted = 0;
        let n = allocations(|| {
            for frame in clip.motion.frames() {
                resampler.process(frame, |_| emitted += 1);
            }
        });
        assert_eq!(n, 0, "resampler to {target}");
        assert!(emitted > 0);
    }

    let model = motif::recognizer::Recognizer::load(&root.join("models/default.motif")).unwrap();
    let config = motif::segment::SegmenterConfig {
        likelihood_every: 7,
        ..Default::default()
    };
    let mut segmenter =
        motif::segment::Segmenter::new(&model, &clip.skeleton, &CanonicalMaps::builtin(), config)
            .unwrap();
    let mut events = 0;
    // Twice through, so segments are decided (and styles scored) inside the counted region.
    let n = allocations(|| {
        for _ in 0..2 {
            for frame in clip.motion.frames() {
                segmenter.process(frame, |_, _| events += 1);
            }
        }
        segmenter.flush(|_, _| events += 1);
    });
    assert_eq!(n, 0, "segmenter");
    assert!(events >= 2, "{events} events");
    // Numbered frames with short gaps (bridged), a long gap (restart) and late frames.
    let mut number = 10_000;
    let n = allocations(|| {
        for (t, frame) in clip.motion.frames().enumerate() {
            number += match t {
                50 => 40,
                _ if t % 7 == 3 => 2,
                _ => 1,
            };
            segmenter.process_numbered(number, frame, |_, _| events += 1);
            if t % 11 == 5 {
                segmenter.process_numbered(number - 1, frame, |_, _| events += 1);
            }
        }
    });
    assert_eq!(n, 0, "segmenter, numbered frames with gaps");
    let counts = segmenter.input_counts();
    assert!(
        counts.bridged > 0 && counts.gaps > 0 && counts.out_of_order > 0,
        "{counts:?}"
    );
    // A model with a style part (here the default model as its own part): the part's features
    // and ring per frame, its styles at each decision.
    let mut two_parts = model.clone();
    two_parts.style_part = Some(Box::new(model.clone()));
    let mut segmenter = motif::segment::Segmenter::new(
        &two_parts,
        &clip.skeleton,
        &CanonicalMaps::builtin(),
        config,
    )
    .unwrap();
    let mut styled = 0;
    let n = allocations(|| {
        for _ in 0..2 {
            for frame in clip.motion.frames() {
                segmenter.process(frame, |_, e| {
                    styled += usize::from(
                        matches!(e, motif::segment::Event::Segment(s) if s.style.is_some()),
                    );
                });
            }
        }
        segmenter.flush(|_, _| {});
    });
    assert_eq!(n, 0, "segmenter with a style part");
    assert!(styled >= 1, "no styled segment");

    let fk = ForwardKinematics::new(&clip.skeleton);
    let mut pose = fk.new_pose();
    assert_eq!(
        allocations(|| clip.motion.frames().for_each(|f| fk.solve(f, &mut pose))),
        0
    );

    let codebook = Codebook::fit(clip.motion.values(), channels, 8, 3, 1).unwrap();
    let bins = FixedBins::thesis();
    let column = motif::transforms::features::Column {
        name: "x".into(),
        unit: motif::transforms::features::Unit::DegPerSec,
    };
    let mut sum = 0usize;
    let n = allocations(|| {
        for frame in clip.motion.frames() {
            sum += codebook.encode(frame);
            sum += bins.symbol(frame[3], &column);
        }
    });
    assert_eq!(n, 0, "quantisers");
    assert!(sum > 0);
}

/// A performer's whole pipeline: rate, gaps, live re-stylisation with restyled frames given
/// out, poses for a subscriber, the resampler (120 fps in) or none (30 fps in), the segmenter,
/// and the typed events with their names and scores; then each event written as the JSON
/// line the sink writes, into a reused buffer. After two warm-up passes of the looped walk, a
/// third allocates nothing, though it gives segments, likelihoods, poses and restyled frames.
#[test]
fn a_performers_pipeline_and_its_events_allocate_nothing_after_warm_up() {
    use motif::pipeline::event::Event;
    use motif::pipeline::input::{Input, Rate};
    use motif::pipeline::restyle::LiveRestyleConfig;
    use motif::pipeline::{Output, Pipeline};
    use std::sync::Arc;
    use std::sync::atomic::AtomicUsize;

    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let clip = Clip::read(root.join("replay/bandai/dataset-2_walk_masculine_002.bvh.gz")).unwrap();
    let model =
        Arc::new(motif::recognizer::Recognizer::load(&root.join("models/default.motif")).unwrap());
    let restyle: LiveRestyleConfig = toml::from_str(
        "target = \"127.0.0.1:9\"\nfrom = \"masculine\"\nto = \"feminine\"\nweight = 1.0",
    )
    .unwrap();
    for fps in [30.0, 120.0] {
        let motion = if fps == 30.0 {
            clip.motion.clone()
        } else {
            motif::transforms::band_limited::resample(&clip.skeleton, &clip.motion, fps, 1.0)
                .unwrap()
        };
        let config = motif::segment::SegmenterConfig {
            likelihood_every: 7,
            ..Default::default()
        };
        let mut pipeline = Pipeline::new(
            "p",
            model.clone(),
            clip.skeleton.clone(),
            Rate::Fixed(fps),
            config,
            CanonicalMaps::builtin(),
        )
        .unwrap()
        .with_restyle(restyle.clone())
        .with_poses(30.0, Arc::new(AtomicUsize::new(1)));
        // Three passes of the walk, numbered on: the first two warm up (the first segment is
        // decided in the second), the third is counted.
        let inputs: Vec<Vec<Input>> = (0..3)
            .map(|pass| {
                motion
                    .frames()
                    .enumerate()
                    .map(|(i, f)| {
                        let number = (pass * motion.len() + i) as u64;
                        Input {
                            number,
                            values: f.to_vec(),
                            capture_time: None,
                            arrival: number as f64 / fps,
                        }
                    })
                    .collect()
            })
            .collect();
        let mut outputs: Vec<Output> = Vec::with_capacity(64);
        let mut line: Vec<u8> = Vec::with_capacity(64 * 1024);
        let mut kinds = std::collections::BTreeMap::<&str, usize>::new();
        let mut run = |pass: Vec<Input>, kinds: &mut std::collections::BTreeMap<&str, usize>| {
            let mut seen = [0usize; 4];
            for input in pass {
                pipeline.process(&input, &mut outputs);
                for output in outputs.drain(..) {
                    match &output {
                        Output::Restyled(_) => seen[0] += 1,
                        Output::Event(e) => {
                            line.clear();
                            serde_json::to_writer(&mut line, e).unwrap();
                            match e {
                                Event::Segment(_) => seen[1] += 1,
                                Event::Likelihoods(_) => seen[2] += 1,
                                Event::Pose(_) => seen[3] += 1,
                                _ => {}
                            }
                        }
                    }
                }
            }
            for (k, n) in ["restyled", "segment", "likelihoods", "pose"]
                .iter()
                .zip(seen)
            {
                *kinds.entry(k).or_default() += n;
            }
        };
        let mut inputs = inputs.into_iter();
        run(inputs.next().unwrap(), &mut kinds);
        run(inputs.next().unwrap(), &mut kinds);
        let third = inputs.next().unwrap();
        // Every key there before counting (a new key would allocate).
        let mut counted: std::collections::BTreeMap<&str, usize> =
            kinds.keys().map(|&k| (k, 0)).collect();
        let n = allocations(|| run(third, &mut counted));
        assert_eq!(n, 0, "pipeline at {fps} fps: {counted:?}");
        for kind in ["restyled", "segment", "likelihoods", "pose"] {
            assert!(counted[kind] > 0, "{fps} fps: no {kind} in {counted:?}");
        }
    }
}
