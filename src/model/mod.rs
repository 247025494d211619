//! Models: what recognises an action or a style from feature frames.

pub mod forest;
pub mod hmm;
pub mod knn;
pub mod logmath;
