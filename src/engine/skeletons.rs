//! Skeletons sent over the wire (`/motif/skeleton`, `docs/PROTOCOL.md`): a performer's
//! hierarchy as the text of a BVH `HIERARCHY` or an ASF file, so a capture system on a rig the
//! config does not name needs no file on the engine's machine and no joint map written by hand
//! (the joints are mapped as a file's are, [`crate::skeleton::canonical`]).
//!
//! The skeleton is the performer's from then on, and its frames carry that skeleton's channels.
//! A sender sends it before its first frame and again now and then (UDP may lose a datagram): the
//! same skeleton again changes nothing. A different one finishes the performer's pipeline as at
//! shutdown (its open segment settled, its `counters` event written, its recording closed) and
//! starts a new one on the new skeleton, so a frame is never read against the wrong skeleton.
//! A skeleton the performer's model cannot run on is refused with a counted reason and the
//! performer keeps the one it had.

use crate::clip::hierarchy::skeleton_of_text;
use crate::codec::osc::SkeletonMessage;
use crate::segment::Segmenter;

use super::{Engine, config};

impl Engine {
    /// Takes a performer's skeleton from the wire.
    pub(super) fn wire_skeleton(&mut self, message: SkeletonMessage) {
        let name = message.performer.as_str();
        if !config::valid_name(name) {
            self.count_rejection("bad_performer_name");
            return;
        }
        let skeleton = match skeleton_of_text(&message.text) {
            Ok(s) => s,
            Err(e) => {
                tracing::warn!(performer = %name, "/motif/skeleton: {e}");
                self.count_rejection("skeleton_unreadable");
                return;
            }
        };
        let plan = self.plans.of(name);
        let vicon = self.vicon.as_ref().is_some_and(|v| v.performer == name);
        if plan.markers || vicon {
            // Their frames are marker positions or Vicon objects mapped onto the config's body.
            self.count_rejection("skeleton_not_taken");
            return;
        }
        let current = self.wire_skeletons.get(name).unwrap_or(&plan.skeleton);
        if *current == skeleton {
            return;
        }
        if let Err(e) = Segmenter::check(&plan.model, &skeleton, &plan.maps) {
            tracing::warn!(performer = %name, "/motif/skeleton refused: {e}");
            self.count_rejection("skeleton_refused");
            return;
        }
        let known = self.wire_skeletons.contains_key(name) || self.performers.contains_key(name);
        if !known && self.wire_skeletons.len() >= self.config.limits.max_performers {
            self.count_rejection("too_many_performers");
            return;
        }
        tracing::info!(
            performer = %name,
            "skeleton of {} joints and {} channels from the wire",
            skeleton.joints().len(),
            skeleton.channel_count()
        );
        self.wire_skeletons.insert(name.to_string(), skeleton);
        self.report.skeletons += 1;
        let declared = self.plans.declares(name);
        // A performer not running yet starts on its first frame; one running starts again now
        // (a declared one is always running).
        if (self.retire(name) || declared)
            && let Err(e) = self.add_performer(name)
        {
            tracing::error!("{e}");
            self.count_rejection("performer_failed");
        }
    }
}
