//! Cost of the monitor's `pose` events on the shipped masculine walk (22 joints, 5 end sites):
//! one event (forward kinematics of the frame, the positions in a recycled buffer) and the
//! same event written as JSON text, as the sink does once for the WebSocket subscribers, against one forward-kinematics solve
//! measured in the same run. Poses are made at `websocket.pose_fps` (30 a second by default)
//! per performer, only while a subscriber asks for them.

use std::hint::black_box;
use std::sync::Arc;
use std::sync::atomic::AtomicUsize;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use motif::clip::Clip;
use motif::pipeline::pose::PoseStream;
use motif::skeleton::kinematics::ForwardKinematics;

fn poses(c: &mut Criterion) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let clip = Clip::read(root.join("replay/bandai/dataset-2_walk_masculine_002.bvh.gz")).unwrap();
    let mut group = c.benchmark_group("monitor/pose_bandai_22j");
    group.throughput(Throughput::Elements(clip.motion.len() as u64));
    let fk = ForwardKinematics::new(&clip.skeleton);
    let mut pose = fk.new_pose();
    group.bench_function("fk_solve", |b| {
        b.iter(|| {
            for frame in clip.motion.frames() {
                fk.solve(black_box(frame), &mut pose);
            }
        })
    });
    let wanted = Arc::new(AtomicUsize::new(1));
    let performer: Arc<str> = Arc::from("p");
    // A pose every frame: the stream's rate equals the pose rate.
    let mut stream = PoseStream::new(&clip.skeleton, 30.0, 30.0, wanted);
    group.bench_function("pose_event", |b| {
        b.iter(|| {
            for (n, frame) in clip.motion.frames().enumerate() {
                black_box(stream.frame(&performer, n as u64, 0.0, black_box(frame), None));
            }
            stream.reset();
        })
    });
    group.bench_function("pose_event_text", |b| {
        b.iter(|| {
            for (n, frame) in clip.motion.frames().enumerate() {
                let event = stream.frame(&performer, n as u64, 0.0, black_box(frame), None);
                black_box(event.map(|e| serde_json::to_string(&e).unwrap()));
            }
            stream.reset();
        })
    });
    group.finish();
}

criterion_group!(benches, poses);
criterion_main!(benches);
