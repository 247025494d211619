//! Re-stylisation (METHOD.md §3–4, thesis ch. 5–6): temporal alignment and the additive style
//! model.

pub mod additive;
pub mod align;
pub mod cycle;
