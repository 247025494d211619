//! The style part: a model that names the action on one set of features and the style on
//! another.
//!
//! What makes a walk a walk on any body and any rig (the velocity features: the feet against
//! the hips, in leg lengths per second) is not what tells a tired walk from an energetic one
//! on the data we have: the thesis's Euler-angle velocities of every joint carry style, and
//! also the rig (its rotation order and its joints' frames). A model with a style part
//! ([`Recognizer::style_part`]) decides the action with its own models on its own features,
//! then the style with the part's style models of that action, on the part's features of the
//! same clip. Where the part's features refuse the clip's skeleton (Euler channels in another
//! order, joints missing), the action is still named; the style is `None` and
//! [`Classification::style_refused`] says why. The part also holds the classifiers that work
//! on its features (nearest neighbour, the forest): [`Recognizer::part_for`] finds them.
//!
//! Trained with a `[styles]` section in the training config (`train/style_part.rs`).

use std::collections::BTreeMap;

use super::{ClassModel, Classification, Method, Recognizer, decide};
use crate::clip::Clip;
use crate::skeleton::canonical::CanonicalMaps;

impl Recognizer {
    /// The style models of each action: the style part's when there is one.
    pub fn style_classes(&self) -> &BTreeMap<String, Vec<ClassModel>> {
        match &self.style_part {
            Some(part) => &part.styles,
            None => &self.styles,
        }
    }

    /// The recogniser that holds `method`'s classifier: this one, or its style part when only
    /// the part has it (nearest neighbour and the forest of a model with a style part).
    pub fn part_for(&self, method: Method) -> &Recognizer {
        match &self.style_part {
            Some(part) if !self.holds(method) && part.holds(method) => part,
            _ => self,
        }
    }

    /// Whether this recogniser itself holds `method`'s classifier.
    pub(super) fn holds(&self, method: Method) -> bool {
        match method {
            Method::Hmm | Method::HmmJoint => true,
            Method::Forest => self.forest.is_some(),
            _ => self.knn.is_some(),
        }
    }

    /// Names `c`'s style (of its action `c.action`) with this recogniser's style models, on
    /// its own features of `clip`; a skeleton its features refuse leaves the style `None`,
    /// with the reason.
    pub(super) fn name_style(&self, c: &mut Classification, clip: &Clip, maps: &CanonicalMaps) {
        c.style = None;
        c.style_confidence = None;
        c.style_familiarity = None;
        c.style_scores.clear();
        let Some(models) = self.styles.get(&c.action).filter(|m| !m.is_empty()) else {
            return;
        };
        let rows = match self.feature_rows(clip, maps) {
            Ok(rows) => rows,
            Err(e) => {
                c.style_refused = Some(format!("the style part's features: {e}"));
                return;
            }
        };
        let observations = self.encode(&rows);
        let frames = observations.len() / self.encoder.dim(self.columns.len()).max(1);
        let (style, confidence, familiarity, scores) = decide(models, &observations, frames);
        c.style = Some(style);
        c.style_confidence = Some(confidence);
        c.style_familiarity = familiarity;
        c.style_scores = scores;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recognizer::file::tests::recognizer;

    fn with_part() -> Recognizer {
        let mut part = recognizer();
        part.styles.get_mut("walk").unwrap()[0].name = "energetic".into();
        part.restyle.clear();
        let mut model = recognizer();
        model.knn = None;
        model.style_part = Some(Box::new(part));
        model
    }

    fn bytes(r: &Recognizer) -> Vec<u8> {
        let mut out = Vec::new();
        r.write_to(&mut out).unwrap();
        out
    }

    #[test]
    fn the_part_names_the_styles_and_holds_the_classifiers_the_model_lacks() {
        let model = with_part();
        assert_eq!(model.style_classes()["walk"][0].name, "energetic");
        assert!(std::ptr::eq(model.part_for(Method::Hmm), &model));
        let part = model.style_part.as_deref().unwrap();
        assert!(std::ptr::eq(model.part_for(Method::KnnAbs), part));
        assert!(model.methods().contains(&Method::KnnAbs));
        let back = Recognizer::read_from(&bytes(&model)).unwrap();
        assert_eq!(back.document(), model.document());
        assert_eq!(back.style_classes()["walk"][0].name, "energetic");
    }

    #[test]
    fn a_part_is_refused_with_styles_of_another_action_or_a_part_of_its_own() {
        let load = |edit: &dyn Fn(&mut Recognizer)| {
            let mut model = with_part();
            edit(model.style_part.as_deref_mut().unwrap());
            Recognizer::read_from(&bytes(&model)).map(|_| ())
        };
        assert!(load(&|_| {}).is_ok());
        let err = load(&|p| {
            let walk = p.styles.remove("walk").unwrap();
            p.styles.insert("swim".into(), walk);
        })
        .unwrap_err();
        assert!(err.to_string().contains("styles of swim"), "{err}");
        let err = load(&|p| p.style_part = Some(Box::new(recognizer()))).unwrap_err();
        assert!(err.to_string().contains("style part of its own"), "{err}");
    }
}
