//! Live re-stylisation: `w·Γ` added to a stream frame by frame, indexed by the gait phase from
//! a causal cycle tracker (METHOD.md §4; the offline counterpart is
//! [`super::additive::StyleDelta::apply`]).
//!
//! - **Cycle tracker** ([`CycleTracker`]): the contacts of the offline
//!   [`super::align::foot_contacts`] (the left foot coming down through the lowest third of its
//!   height range after being up in the highest third), found causally: the range is the last
//!   three seconds', and a contact is seen one frame after it happens (the height is smoothed
//!   over three frames). The phase runs on at the recent cycle length (the mean of the cycles
//!   seen, halved again at each contact); at each contact the phase's error is spread over the
//!   next quarter cycle (longer if need be, so the phase always runs forward at half to one and
//!   a half times its rate), so it never jumps once Γ is on.
//! - **No added latency**: each frame is restyled as it arrives, at the phase estimated for it;
//!   seeing a contact a frame late only delays the phase correction.
//! - **No pops**: the weight moves towards its target by at most `1 / ramp_frames` per frame; a
//!   new style pair or a new action closes a gate at the same rate before it switches and opens
//!   it again after; and Γ is faded in over the first cycle once contacts are found and out
//!   when they stop (no contact for two cycles: the action has ended) or the foot stops moving.
//!
//! Cost per frame: one forward-kinematics solve for the foot chain, and per changed joint an
//! Euler add (or a quaternion product); no allocation after a style is set.

use std::collections::VecDeque;

use nalgebra::{UnitQuaternion, Vector3};

use super::additive::{RestyleError, Space, StyleDelta, check_live_weight};
use super::align::ContactRule;
use crate::skeleton::canonical::{CanonicalJoint, CanonicalMap};
use crate::skeleton::euler::{from_matrix_near, quaternion, to_matrix};
use crate::skeleton::kinematics::ForwardKinematics;
use crate::skeleton::{Axis, Skeleton};

/// Seconds of foot height whose range sets the contact thresholds.
const WINDOW_S: f64 = 3.0;
/// The foot's height range, over the leg's length, below which the foot is not stepping.
const MIN_LIFT: f64 = 0.04;

/// Gait phase from the left foot's contacts, frame by frame.
#[derive(Debug, Clone)]
pub struct CycleTracker {
    fk: ForwardKinematics,
    foot: usize,
    up: usize,
    min_lift: f64,
    rule: ContactRule,
    raw: [f64; 3],
    heights: VecDeque<f64>,
    window: usize,
    /// Frames taken so far.
    frames: u64,
    last_contact: Option<u64>,
    /// Frames per cycle (0: not known yet).
    cycle: f64,
    /// The phase of the latest frame, in cycles (its fraction is the phase).
    phase: f64,
    locked: bool,
    /// Per-frame phase correction, and for how many more frames.
    correction: (f64, u32),
}

impl CycleTracker {
    /// A tracker for `skeleton` (mapped by `map`) at `fps`.
    pub fn new(
        skeleton: &Skeleton,
        map: &CanonicalMap,
        fps: f64,
    ) -> Result<CycleTracker, RestyleError> {
        let foot = map
            .get(CanonicalJoint::LeftFoot)
            .ok_or_else(|| RestyleError::Joint("left_foot".into()))?;
        // The leg's length: the foot's chain of offsets up to the root.
        let joints = skeleton.joints();
        let mut leg = 0.0;
        let mut cursor = Some(foot);
        while let Some(j) = cursor {
            if joints[j].parent.is_some() {
                leg += joints[j].offset.norm();
            }
            cursor = joints[j].parent;
        }
        let window = (WINDOW_S * fps).ceil().max(3.0) as usize;
        Ok(CycleTracker {
            fk: ForwardKinematics::new(skeleton),
            foot,
            up: map.up.axis().index(),
            min_lift: MIN_LIFT * leg,
            rule: ContactRule::new(fps),
            raw: [0.0; 3],
            heights: VecDeque::with_capacity(window + 1),
            window,
            frames: 0,
            last_contact: None,
            cycle: 0.0,
            phase: 0.0,
            locked: false,
            correction: (0.0, 0),
        })
    }

    /// Forgets the stream (after a gap); the cycle length is kept as a first guess.
    pub fn reset(&mut self) {
        self.heights.clear();
        self.rule.reset();
        self.frames = 0;
        self.last_contact = None;
        self.locked = false;
        self.correction = (0.0, 0);
    }

    /// The phase (0..1) of the latest frame, once a cycle has been seen.
    pub fn phase(&self) -> Option<f64> {
        self.locked.then(|| self.phase.rem_euclid(1.0))
    }

    /// Frames per cycle, once known.
    pub fn cycle_frames(&self) -> Option<f64> {
        (self.cycle > 0.0).then_some(self.cycle)
    }

    /// Whether the feet are stepping: a phase, and a contact within the last two cycles.
    pub fn stepping(&self) -> bool {
        match (self.locked, self.last_contact) {
            (true, Some(last)) => ((self.frames - 1 - last) as f64) < 2.0 * self.cycle + 1.0,
            _ => false,
        }
    }

    /// Takes the next frame.
    pub fn push(&mut self, frame: &[f64]) {
        let now = self.frames;
        self.frames += 1;
        if self.locked {
            self.phase += 1.0 / self.cycle;
            if self.correction.1 > 0 {
                self.phase += self.correction.0;
                self.correction.1 -= 1;
            }
        }
        let height = self.fk.solve_joint(frame, self.foot).1[self.up];
        self.raw = if now == 0 {
            [height; 3]
        } else {
            [self.raw[1], self.raw[2], height]
        };
        if now == 0 {
            return;
        }
        // The smoothed height of frame `now − 1`.
        let smoothed = (self.raw[0] + self.raw[1] + self.raw[2]) / 3.0;
        if self.heights.len() == self.window {
            self.heights.pop_front();
        }
        self.heights.push_back(smoothed);
        let (lo, hi) = self
            .heights
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| {
                (l.min(x), h.max(x))
            });
        if hi - lo > self.min_lift && self.rule.step(now - 1, smoothed, lo, hi) {
            self.contact(now - 1, now);
        }
    }

    /// A contact at frame `at`, seen at frame `now`.
    fn contact(&mut self, at: u64, now: u64) {
        let stepping = self.stepping();
        let Some(previous) = self.last_contact.replace(at) else {
            if self.cycle > 0.0 && !self.locked {
                // After a reset: the old cycle length, until the next contact.
                self.phase = (now - at) as f64 / self.cycle;
                self.locked = true;
            }
            return;
        };
        let length = (at - previous) as f64;
        let restart = if self.cycle == 0.0 {
            self.cycle = length;
            true
        } else if length < 1.6 * self.cycle {
            self.cycle = 0.5 * self.cycle + 0.5 * length;
            false
        } else if length < 2.4 * self.cycle {
            // One contact missed.
            self.cycle = 0.5 * self.cycle + 0.25 * length;
            false
        } else {
            // A pause: the old cycle length stands until the next contact.
            !stepping
        };
        let truth = (now - at) as f64 / self.cycle;
        if restart || !self.locked {
            self.phase = truth;
            self.locked = true;
            self.correction = (0.0, 0);
        } else {
            let error = (truth - self.phase + 0.5).rem_euclid(1.0) - 0.5;
            // Over a quarter cycle, or longer so that the phase runs at least half and at
            // most one and a half times its rate.
            let steps = (self.cycle / 4.0)
                .max(2.0 * error.abs() * self.cycle)
                .round()
                .max(1.0);
            self.correction = (error / steps, steps as u32);
        }
    }
}

/// One action's Γ, resolved against the stream's skeleton.
#[derive(Debug, Clone)]
struct Prepared {
    delta: StyleDelta,
    /// Per changed joint: its rotation axes and channels.
    joints: Vec<(Vec<Axis>, Vec<usize>)>,
}

/// The stage.
#[derive(Debug, Clone)]
pub struct LiveRestyler {
    tracker: CycleTracker,
    space: Space,
    fps: f64,
    styles: Vec<Prepared>,
    /// A new pair (and its weight) waiting for the gate to close.
    pending: Option<(Vec<Prepared>, f64)>,
    active: Option<usize>,
    want: Option<usize>,
    gate: f64,
    fade: f64,
    weight: f64,
    target: f64,
    ramp: f64,
    horizontal: Option<Vec<usize>>,
    skeleton: Skeleton,
    previous_in: Vec<f64>,
    root_out: Vec<f64>,
    scratch: Vec<f64>,
    started: bool,
}

impl LiveRestyler {
    /// A stage for `skeleton` (mapped by `map`) at `fps`; weight and style changes ramp over
    /// `ramp_s` seconds. It passes frames through unchanged until a style is set.
    pub fn new(
        skeleton: &Skeleton,
        map: &CanonicalMap,
        fps: f64,
        space: Space,
        ramp_s: f64,
    ) -> Result<LiveRestyler, RestyleError> {
        let channels = skeleton.channel_count();
        Ok(LiveRestyler {
            tracker: CycleTracker::new(skeleton, map, fps)?,
            space,
            fps,
            styles: Vec::new(),
            pending: None,
            active: None,
            want: None,
            gate: 0.0,
            fade: 0.0,
            weight: 0.0,
            target: 0.0,
            ramp: 1.0 / (ramp_s * fps).max(1.0),
            horizontal: super::joints::horizontal_channels(skeleton, map),
            skeleton: skeleton.clone(),
            previous_in: vec![0.0; channels],
            root_out: vec![0.0; channels],
            scratch: Vec::new(),
            started: false,
        })
    }

    /// Restyles towards the pair of `deltas` (one per action, all of one `from → to`) at
    /// `weight`. The same pair only moves the weight; another pair fades the current one out
    /// first.
    pub fn set_style(&mut self, deltas: &[StyleDelta], weight: f64) -> Result<(), RestyleError> {
        check_live_weight(weight)?;
        let pair = |d: &StyleDelta| (d.from.clone(), d.to.clone());
        let same = !self.styles.is_empty()
            && self.styles.len() == deltas.len()
            && self
                .styles
                .iter()
                .zip(deltas)
                .all(|(p, d)| pair(&p.delta) == pair(d) && p.delta.action == d.action);
        if same {
            self.pending = None;
            self.target = weight;
            return Ok(());
        }
        let mut prepared = Vec::with_capacity(deltas.len());
        for d in deltas {
            if d.cycle_bins.is_none() {
                return Err(RestyleError::NotCycle);
            }
            let joints = d
                .joints
                .iter()
                .map(|j| {
                    let index = self
                        .skeleton
                        .find(&j.name)
                        .filter(|&i| {
                            self.skeleton.joints()[i].rotation_order().len() == j.order.len()
                        })
                        .ok_or_else(|| RestyleError::Joint(j.name.clone()))?;
                    Ok(self.skeleton.joints()[index]
                        .rotation_channels()
                        .into_iter()
                        .unzip())
                })
                .collect::<Result<Vec<_>, RestyleError>>()?;
            prepared.push(Prepared {
                delta: d.clone(),
                joints,
            });
        }
        let widest = prepared
            .iter()
            .map(|p| p.delta.euler.len().max(p.delta.rotation.len()))
            .max()
            .unwrap_or(0);
        self.scratch.resize(self.scratch.len().max(widest), 0.0);
        self.pending = Some((prepared, weight));
        Ok(())
    }

    /// Sets the weight to move to (ramped from the next frame on); it must be in
    /// [`LIVE_WEIGHTS`].
    pub fn set_weight(&mut self, weight: f64) -> Result<(), RestyleError> {
        check_live_weight(weight)?;
        self.target = weight;
        Ok(())
    }

    /// The action under way, as the segmenter sees it: `None` (background, or not known)
    /// keeps the current one; an action without a Γ for the pair fades Γ out.
    pub fn observe_action(&mut self, action: Option<&str>) {
        let Some(action) = action else {
            return;
        };
        let styles = match &self.pending {
            Some((p, _)) => p,
            None => &self.styles,
        };
        self.want = styles.iter().position(|p| p.delta.action == action);
    }

    /// The pair restyled towards (the pending one while switching).
    pub fn style(&self) -> Option<(&str, &str)> {
        let styles = self.pending.as_ref().map_or(&self.styles, |p| &p.0);
        styles
            .first()
            .map(|p| (p.delta.from.as_str(), p.delta.to.as_str()))
    }

    /// The weight applied to the last frame (ramp, gate and fade included).
    pub fn effective_weight(&self) -> f64 {
        self.weight * self.gate * self.fade
    }

    /// The gait phase of the last frame, once known.
    pub fn phase(&self) -> Option<f64> {
        self.tracker.phase()
    }

    /// The cycle tracker.
    pub fn tracker(&self) -> &CycleTracker {
        &self.tracker
    }

    /// Forgets the stream (after a gap): the tracker restarts and Γ fades in again.
    pub fn reset(&mut self) {
        self.tracker.reset();
        self.fade = 0.0;
        self.started = false;
    }

    /// Restyles one frame into `out` (same length as `frame`, the skeleton's channels).
    pub fn process(&mut self, frame: &[f64], out: &mut [f64]) {
        out.copy_from_slice(frame);
        self.tracker.push(frame);
        // The gate: open while the wanted Γ is the active one, else closing towards a switch.
        let open = self.pending.is_none() && self.want == self.active && self.active.is_some();
        self.gate = if open {
            (self.gate + self.ramp).min(1.0)
        } else {
            (self.gate - self.ramp).max(0.0)
        };
        if self.gate == 0.0 {
            if let Some((styles, weight)) = self.pending.take() {
                let action = self
                    .want
                    .or(self.active)
                    .and_then(|i| self.styles.get(i))
                    .map(|p| p.delta.action.clone());
                self.styles = styles;
                self.want =
                    action.and_then(|a| self.styles.iter().position(|p| p.delta.action == a));
                self.weight = weight;
                self.target = weight;
            }
            self.active = self.want;
        }
        self.weight += (self.target - self.weight).clamp(-self.ramp, self.ramp);
        let cycle = self.tracker.cycle_frames().unwrap_or(self.fps);
        self.fade = if self.tracker.stepping() {
            (self.fade + 1.0 / cycle).min(1.0)
        } else {
            (self.fade - 1.0 / cycle.min(self.fps)).max(0.0)
        };
        let w = self.effective_weight();
        let mut speed = 1.0;
        if let (Some(i), Some(phase)) = (self.active, self.tracker.phase())
            && w != 0.0
        {
            self.apply(i, phase, w, out);
            speed = 1.0 + w * (self.styles[i].delta.speed_ratio - 1.0);
        }
        // The root's horizontal travel, scaled by the speed ratio (continuous in time).
        if let Some(h) = &self.horizontal {
            for &c in h {
                self.root_out[c] = if self.started {
                    self.root_out[c] + speed * (frame[c] - self.previous_in[c])
                } else {
                    frame[c]
                };
                out[c] = self.root_out[c];
            }
        }
        self.previous_in.copy_from_slice(frame);
        self.started = true;
    }

    fn apply(&mut self, style: usize, phase: f64, w: f64, out: &mut [f64]) {
        let Prepared { delta, joints } = &self.styles[style];
        match self.space {
            Space::Euler => {
                let width: usize = joints.iter().map(|j| j.1.len()).sum();
                let gamma = &mut self.scratch[..width];
                delta.at_phase(&delta.euler, width, phase, gamma);
                for (&c, g) in joints.iter().flat_map(|j| &j.1).zip(gamma.iter()) {
                    out[c] += w * g;
                }
            }
            Space::Rotation => {
                let width = 3 * joints.len();
                let gamma = &mut self.scratch[..width];
                delta.at_phase(&delta.rotation, width, phase, gamma);
                for (jn, (axes, channels)) in joints.iter().enumerate() {
                    let g = &gamma[3 * jn..3 * jn + 3];
                    let offset =
                        UnitQuaternion::from_scaled_axis(Vector3::new(g[0], g[1], g[2]) * w);
                    let mut angles = [0.0; 3];
                    let n = channels.len();
                    for (k, &c) in channels.iter().enumerate() {
                        angles[k] = out[c];
                    }
                    let q = quaternion(&to_matrix(axes, &angles[..n])) * offset;
                    let e = from_matrix_near(axes, q.to_rotation_matrix().matrix(), &angles[..n]);
                    for (k, &c) in channels.iter().enumerate() {
                        out[c] = e[k];
                    }
                }
            }
        }
    }
}
