//! The live re-stylisation stage on the shipped masculine walk: the same arithmetic as the
//! offline transform, a phase that follows the offline one, and no pops.

mod common;

use common::target::{Target, lock_step};

use motif::clip::Clip;
use motif::recognizer::Recognizer;
use motif::restyle::additive::{Space, StyleDelta};
use motif::restyle::live::LiveRestyler;
use motif::skeleton::canonical::{CanonicalMap, CanonicalMaps};

type Quat = nalgebra::UnitQuaternion<f64>;

const WALK: &str = "replay/bandai/dataset-2_walk_masculine_002.bvh.gz";

fn setup() -> (Recognizer, Clip, CanonicalMap) {
    let model = Recognizer::load(&common::repo().join("models/default.motif")).unwrap();
    let clip = Clip::read(common::repo().join(WALK)).unwrap();
    let map = CanonicalMaps::builtin().resolve(&clip.skeleton).unwrap();
    (model, clip, map)
}

fn pair(model: &Recognizer, from: &str, to: &str) -> Vec<StyleDelta> {
    motif::pipeline::restyle::deltas_for(model, from, to).unwrap()
}

/// Degrees between two angles, wrapped.
fn angle(a: f64, b: f64) -> f64 {
    ((a - b + 180.0).rem_euclid(360.0) - 180.0).abs()
}

/// Each frame's output equals the offline transform at the live stage's own phase and weight
/// (so the arithmetic is the offline one), and the live phase follows the offline phase (cut at
/// contacts the offline transform finds knowing the whole take) within the stated bounds once
/// locked: it runs on the last cycles' length, where the offline one knows the next contact.
#[test]
fn live_restyling_is_the_offline_transform_at_a_phase_that_follows_the_offline_one() {
    let (model, clip, map) = setup();
    let deltas = pair(&model, "masculine", "feminine");
    for space in [Space::Rotation, Space::Euler] {
        let mut live = LiveRestyler::new(&clip.skeleton, &map, 30.0, space, 0.25).unwrap();
        live.set_style(&deltas, 1.0).unwrap();
        let width = clip.motion.channels();
        let mut out = vec![0.0; width];
        let (mut frames, mut phases, mut weights) = (Vec::new(), Vec::new(), Vec::new());
        for f in clip.motion.frames() {
            live.observe_action(Some("walk"));
            live.process(f, &mut out);
            frames.push(out.clone());
            phases.push(live.phase().unwrap_or(0.0));
            weights.push(live.effective_weight());
        }
        assert!(weights.contains(&1.0), "never at full weight: {weights:?}");
        let walk = deltas.iter().find(|d| d.action == "walk").unwrap();
        let offline = walk
            .apply_at(&clip.skeleton, &map, &clip.motion, space, &phases, &weights)
            .unwrap();
        let worst = (0..clip.motion.len())
            .flat_map(|t| (0..width).map(move |c| (t, c)))
            .map(|(t, c)| angle(frames[t][c], offline.frame(t)[c]))
            .fold(0.0, f64::max);
        assert!(
            worst < 1e-9,
            "{space:?}: live differs from offline by {worst}"
        );

        let contacts = motif::restyle::align::foot_contacts(&clip.skeleton, &clip.motion, &map);
        assert!(contacts.len() >= 4, "{contacts:?}");
        let truth = motif::restyle::align::phases(clip.motion.len(), &contacts).unwrap();
        // Locked from the second contact's confirmation; compared up to the last contact.
        let locked: Vec<usize> = (contacts[1]..contacts[contacts.len() - 1])
            .filter(|&t| weights[t] > 0.0)
            .collect();
        let error = |t: usize| {
            let d = (phases[t] - truth[t]).rem_euclid(1.0);
            d.min(1.0 - d)
        };
        let mean = locked.iter().map(|&t| error(t)).sum::<f64>() / locked.len() as f64;
        let max = locked.iter().map(|&t| error(t)).fold(0.0, f64::max);
        println!(
            "{space:?}: {} locked frames, phase error mean {mean:.3}, max {max:.3} cycles",
            locked.len()
        );
        assert!(locked.len() > 60, "{}", locked.len());
        assert!(
            mean < 0.02 && max < 0.08,
            "phase error mean {mean}, max {max}"
        );
    }
}

/// Each joint's rotation in `frame`.
fn rotations(clip: &Clip, frame: &[f64]) -> Vec<nalgebra::UnitQuaternion<f64>> {
    clip.skeleton
        .joints()
        .iter()
        .filter(|j| !j.rotation_channels().is_empty())
        .map(|j| {
            let (axes, channels): (Vec<_>, Vec<usize>) = j.rotation_channels().into_iter().unzip();
            let angles: Vec<f64> = channels.iter().map(|&c| frame[c]).collect();
            motif::skeleton::euler::quaternion(&motif::skeleton::euler::to_matrix(&axes, &angles))
        })
        .collect()
}

/// The largest frame-to-frame turn of any joint beyond the input's own turn at the same
/// frame (degrees), over a run of `frames` with `control` called before each frame; and the
/// effective weight of each frame.
fn worst_extra_step(
    clip: &Clip,
    live: &mut LiveRestyler,
    frames: &[Vec<f64>],
    mut control: impl FnMut(usize, &mut LiveRestyler),
) -> (f64, Vec<f64>) {
    let mut out = vec![0.0; clip.motion.channels()];
    let mut previous: Option<(Vec<Quat>, Vec<Quat>)> = None;
    let mut worst = 0.0f64;
    let mut weights = Vec::new();
    for f in frames {
        control(weights.len(), live);
        live.process(f, &mut out);
        weights.push(live.effective_weight());
        let now = (rotations(clip, &out), rotations(clip, f));
        if let Some((p_out, p_in)) = &previous {
            for j in 0..now.0.len() {
                let turned = p_out[j].angle_to(&now.0[j]) - p_in[j].angle_to(&now.1[j]);
                worst = worst.max(turned.to_degrees());
            }
        }
        previous = Some(now);
    }
    (worst, weights)
}

/// Sliding the weight, switching the pair and the action, and the walk ending (the take's last
/// frame held for three seconds) never make a step larger than the input's own plus a few
/// degrees; once the walk has ended Γ is off and the output is the input.
#[test]
fn weight_changes_switches_and_the_end_of_the_walk_do_not_pop() {
    let (model, clip, map) = setup();
    let mf = pair(&model, "masculine", "feminine");
    let yo = pair(&model, "young", "old");
    let mut frames: Vec<Vec<f64>> = clip.motion.frames().map(|f| f.to_vec()).collect();
    let last = frames[frames.len() - 1].clone();
    let walked = frames.len();
    frames.extend(std::iter::repeat_n(last.clone(), 90));

    // Without Γ changes the largest step is bounded by Γ's own change per frame: the baseline.
    let mut live = LiveRestyler::new(&clip.skeleton, &map, 30.0, Space::Rotation, 0.25).unwrap();
    live.set_style(&mf, 1.0).unwrap();
    let (steady, _) = worst_extra_step(&clip, &mut live, &frames, |_, l| {
        l.observe_action(Some("walk"))
    });

    // The same changes with a ramp of one frame (no ramp) pop; the ramp takes most of it away.
    let changes = |t: usize, l: &mut LiveRestyler| match t {
        110 => l.set_weight(0.0).unwrap(),
        125 => l.set_weight(1.5).unwrap(),
        140 => l.set_style(&yo, 1.0).unwrap(),
        170 => l.observe_action(Some("run")),
        _ => l.observe_action(Some("walk")),
    };
    let mut instant = LiveRestyler::new(&clip.skeleton, &map, 30.0, Space::Rotation, 0.0).unwrap();
    instant.set_style(&mf, 1.0).unwrap();
    let (pop, _) = worst_extra_step(&clip, &mut instant, &frames, changes);
    let mut live = LiveRestyler::new(&clip.skeleton, &map, 30.0, Space::Rotation, 0.25).unwrap();
    live.set_style(&mf, 1.0).unwrap();
    let (worst, weights) = worst_extra_step(&clip, &mut live, &frames, changes);
    let allowed = steady + (pop - steady) / 5.0;
    println!(
        "largest turn beyond the input's: {worst:.2}° ramped, {pop:.2}° unramped, \
         {steady:.2}° without changes; allowed {allowed:.2}°"
    );
    assert!(worst < allowed, "{worst} vs {allowed}");
    // docs/RESULTS.md, "Live re-stylisation": 13.9° ramped, 67.7° unramped, 9.1° steady.
    common::figures::value("largest extra turn, ramped (°)", worst, "13.9", 0.05);
    common::figures::value("largest extra turn, unramped (°)", pop, "67.7", 0.05);
    common::figures::value("largest extra turn, no changes (°)", steady, "9.1", 0.05);
    // The weight ramped (0.25 s = 7.5 frames at 30 fps), not jumped.
    assert!(
        weights[110] > 0.8 && weights[117] == 0.0,
        "{:?}",
        &weights[108..120]
    );
    assert_eq!(live.style(), Some(("young", "old")));
    // The walk ended: Γ faded out, and the held pose comes through unchanged (the root's
    // travel scaled up to there, so only rotations compare).
    assert_eq!(weights[weights.len() - 1], 0.0);
    assert!(weights[walked..].windows(2).all(|w| w[1] <= w[0]));
    let mut out = vec![0.0; last.len()];
    live.process(&last, &mut out);
    let rotations = clip
        .skeleton
        .rotation_channels_of(&(0..clip.skeleton.len()).collect::<Vec<_>>());
    for c in rotations {
        assert!(angle(out[c], last[c]) < 1e-9, "channel {c}");
    }
}

/// Bad requests are refused with a reason: a weight outside [-2, 2], a Γ that is not by
/// gait phase, a skeleton without the changed joints.
#[test]
fn bad_live_requests_are_refused() {
    let (model, clip, map) = setup();
    let mut live = LiveRestyler::new(&clip.skeleton, &map, 30.0, Space::Euler, 0.25).unwrap();
    let mf = pair(&model, "masculine", "feminine");
    for weight in [f64::NAN, 1e6, -1e308, 3e38, 2.01] {
        let e = live.set_style(&mf, weight).unwrap_err();
        assert!(e.to_string().contains("is outside [-2, 2]"), "{e}");
        assert!(live.set_weight(weight).is_err());
    }
    let mut piecewise = mf[0].clone();
    piecewise.cycle_bins = None;
    let e = live.set_style(&[piecewise], 1.0).unwrap_err();
    assert!(e.to_string().contains("cycle"), "{e}");
    let mut renamed = mf[0].clone();
    renamed.joints[0].name = "NoSuchJoint".into();
    let e = live.set_style(&[renamed], 1.0).unwrap_err();
    assert!(e.to_string().contains("NoSuchJoint"), "{e}");
    // Nothing was set: frames pass through.
    let f = clip.motion.frame(0).to_vec();
    let mut out = vec![0.0; f.len()];
    live.process(&f, &mut out);
    assert_eq!(out, f);
}

/// The engine restyles each frame before the next one arrives (lock-step over real sockets),
/// sends it as `/motif/frame` to the target and records it; the frames are exactly what the
/// stage gives on the same frames with the segmenter's action (computed here), to the OSC
/// float's precision; and they carry Γ (the changed joints moved by degrees).
#[test]
fn the_engine_restyles_frame_by_frame_to_the_target_and_the_recording() {
    let (model, clip, map) = setup();
    let target = Target::bind();
    let record = tempfile::tempdir().unwrap();
    let engine = common::engine::start(&format!(
        "[[performers]]\nname = \"p1\"\nfps = 30\n\n[record]\ndir = {:?}\n\n\
         [restyle]\ntarget = \"127.0.0.1:{}\"\nrecord = true\nfrom = \"masculine\"\n\
         to = \"feminine\"\nweight = 1.0\n",
        record.path(),
        target.port()
    ));
    let socket = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    let mut received = Vec::new();
    let started = std::time::Instant::now();
    for (t, f) in clip.motion.frames().enumerate() {
        received.push(lock_step(&socket, engine.port, &target, "p1", t as u64, f));
    }
    let per_frame = started.elapsed().as_secs_f64() / clip.motion.len() as f64;
    let events = engine.stop();
    common::engine::one_masculine_walk(&events, "p1", clip.motion.len());
    println!("lock-step round trip {:.3} ms per frame", per_frame * 1e3);

    // The same frames through the stage here, with the action the segmenter sees.
    let maps = CanonicalMaps::builtin();
    let mut segmenter = motif::segment::Segmenter::new(
        &model,
        &clip.skeleton,
        &maps,
        motif::segment::SegmenterConfig::default(),
    )
    .unwrap();
    let mut live = LiveRestyler::new(&clip.skeleton, &map, 30.0, Space::Rotation, 0.25).unwrap();
    live.set_style(&pair(&model, "masculine", "feminine"), 1.0)
        .unwrap();
    let mut out = vec![0.0; clip.motion.channels()];
    let mut moved = 0.0f64;
    let mut full = Vec::new();
    for (t, f) in clip.motion.frames().enumerate() {
        // What the engine got: OSC floats.
        let f: Vec<f64> = f.iter().map(|&v| v as f32 as f64).collect();
        let f = f.as_slice();
        live.observe_action(segmenter.current_action());
        live.process(f, &mut out);
        segmenter.process_numbered(t as u64, f, |_, _| {});
        for c in 0..out.len() {
            let tolerance = 1e-6 * out[c].abs().max(1.0) * 8.0;
            assert!(
                (received[t][c] - out[c]).abs() <= tolerance,
                "frame {t} channel {c}: {} vs {}",
                received[t][c],
                out[c]
            );
            moved = moved.max(angle(out[c], f[c]));
        }
        full.push(live.effective_weight() == 1.0);
    }
    assert!(moved > 5.0, "Γ moved nothing: {moved}°");

    // Once at full weight (phase locked, the walk's onset seen, faded in), what came back is
    // the offline `restyle` of the same clip within the stated tolerance: each changed joint
    // within 1.5° on average, and at worst within what Γ's steepest change does over the
    // largest live phase error the phase test allows (0.08 of a cycle): the live phase runs
    // on at the last cycles' length, the offline one knows where the next contact is.
    let walk = pair(&model, "masculine", "feminine")
        .into_iter()
        .find(|d| d.action == "walk")
        .unwrap();
    let offline = walk
        .apply(&clip.skeleton, &map, &clip.motion, 1.0, Space::Rotation)
        .unwrap();
    let changed: Vec<usize> = walk
        .joints
        .iter()
        .map(|j| clip.skeleton.find(&j.name).unwrap())
        .collect();
    let locked: Vec<usize> = (0..clip.motion.len()).filter(|&t| full[t]).collect();
    assert!(locked.len() > 100, "{} frames at full weight", locked.len());
    let (mut sum, mut worst, mut count) = (0.0, 0.0f64, 0);
    for &t in &locked {
        let (a, b) = (
            rotations(&clip, &received[t]),
            rotations(&clip, offline.frame(t)),
        );
        let index = |j: usize| {
            clip.skeleton.joints()[..j]
                .iter()
                .filter(|x| !x.rotation_channels().is_empty())
                .count()
        };
        for &j in &changed {
            let d = a[index(j)].angle_to(&b[index(j)]).to_degrees();
            sum += d;
            worst = worst.max(d);
            count += 1;
        }
    }
    let mean = sum / count as f64;
    let bins = walk.cycle_bins.unwrap();
    let gamma = |b: usize, j: usize| {
        let v = &walk.rotation[(b % bins * walk.joints.len() + j) * 3..][..3];
        nalgebra::UnitQuaternion::from_scaled_axis(nalgebra::Vector3::new(
            v[0] as f64,
            v[1] as f64,
            v[2] as f64,
        ))
    };
    let steepest = (0..bins)
        .flat_map(|b| (0..walk.joints.len()).map(move |j| (b, j)))
        .map(|(b, j)| gamma(b, j).angle_to(&gamma(b + 1, j)).to_degrees() * bins as f64)
        .fold(0.0, f64::max);
    let allowed = steepest * 0.08;
    println!(
        "live replay against offline restyle, {} frames at full weight: mean {mean:.2}°, \
         worst {worst:.2}° (Γ's steepest {steepest:.0}° per cycle: allowed {allowed:.1}°)",
        locked.len()
    );
    assert!(
        mean < 1.5 && worst < allowed,
        "mean {mean}°, worst {worst}°"
    );
    // docs/RESULTS.md, "Live re-stylisation": 0.72° on average, 11.3° at worst (the frames come
    // back as OSC floats, hence the tolerances).
    common::figures::value("live against offline restyle, mean (°)", mean, "0.72", 0.01);
    common::figures::value(
        "live against offline restyle, worst (°)",
        worst,
        "11.3",
        0.1,
    );

    // The recording holds the same frames.
    let recorded = Clip::read(record.path().join("p1.restyled.bvh")).unwrap();
    assert_eq!(recorded.motion.len(), clip.motion.len());
    assert!(recorded.skeleton.same_layout(&clip.skeleton));
    for (t, f) in recorded.motion.frames().enumerate() {
        for c in 0..f.len() {
            assert!(
                (f[c] - received[t][c]).abs() <= 1e-4 * f[c].abs().max(1.0),
                "{t} {c}"
            );
        }
    }
}
