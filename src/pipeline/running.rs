//! The part of a pipeline that runs once the input rate is known: numbering checks, live
//! re-stylisation and poses at the input rate, then gap handling, the resampler and the
//! segmenter.

use std::sync::Arc;

use super::input::Input;
use super::naming::{FrameMap, Namer};
use super::output::{Output, PipelineError, Restyled};
use super::pose::PoseStream;
use super::recycle::Buffers;
use super::restyle::Stage;
use crate::segment::{Event as SegmentEvent, InputCounts, Segmenter};
use crate::skeleton::Skeleton;
use crate::transforms::gap::GapBridge;
use crate::transforms::resample::StreamResampler;

/// The optional stages of a pipeline.
pub(super) struct Extras {
    /// Live re-stylisation, when configured.
    pub stage: Option<Stage>,
    /// Whether restyled frames are given out (a target or a recording wants them).
    pub restyled: bool,
    /// Poses for the monitor, when the engine serves them.
    pub poses: Option<PoseStream>,
}

/// A pipeline at a known rate.
pub(super) struct Running {
    name: Arc<str>,
    pub fps_in: f64,
    model_fps: f64,
    /// Gaps longer than this (seconds) restart the stream.
    bridge_gap_s: f64,
    /// Live re-stylisation, when configured.
    pub stage: Option<Stage>,
    restyled: bool,
    /// Buffers of the restyled frames given out.
    buffers: Buffers,
    resampler: Option<StreamResampler>,
    pub segmenter: Segmenter,
    namer: Namer,
    last: Option<u64>,
    previous: Vec<f64>,
    /// Fills short gaps in the frame numbers at the input rate.
    bridge: GapBridge,
    /// Model frame number of the resampler's next output.
    out_next: u64,
    /// Poses for the monitor, when the engine serves them.
    poses: Option<PoseStream>,
}

impl Running {
    pub(super) fn new(
        name: &Arc<str>,
        skeleton: &Skeleton,
        segmenter: Segmenter,
        model_fps: f64,
        fps_in: f64,
        bridge_gap_s: f64,
        extras: Extras,
    ) -> Result<Running, PipelineError> {
        let resampler = if (fps_in - model_fps).abs() > 1e-9 {
            Some(StreamResampler::new(skeleton, fps_in, model_fps)?)
        } else {
            None
        };
        // The resampler's content delay in input frames: a model frame's content is this much
        // older than its number says, so input frame numbers in events are moved back by it.
        let delay = resampler
            .as_ref()
            .map_or(0.0, StreamResampler::content_delay_frames);
        let frames = FrameMap {
            ratio: fps_in / model_fps,
            delay,
        };
        Ok(Running {
            name: name.clone(),
            fps_in,
            model_fps,
            bridge_gap_s,
            stage: extras.stage,
            restyled: extras.restyled,
            buffers: Buffers::default(),
            resampler,
            namer: Namer::new(Some(name.clone()), &segmenter, frames, fps_in),
            segmenter,
            last: None,
            previous: vec![0.0; skeleton.channel_count()],
            bridge: GapBridge::new(skeleton),
            out_next: 0,
            poses: extras.poses,
        })
    }

    /// Takes one frame of the right length.
    pub(super) fn frame(&mut self, input: &Input, counts: &mut InputCounts, out: &mut Vec<Output>) {
        match self.last {
            Some(last) if input.number == last => {
                counts.duplicated += 1;
                return;
            }
            Some(last) if input.number < last => {
                counts.out_of_order += 1;
                return;
            }
            _ => {}
        }
        self.restyle(input, out);
        if let Some(poses) = &mut self.poses {
            // As the other events: the stream's frame over its rate.
            let time = input.number as f64 / self.fps_in;
            let restyled = self.stage.as_ref().map(Stage::output);
            if let Some(pose) = poses.frame(&self.name, input.number, time, &input.values, restyled)
            {
                out.push(Output::Event(pose));
            }
        }
        self.segment(input, counts, out);
    }

    /// Live re-stylisation, restarted after a gap too long to bridge.
    fn restyle(&mut self, input: &Input, out: &mut Vec<Output>) {
        let Some(stage) = &mut self.stage else {
            return;
        };
        if self
            .last
            .is_some_and(|l| (input.number - l - 1) as f64 > self.bridge_gap_s * self.fps_in)
        {
            stage.reset();
        }
        if stage.frame(&input.values, self.segmenter.current_action()) && self.restyled {
            out.push(Output::Restyled(Restyled {
                number: input.number,
                capture_time: input.capture_time,
                arrival: input.arrival,
                values: self.buffers.fill(stage.output().iter().copied()),
            }));
        }
    }

    /// Gaps, resampling and segmentation; a frame taken becomes the last one (frames with
    /// values out of bounds never come here: the pipeline drops them first).
    fn segment(&mut self, input: &Input, counts: &mut InputCounts, out: &mut Vec<Output>) {
        let Running {
            resampler,
            segmenter,
            namer,
            last,
            previous,
            bridge,
            out_next,
            ..
        } = self;
        let mut emit = |s: &Segmenter, e: SegmentEvent| out.push(Output::Event(namer.event(s, &e)));
        let Some(resampler) = resampler else {
            // Same rate: the segmenter handles numbering, gaps and bad values itself.
            segmenter.process_numbered(input.number, &input.values, &mut emit);
            *last = Some(input.number);
            return;
        };
        let ratio = self.model_fps / self.fps_in;
        match *last {
            None => *out_next = (input.number as f64 * ratio).round() as u64,
            Some(l) => {
                let gap = input.number - l - 1;
                if gap as f64 > self.bridge_gap_s * self.fps_in {
                    counts.gaps += 1;
                    segmenter.flush(&mut emit);
                    segmenter.reset();
                    resampler.reset();
                    *out_next = (input.number as f64 * ratio).round() as u64;
                } else {
                    bridge.start(previous);
                    let bridged = &mut counts.bridged;
                    bridge.fill(&input.values, gap, |_, missing| {
                        *bridged += 1;
                        resampler.process(missing, |frame| {
                            segmenter.process_numbered(*out_next, frame, &mut emit);
                            *out_next += 1;
                        });
                    });
                }
            }
        }
        let before = *out_next;
        resampler.process(&input.values, |frame| {
            segmenter.process_numbered(*out_next, frame, &mut emit);
            *out_next += 1;
        });
        if *out_next == before {
            // A frame between two of the model's: the last one's deferred work runs now.
            segmenter.spare();
        }
        previous.copy_from_slice(&input.values);
        *last = Some(input.number);
    }

    /// Ends the stream: the open segment is emitted.
    pub(super) fn flush(&mut self, out: &mut Vec<Output>) {
        let namer = &mut self.namer;
        self.segmenter
            .flush(|s, e| out.push(Output::Event(namer.event(s, &e))));
    }
}
