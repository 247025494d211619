//! The neural forest's stored form in a model file (see [`crate::model::forest`]).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::model::forest::{Forest, Net, NetParams};

/// The forest's stored form: per action and per (action, style) a network, and the
/// standardisation of its inputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForestParams {
    /// Feature column means.
    pub mean: Vec<f64>,
    /// Feature column standard deviations.
    pub std: Vec<f64>,
    /// Action networks by class name.
    pub actions: BTreeMap<String, NetParams>,
    /// Style networks: action → style → network.
    pub styles: BTreeMap<String, BTreeMap<String, NetParams>>,
}

impl ForestParams {
    pub(crate) fn from_forest(f: &Forest) -> ForestParams {
        ForestParams {
            mean: f.mean.clone(),
            std: f.std.clone(),
            actions: f
                .actions
                .iter()
                .map(|n| (n.name.clone(), NetParams::from_net(n)))
                .collect(),
            styles: f
                .styles
                .iter()
                .map(|(a, nets)| {
                    (
                        a.clone(),
                        nets.iter()
                            .map(|n| (n.name.clone(), NetParams::from_net(n)))
                            .collect(),
                    )
                })
                .collect(),
        }
    }

    pub(crate) fn to_forest(&self, columns: usize) -> Result<Forest, String> {
        self.to_forest_of(columns, true)
    }

    /// The networks, checked to take `columns` inputs (and, if `actions`, to have action
    /// networks).
    pub(crate) fn to_forest_of(
        &self,
        columns: usize,
        need_actions: bool,
    ) -> Result<Forest, String> {
        if self.mean.len() != columns
            || self.std.len() != columns
            || self.std.iter().any(|s| !(*s > 0.0 && s.is_finite()))
            || self.mean.iter().any(|m| !m.is_finite())
        {
            return Err("forest: the standardisation does not fit the features".into());
        }
        let check = |n: Net| {
            if n.mlp.inputs() == columns && n.mlp.outputs() == columns {
                Ok(n)
            } else {
                Err(format!(
                    "forest: network {} does not take {columns} features",
                    n.name
                ))
            }
        };
        let actions = self
            .actions
            .iter()
            .map(|(name, p)| p.to_net(name).and_then(check))
            .collect::<Result<Vec<_>, _>>()?;
        let mut styles = BTreeMap::new();
        for (a, nets) in &self.styles {
            let list = nets
                .iter()
                .map(|(name, p)| p.to_net(name).and_then(check))
                .collect::<Result<Vec<_>, _>>()?;
            styles.insert(a.clone(), list);
        }
        if actions.is_empty() && need_actions {
            return Err("forest: no action networks".into());
        }
        Ok(Forest {
            actions,
            styles,
            mean: self.mean.clone(),
            std: self.std.clone(),
        })
    }
}
