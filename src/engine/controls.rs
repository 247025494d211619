//! Style requests on their way to performers (from the OSC socket and the WebSocket): each
//! performer has a short queue of them, and a request wakes the worker that holds the
//! performer, as a frame does (see [`super::pool`]).

use std::collections::HashMap;
use std::sync::Mutex;

use crossbeam_channel::{Sender, TrySendError};

use super::pool::Waker;
use crate::codec::osc::StyleCommand;

/// Why a style request was not passed on.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ControlError {
    /// No such performer (yet).
    #[error("no performer named {0:?}")]
    UnknownPerformer(String),
    /// The performer's request queue is full.
    #[error("performer {0:?} has too many requests waiting")]
    Busy(String),
}

/// Style requests waiting per performer.
pub const CONTROL_QUEUE: usize = 64;

/// Routes style requests to performers (shared by the OSC socket and the WebSocket).
#[derive(Debug, Default)]
pub struct Controls {
    senders: Mutex<HashMap<String, (Sender<StyleCommand>, Waker)>>,
}

impl Controls {
    /// Routes requests for `performer` to `tx`, waking its worker with `waker`.
    pub fn register(&self, performer: &str, tx: Sender<StyleCommand>, waker: Waker) {
        if let Ok(mut map) = self.senders.lock() {
            map.insert(performer.to_string(), (tx, waker));
        }
    }

    /// Stops routing requests to `performer` (retired).
    pub fn unregister(&self, performer: &str) {
        if let Ok(mut map) = self.senders.lock() {
            map.remove(performer);
        }
    }

    /// Passes `command` to its performer.
    pub fn send(&self, command: StyleCommand) -> Result<(), ControlError> {
        let map = self
            .senders
            .lock()
            .map_err(|_| ControlError::UnknownPerformer(command.performer.clone()))?;
        let Some((tx, waker)) = map.get(&command.performer) else {
            return Err(ControlError::UnknownPerformer(command.performer));
        };
        let name = command.performer.clone();
        tx.try_send(command).map_err(|e| match e {
            TrySendError::Full(_) => ControlError::Busy(name.clone()),
            TrySendError::Disconnected(_) => ControlError::UnknownPerformer(name.clone()),
        })?;
        waker.wake();
        Ok(())
    }
}

impl crate::sinks::ws::Requests for Controls {
    fn style(&self, command: StyleCommand) -> Result<(), String> {
        self.send(command).map_err(|e| e.to_string())
    }
}
