//! Transforms: synchronous per-frame stages of the pipeline, and their offline forms.
//!
//! Each online stage is built once from its config (allocating everything it needs) and then
//! turns one frame into its output with `process`, allocating nothing; `reset()` forgets the
//! past after a gap in the stream. The order in the live pipeline is
//! [`filter`] → [`resample`] → [`features`] → [`quantize`], after [`bounds`] has checked the
//! frame's values.

pub mod band_limited;
pub mod bounds;
pub mod features;
pub mod filter;
pub mod gap;
pub mod quantize;
pub mod resample;
