//! Retiring performers that have gone: one not named in the config that has sent nothing for
//! `limits.performer_idle_s` is finished as at shutdown (its open segment settled, its last
//! `counters` event written, its recording closed) and its slot freed, so one-frame junk
//! names cannot fill `limits.max_performers` for the engine's lifetime. If it comes back it
//! starts afresh (a new recording file, its counters from zero).

use super::Engine;

impl Engine {
    /// Retires every performer idle for `limits.performer_idle_s`; the receive loop calls it
    /// a few times a second ([`crate::sources::Router::tick`]).
    pub fn retire_idle(&mut self) {
        let now = self.now();
        let idle = self.config.limits.performer_idle_s;
        let gone: Vec<String> = self
            .performers
            .iter()
            .filter(|(_, h)| !h.declared && now - h.last >= idle)
            .map(|(name, _)| name.clone())
            .collect();
        for name in gone {
            if self.retire(&name) {
                self.report.retired += 1;
                tracing::info!(performer = %name, "retired after {idle} s without a frame");
            }
        }
    }

    /// Finishes `name` as at shutdown and frees its slot; false if it was not running. Returns
    /// once its worker has taken every queued frame and finished it (its `counters` event sent).
    pub(super) fn retire(&mut self, name: &str) -> bool {
        let Some(handle) = self.performers.remove(name) else {
            return false;
        };
        self.controls.unregister(name);
        handle.waker.close();
        if let Ok(mut metrics) = self.metrics.performers.lock() {
            metrics.remove(name);
        }
        true
    }
}
