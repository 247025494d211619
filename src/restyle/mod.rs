//! Re-stylisation (METHOD.md §3–4, thesis ch. 5–6): temporal alignment, the additive style
//! model (offline and live) and the ANN transfer.

pub mod additive;
pub mod align;
pub mod cycle;
pub mod dtw;
pub mod forest;
mod joints;
pub mod live;
