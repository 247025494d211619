//! Left and right from names: two joints are a left/right pair when one name becomes the other
//! by turning one `left` into `right`, or one `l` into `r` (ignoring case): `LeftUpLeg` /
//! `RightUpLeg`, `thigh_l` / `thigh_r`, `CC_Base_L_Thigh` / `CC_Base_R_Thigh`, `lfemur` /
//! `rfemur`, `UpperLeg_L` / `UpperLeg_R`. This holds for every naming convention we know, so no
//! list of conventions is needed for it.

/// `Some(true)` when `a` is the left one of the pair (`a`, `b`), `Some(false)` when it is the
/// right one, `None` when the names do not say.
pub fn left_of_pair(a: &str, b: &str) -> Option<bool> {
    let (a, b) = (a.to_ascii_lowercase(), b.to_ascii_lowercase());
    if turns_into(&a, &b) {
        Some(true)
    } else if turns_into(&b, &a) {
        Some(false)
    } else {
        None
    }
}

/// Whether replacing one `left` (or one `l`) in `left` by `right` (or `r`) gives `right`.
fn turns_into(left: &str, right: &str) -> bool {
    for (from, to) in [("left", "right"), ("l", "r"), ("lf", "rt")] {
        if left.len() + to.len() != right.len() + from.len() {
            continue;
        }
        let found = left.match_indices(from).any(|(at, _)| {
            right.starts_with(&left[..at])
                && right[at..].starts_with(to)
                && right[at + to.len()..] == left[at + from.len()..]
        });
        if found {
            return true;
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_convention_pairs_by_one_left_or_l() {
        for (left, right) in [
            ("LeftUpLeg", "RightUpLeg"),
            ("mixamorig:LeftArm", "mixamorig:RightArm"),
            ("thigh_l", "thigh_r"),
            ("CC_Base_L_Thigh", "CC_Base_R_Thigh"),
            ("lfemur", "rfemur"),
            ("UpperLeg_L", "UpperLeg_R"),
            ("LHipJoint", "RHipJoint"),
            ("lowerleg_l", "lowerleg_r"),
            ("Bip01 L Thigh", "Bip01 R Thigh"),
            ("aw_lfhip", "aw_rthip"),
        ] {
            assert_eq!(left_of_pair(left, right), Some(true), "{left}");
            assert_eq!(left_of_pair(right, left), Some(false), "{right}");
        }
        assert_eq!(left_of_pair("Spine", "Spine1"), None);
        assert_eq!(left_of_pair("a", "a"), None);
        assert_eq!(left_of_pair("Joint1", "Joint2"), None);
    }
}
