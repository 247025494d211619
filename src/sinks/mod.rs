//! Where the engine's outputs go, each sink taking typed events ([`crate::pipeline::event`])
//! and writing its own wire format: JSON lines ([`lines`], which also fans each event out to
//! the others), OSC ([`osc_out`]), MQTT ([`mqtt`]), WebSocket subscribers with `/health`,
//! `/metrics`, `/status` and the monitor page ([`ws`], [`metrics`], [`monitor`], served by
//! [`serve`]), recordings of
//! what performers sent ([`record`], written by the recorder thread of [`recording`]) and their
//! restyled frames ([`restyled`]). Their settings are [`config`]; [`start`] starts the ones a
//! config chose.

pub mod config;
pub mod http;
pub mod lines;
pub mod metrics;
pub mod monitor;
pub mod mqtt;
pub mod osc_out;
pub mod record;
pub mod recording;
pub mod restyled;
pub mod serve;
pub mod start;
pub mod ws;
