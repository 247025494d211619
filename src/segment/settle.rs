//! How onsets and decided segments are sent and settled: an onset once the best path has been
//! in an action long enough, a segment emitted once, an onset it does not confirm cancelled,
//! and at the end of the stream whatever is still open settled.

use super::decoder::Span;
use super::event::Pending;
use super::{Event, Segmenter};

impl Segmenter {
    /// Emits `span` as a segment unless it (or a later one) was already emitted.
    pub(super) fn emit_new(&mut self, span: Span, emit: &mut impl FnMut(&Self, Event)) {
        if self.is_new(span) {
            self.emitted = Some(span);
            if let Some(p) = self.pending {
                if p.confirmed_by(&span) {
                    self.pending = None;
                } else if span.end >= p.start {
                    // A segment decided over or past the onset's frames, not its own.
                    self.cancel(emit);
                }
            }
            let segment = self.decide(span);
            emit(self, Event::Segment(segment));
        }
    }

    /// Whether `span` would be emitted: neither it nor a later segment was.
    pub(super) fn is_new(&self, span: Span) -> bool {
        self.emitted
            .is_none_or(|e| e.start < span.start || e.action != span.action)
    }

    /// Emits the pending onset's `cancel`.
    pub(super) fn cancel(&mut self, emit: &mut impl FnMut(&Self, Event)) {
        if let Some(p) = self.pending.take() {
            emit(
                self,
                Event::Cancel {
                    action: p.action,
                    start_frame: p.start_frame,
                    frame: self.frames.saturating_sub(1),
                },
            );
        }
    }

    /// After an observation the decoder cannot score: the open segment is settled as far as
    /// it was decided, the stage restarts from the next frame, and the reset is counted.
    pub(super) fn start_over(&mut self, emit: &mut impl FnMut(&Self, Event)) {
        self.counts.decoder_resets += 1;
        self.flush(&mut *emit);
        self.reset();
    }

    /// Ends the stream: a segment still open (or decided but not yet emitted) is emitted now,
    /// and an onset that none of them confirms is cancelled.
    pub fn flush(&mut self, mut emit: impl FnMut(&Self, Event)) {
        if self.decoder.frame() == 0 {
            return;
        }
        let now = self.decoder.frame() - 1;
        let (model, start, last) = self.decoder.best_path();
        if let Some(span) = last {
            self.emit_new(span, &mut emit);
        }
        if model > 0 {
            self.emit_new(
                Span {
                    action: model,
                    start,
                    end: now,
                },
                &mut emit,
            );
        }
        self.cancel(&mut emit);
    }

    /// An `onset` once the best path has been inside action `model` (since observation
    /// `start`) for `onset_s`.
    pub(super) fn onset_if_due(
        &mut self,
        model: usize,
        start: u64,
        now: u64,
        emit: &mut impl FnMut(&Self, Event),
    ) {
        if model > 0
            && now.saturating_sub(start) >= (self.config.onset_s * self.fps) as u64
            && self.onset != Some((model, start))
        {
            // The same action still under way, from another start on the best path: only the
            // estimate of where it began moved, so nothing is sent (the segment will say where);
            // the onset now stands for this path.
            self.onset = Some((model, start));
            let moved = match self.pending.as_mut() {
                Some(p) if p.action == model => {
                    p.start = start;
                    p.at = now;
                    true
                }
                _ => false,
            };
            if !moved {
                if self.pending.is_some() {
                    self.cancel(emit);
                }
                let start_frame = self.first_frame(start, now).saturating_sub(self.lag);
                self.pending = Some(Pending {
                    action: model,
                    start,
                    at: now,
                    start_frame,
                });
                emit(
                    self,
                    Event::Onset {
                        action: model,
                        start_frame,
                        frame: self.frames - 1,
                    },
                );
            }
        }
    }
}
