//! The Vicon Tracker object stream as the engine reads it: each datagram's objects mapped onto
//! the `vicon.performer`'s skeleton ([`crate::sources::vicon`]) and pushed as one frame.

use super::config::EngineConfig;
use super::error::EngineError;
use super::plan::Plans;
use crate::codec::osc::FrameRef;
use crate::sources::vicon;

/// The Vicon source: its mapper, performer and scratch frame.
pub(super) struct ViconSource {
    mapper: vicon::ViconMapper,
    pub performer: String,
    /// Whether the performer takes markers.
    markers: bool,
    /// The frame being mapped (reused).
    frame: Vec<f64>,
}

impl ViconSource {
    /// The source of `config`'s `[vicon]` section, if it has one, on its performer's plan.
    pub fn of(config: &EngineConfig, plans: &Plans) -> Result<Option<ViconSource>, EngineError> {
        let Some(v) = &config.vicon else {
            return Ok(None);
        };
        let plan = plans.of(&v.performer);
        let mapper =
            vicon::ViconMapper::new(&plan.skeleton, &v.objects, v.units_per_mm, &plan.maps)
                .map_err(|message| EngineError::Pipeline {
                    performer: v.performer.clone(),
                    message,
                })?;
        Ok(Some(ViconSource {
            mapper,
            performer: v.performer.clone(),
            markers: plan.markers,
            frame: Vec::new(),
        }))
    }

    /// One datagram's frame for the Vicon performer, or the reason it gives none.
    pub fn read(&mut self, bytes: &[u8]) -> Result<FrameRef<'_>, &'static str> {
        let packet = crate::codec::vicon::decode(bytes).map_err(|e| e.name())?;
        if self.mapper.frame(&packet, &mut self.frame) == 0 {
            return Err("vicon_no_mapped_object");
        }
        Ok(FrameRef::decoded(
            &self.performer,
            u64::from(packet.frame_number),
            &self.frame,
            None,
            self.markers,
        ))
    }
}
