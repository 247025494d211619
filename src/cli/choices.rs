//! The command line's names for the library's choices (`--method`, `--space`): clap stays in
//! the command line, and each maps onto the library's enum.

use clap::ValueEnum;

/// Which classifier decides (`motif::recognizer::Method`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// The HMM hierarchy (per-frame log-likelihood).
    Hmm,
    /// The HMMs, each action scoring the best of its own model and its style models.
    HmmJoint,
    /// Nearest neighbour, absolute difference (thesis eq. 4.1).
    KnnAbs,
    /// Nearest neighbour, pseudo-Euclidean per joint (thesis eq. 4.2).
    KnnEuclid,
    /// Nearest neighbour by DTW in a Sakoe-Chiba band.
    Dtw,
    /// The neural forest (least next-frame error).
    Forest,
}

impl From<MethodArg> for motif::recognizer::Method {
    fn from(m: MethodArg) -> Self {
        use motif::recognizer::Method;
        match m {
            MethodArg::Hmm => Method::Hmm,
            MethodArg::HmmJoint => Method::HmmJoint,
            MethodArg::KnnAbs => Method::KnnAbs,
            MethodArg::KnnEuclid => Method::KnnEuclid,
            MethodArg::Dtw => Method::Dtw,
            MethodArg::Forest => Method::Forest,
        }
    }
}

/// How Γ is represented and applied (`motif::restyle::additive::Space`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub enum SpaceArg {
    /// Euler angle differences (the thesis).
    #[default]
    Euler,
    /// Per-joint rotation offsets.
    Rotation,
}

impl From<SpaceArg> for motif::restyle::additive::Space {
    fn from(s: SpaceArg) -> Self {
        use motif::restyle::additive::Space;
        match s {
            SpaceArg::Euler => Space::Euler,
            SpaceArg::Rotation => Space::Rotation,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every library choice has a command-line name, and the names are the library's serde
    /// names (what model files and reports write).
    #[test]
    fn every_choice_maps_to_the_library_enum_of_the_same_name() {
        for m in MethodArg::value_variants() {
            let name = m.to_possible_value().unwrap().get_name().to_string();
            let lib: motif::recognizer::Method = (*m).into();
            assert_eq!(serde_json::to_value(lib).unwrap(), name);
        }
        for s in SpaceArg::value_variants() {
            let name = s.to_possible_value().unwrap().get_name().to_string();
            let lib: motif::restyle::additive::Space = (*s).into();
            assert_eq!(serde_json::to_value(lib).unwrap(), name);
        }
        assert_eq!(
            motif::recognizer::Method::ALL.len(),
            MethodArg::value_variants().len()
        );
    }
}
