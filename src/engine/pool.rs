//! The worker pool: a fixed number of threads (by default one per core) that run every
//! performer's pipeline, so the engine's thread count does not grow with its performers.
//!
//! Each performer belongs to one worker for its whole life (the one with fewest performers when
//! it arrived), so its frames are processed in order by one thread at a time with no lock on
//! the pipeline. The source pushes a performer's frames onto its own single-producer,
//! single-consumer ring (`ringbuf`; full: the new frame is dropped and counted) and wakes the
//! worker with the performer's slot number, at most one wake in flight per performer (the
//! `scheduled` flag). A woken worker takes the performer's style requests, then up to
//! [`BATCH`] frames, and wakes itself again if more are waiting, so one busy performer does
//! not hold up the others on its worker.

use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, RecvTimeoutError, Sender, unbounded};

pub use super::worker::Shared;
use super::worker::Task;

/// Frames a worker takes from one performer before it turns to the next.
pub const BATCH: usize = 64;

/// How often a worker brings idle performers' counters up to date (`/metrics`).
const SWEEP: Duration = Duration::from_millis(250);

/// What a worker is asked to do.
enum Job {
    /// Take a new performer into this slot.
    Add(usize, Box<Task>),
    /// The performer in this slot has frames or requests waiting.
    Ready(usize),
    /// The performer's stream has ended: take what is waiting, finish it, then say so.
    Close(usize, Sender<()>),
    /// End the thread.
    Stop,
}

/// Wakes the worker that holds one performer.
#[derive(Clone)]
pub struct Waker {
    shared: Arc<Shared>,
    jobs: Sender<Job>,
    slot: usize,
}

impl std::fmt::Debug for Waker {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Waker").field("slot", &self.slot).finish()
    }
}

impl Waker {
    /// Tells the worker that work is waiting (nothing if a wake is already on its way).
    pub fn wake(&self) {
        // SeqCst on both sides: a producer that finds the flag set knows the worker has not
        // yet cleared it, so the worker's next look at the ring sees the frame just pushed.
        if !self.shared.scheduled.swap(true, Ordering::SeqCst) {
            let _ = self.jobs.send(Job::Ready(self.slot));
        }
    }

    /// What the source and the worker share for this performer.
    pub fn shared(&self) -> &Shared {
        &self.shared
    }

    /// Ends the performer: every frame waiting is processed and its closing events are sent
    /// before this returns.
    pub fn close(&self) {
        let (tx, rx) = crossbeam_channel::bounded(1);
        if self.jobs.send(Job::Close(self.slot, tx)).is_ok() {
            // An error here means the worker is gone; nothing is left to wait for.
            let _ = rx.recv();
        }
    }
}

/// The worker threads.
pub struct Pool {
    workers: Vec<Worker>,
}

struct Worker {
    jobs: Sender<Job>,
    thread: Option<JoinHandle<()>>,
    /// Performers given to it so far (its next slot number).
    performers: usize,
}

impl Pool {
    /// A pool of `threads` workers (0: one per core).
    pub fn new(threads: usize) -> std::io::Result<Pool> {
        let threads = match threads {
            0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
            n => n,
        };
        let mut workers = Vec::with_capacity(threads);
        for i in 0..threads {
            let (tx, rx) = unbounded();
            let own = tx.clone();
            let thread = std::thread::Builder::new()
                .name(format!("motif-worker-{i}"))
                .spawn(move || work(rx, own))?;
            workers.push(Worker {
                jobs: tx,
                thread: Some(thread),
                performers: 0,
            });
        }
        Ok(Pool { workers })
    }

    /// How many worker threads there are.
    pub fn threads(&self) -> usize {
        self.workers.len()
    }

    /// Gives `task` to the worker with fewest performers; the waker wakes that worker for it.
    pub(super) fn add(&mut self, task: Task, shared: Arc<Shared>) -> Waker {
        let worker = self
            .workers
            .iter_mut()
            .min_by_key(|w| w.performers)
            .expect("a pool has at least one worker");
        let slot = worker.performers;
        worker.performers += 1;
        let _ = worker.jobs.send(Job::Add(slot, Box::new(task)));
        Waker {
            shared,
            jobs: worker.jobs.clone(),
            slot,
        }
    }

    /// Ends every worker (after the jobs already sent) and waits for them.
    pub fn stop(mut self) {
        for w in &self.workers {
            let _ = w.jobs.send(Job::Stop);
        }
        for w in &mut self.workers {
            if let Some(t) = w.thread.take() {
                let _ = t.join();
            }
        }
    }
}

/// A worker's loop: its performers in slots, woken by jobs.
fn work(jobs: Receiver<Job>, own: Sender<Job>) {
    let mut tasks: Vec<Option<Box<Task>>> = Vec::new();
    let mut swept = Instant::now();
    loop {
        match jobs.recv_timeout(SWEEP) {
            Ok(Job::Add(slot, task)) => {
                if tasks.len() <= slot {
                    tasks.resize_with(slot + 1, || None);
                }
                tasks[slot] = Some(task);
            }
            Ok(Job::Ready(slot)) => {
                if let Some(Some(task)) = tasks.get_mut(slot) {
                    task.shared().scheduled.swap(false, Ordering::SeqCst);
                    if task.run(BATCH) && !task.shared().scheduled.swap(true, Ordering::SeqCst) {
                        let _ = own.send(Job::Ready(slot));
                    }
                }
            }
            Ok(Job::Close(slot, done)) => {
                if let Some(mut task) = tasks.get_mut(slot).and_then(Option::take) {
                    while task.run(usize::MAX) {}
                    task.finish();
                }
                let _ = done.send(());
            }
            Ok(Job::Stop) | Err(RecvTimeoutError::Disconnected) => break,
            Err(RecvTimeoutError::Timeout) => {}
        }
        if swept.elapsed() >= SWEEP {
            swept = Instant::now();
            for task in tasks.iter_mut().flatten() {
                task.idle();
            }
        }
    }
}
