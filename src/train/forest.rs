//! The neural forest (`[forest]` in a training config; METHOD.md §3): one network per action
//! and per (action, style), from the training clips' standardised rows.

use super::error::{TrainError, checked};
use crate::model::forest::{self, ClassData, Forest, ForestConfig};

/// The forest from the training clips' standardised rows (`dim` wide): one network per action
/// and per (action, style) that has clips.
pub fn fit(
    config: &ForestConfig,
    clips: &[(String, String, Vec<f64>)],
    dim: usize,
    standardisation: (Vec<f64>, Vec<f64>),
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Forest, TrainError> {
    checked("forest", config.problems())?;
    let mut classes: Vec<ClassData> = Vec::new();
    let actions: Vec<&String> = {
        let mut a: Vec<&String> = clips.iter().map(|c| &c.0).collect();
        a.sort();
        a.dedup();
        a
    };
    for action in actions {
        let of_action: Vec<&(String, String, Vec<f64>)> =
            clips.iter().filter(|c| &c.0 == action).collect();
        classes.push(ClassData {
            action: None,
            name: action.clone(),
            sequences: of_action.iter().map(|c| c.2.as_slice()).collect(),
        });
        let mut styles: Vec<&String> = of_action.iter().map(|c| &c.1).collect();
        styles.sort();
        styles.dedup();
        for style in styles {
            classes.push(ClassData {
                action: Some(action.clone()),
                name: style.clone(),
                sequences: of_action
                    .iter()
                    .filter(|c| &c.1 == style)
                    .map(|c| c.2.as_slice())
                    .collect(),
            });
        }
    }
    Ok(forest::train(
        &classes,
        dim,
        config,
        standardisation,
        progress,
    ))
}
