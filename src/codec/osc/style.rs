//! A style request (`/motif/style ,sssf` over OSC, or `{"command": "style", …}` over the
//! WebSocket): which performer's frames to restyle, from and to which style, and how far.

use serde::{Deserialize, Serialize};

/// A style request for one performer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StyleCommand {
    /// Whose frames.
    pub performer: String,
    /// The source style (r1).
    pub from: String,
    /// The target style (r2).
    pub to: String,
    /// How far: 0 is the input, 1 the target style.
    pub weight: f64,
}

impl StyleCommand {
    /// Reads a WebSocket request: `{"command": "style", "performer": ..., "from": ...,
    /// "to": ..., "weight": ...}`.
    pub fn from_json(text: &str) -> Result<StyleCommand, String> {
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Request {
            command: String,
            #[serde(flatten)]
            style: StyleCommand,
        }
        let r: Request = serde_json::from_str(text).map_err(|e| format!("bad request: {e}"))?;
        if r.command != "style" {
            return Err(format!(
                "unknown command {:?} (the one command is \"style\")",
                r.command
            ));
        }
        if !r.style.weight.is_finite() {
            return Err("the weight is not a number".into());
        }
        Ok(r.style)
    }
}
