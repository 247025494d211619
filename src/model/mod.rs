//! Models: what recognises an action or a style from feature frames.

pub mod hmm;
pub mod logmath;
