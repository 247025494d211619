//! The worker pool: a fixed number of threads (by default one per core) that run every
//! performer's pipeline, so the engine's thread count does not grow with its performers.
//!
//! The source pushes a performer's frames onto its own single-producer, single-consumer ring
//! (`ringbuf`; full: the new frame is dropped and counted) and wakes the performer: the first
//! wake puts it on the pool's one ready queue, and any idle worker takes it from there, so a
//! performer whose segment is being decided (the heaviest frame) holds up no one but itself.
//! A performer's state (idle, scheduled, running, running with more work waiting) makes sure
//! it is on the queue at most once and run by one worker at a time, so its frames are
//! processed in order. A worker takes the performer's style requests, then up to [`BATCH`]
//! frames, and puts it back on the queue if more are waiting, so one busy performer does not
//! hold up the others.

use std::sync::atomic::{AtomicU8, Ordering, fence};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, RecvTimeoutError, Sender, unbounded};

pub use super::worker::Shared;
use super::worker::Task;

/// Frames a worker takes from one performer before it turns to the next.
pub const BATCH: usize = 64;

/// How often a worker settles the streams of performers gone silent and brings idle
/// performers' counters up to date (`/metrics`).
const SWEEP: Duration = Duration::from_millis(100);

/// Nothing waiting.
const IDLE: u8 = 0;
/// On the ready queue.
const SCHEDULED: u8 = 1;
/// A worker is running it.
const RUNNING: u8 = 2;
/// A worker is running it, and more work came meanwhile.
const NOTIFIED: u8 = 3;

/// One performer as the pool holds it.
struct Slot {
    state: AtomicU8,
    /// Taken by one worker at a time (the state makes sure of it; the lock is never waited
    /// for but at [`Waker::close`]); `None` once finished.
    task: Mutex<Option<Box<Task>>>,
    shared: Arc<Shared>,
}

/// What a worker is asked to do.
enum Job {
    /// This performer has frames or requests waiting.
    Ready(Arc<Slot>),
    /// The performer's stream has ended: take what is waiting, finish it, then say so.
    Close(Arc<Slot>, Sender<()>),
    /// End the thread.
    Stop,
}

/// Wakes the pool for one performer.
#[derive(Clone)]
pub struct Waker {
    slot: Arc<Slot>,
    ready: Sender<Job>,
}

impl std::fmt::Debug for Waker {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Waker").finish_non_exhaustive()
    }
}

impl Waker {
    /// Tells the pool that work is waiting (nothing if the performer is already queued; a
    /// note for the worker if it is running).
    pub fn wake(&self) {
        schedule(&self.slot, &self.ready);
    }

    /// What the source and the worker share for this performer.
    pub fn shared(&self) -> &Shared {
        &self.slot.shared
    }

    /// Ends the performer: every frame waiting is processed and its closing events are sent
    /// before this returns.
    pub fn close(&self) {
        let (tx, rx) = crossbeam_channel::bounded(1);
        if self.ready.send(Job::Close(self.slot.clone(), tx)).is_ok() {
            // An error here means the workers are gone; nothing is left to wait for.
            let _ = rx.recv();
        }
    }
}

/// Puts `slot` on the ready queue unless it is there or running already (SeqCst: a wake that
/// finds it running leaves a note the worker sees before it lets the performer go idle).
///
/// The fence orders the caller's push onto the ring (a release store of another atomic) before
/// this read of the state; with the fence after a worker's `RUNNING` store, either this wake
/// sees the worker running (and leaves a note) or the worker sees the frame. Without them a
/// frame could sit in the ring until the next wake, a frame period later.
fn schedule(slot: &Arc<Slot>, ready: &Sender<Job>) {
    fence(Ordering::SeqCst);
    let mut state = slot.state.load(Ordering::SeqCst);
    loop {
        let next = match state {
            IDLE => SCHEDULED,
            RUNNING => NOTIFIED,
            _ => return,
        };
        match slot
            .state
            .compare_exchange(state, next, Ordering::SeqCst, Ordering::SeqCst)
        {
            Ok(_) => {
                if next == SCHEDULED {
                    let _ = ready.send(Job::Ready(slot.clone()));
                }
                return;
            }
            Err(now) => state = now,
        }
    }
}

/// The worker threads and their one ready queue.
pub struct Pool {
    ready: Sender<Job>,
    threads: Vec<JoinHandle<()>>,
    /// Every performer, for the workers' sweeps of idle counters.
    slots: Arc<Mutex<Vec<Arc<Slot>>>>,
}

impl Pool {
    /// A pool of `threads` workers (0: one per core).
    pub fn new(threads: usize) -> std::io::Result<Pool> {
        let threads = match threads {
            0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
            n => n,
        };
        let (ready, jobs) = unbounded();
        let slots = Arc::new(Mutex::new(Vec::new()));
        let mut handles = Vec::with_capacity(threads);
        for i in 0..threads {
            let (jobs, ready, slots) = (jobs.clone(), ready.clone(), slots.clone());
            handles.push(
                std::thread::Builder::new()
                    .name(format!("motif-worker-{i}"))
                    .spawn(move || work(jobs, ready, slots))?,
            );
        }
        Ok(Pool {
            ready,
            threads: handles,
            slots,
        })
    }

    /// Takes `task` into the pool; the waker wakes the pool for it.
    pub(super) fn add(&mut self, task: Task, shared: Arc<Shared>) -> Waker {
        let slot = Arc::new(Slot {
            state: AtomicU8::new(IDLE),
            task: Mutex::new(Some(Box::new(task))),
            shared,
        });
        if let Ok(mut slots) = self.slots.lock() {
            slots.push(slot.clone());
        }
        Waker {
            slot,
            ready: self.ready.clone(),
        }
    }

    /// Ends every worker (after the jobs already queued) and waits for them.
    pub fn stop(self) {
        for _ in &self.threads {
            let _ = self.ready.send(Job::Stop);
        }
        for t in self.threads {
            let _ = t.join();
        }
    }
}

/// A worker's loop: takes whichever performer is ready.
fn work(jobs: Receiver<Job>, ready: Sender<Job>, slots: Arc<Mutex<Vec<Arc<Slot>>>>) {
    let mut swept = Instant::now();
    loop {
        match jobs.recv_timeout(SWEEP) {
            Ok(Job::Ready(slot)) => run(&slot, &ready),
            Ok(Job::Close(slot, done)) => {
                // Waits for a worker that may be running the performer to let it go.
                let task = slot.task.lock().ok().and_then(|mut t| t.take());
                if let Some(mut task) = task {
                    while task.run(usize::MAX) {}
                    task.finish();
                }
                // A retired performer's slot is no longer swept.
                if let Ok(mut all) = slots.lock() {
                    all.retain(|s| !Arc::ptr_eq(s, &slot));
                }
                let _ = done.send(());
            }
            Ok(Job::Stop) | Err(RecvTimeoutError::Disconnected) => break,
            Err(RecvTimeoutError::Timeout) => {}
        }
        if swept.elapsed() >= SWEEP {
            swept = Instant::now();
            let all: Vec<Arc<Slot>> = slots.lock().map(|s| s.clone()).unwrap_or_default();
            for slot in all {
                // A performer being run is up to date, or soon will be.
                if let Ok(mut task) = slot.task.try_lock()
                    && let Some(task) = task.as_mut()
                {
                    task.idle();
                }
            }
        }
    }
}

/// Runs one scheduled performer for a batch, then lets it go idle or queues it again.
fn run(slot: &Arc<Slot>, ready: &Sender<Job>) {
    slot.state.store(RUNNING, Ordering::SeqCst);
    // Pairs with the fence in `schedule`.
    fence(Ordering::SeqCst);
    let more = match slot.task.lock() {
        Ok(mut task) => task.as_mut().is_some_and(|t| t.run(BATCH)),
        Err(_) => false,
    };
    if more
        || slot
            .state
            .compare_exchange(RUNNING, IDLE, Ordering::SeqCst, Ordering::SeqCst)
            .is_err()
    {
        // More frames than a batch, or a wake while it ran (NOTIFIED): back on the queue.
        slot.state.store(SCHEDULED, Ordering::SeqCst);
        let _ = ready.send(Job::Ready(slot.clone()));
    }
}
