//! What an ASF file says: units, root, bones and hierarchy (read by [`super::asf_reader`]).

use crate::skeleton::Axis;

/// A degree of freedom of the root: a translation or a rotation about a world axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dof {
    /// `tx`, `ty`, `tz`.
    Translation(Axis),
    /// `rx`, `ry`, `rz`.
    Rotation(Axis),
}

/// The `:root` section.
#[derive(Debug, Clone, PartialEq)]
pub struct Root {
    /// `order`: the root's degrees of freedom in AMC order (rotations are applied in this
    /// order, about fixed axes).
    pub order: Vec<Dof>,
    /// `axis`: the order in which `orientation` is applied.
    pub axis_order: [Axis; 3],
    /// `position`, in the file's length unit.
    pub position: [f64; 3],
    /// `orientation`, in degrees.
    pub orientation: [f64; 3],
}

/// One bone of `:bonedata`.
#[derive(Debug, Clone, PartialEq)]
pub struct Bone {
    /// `name`.
    pub name: String,
    /// `direction`, scaled to unit length (a zero vector stays zero).
    pub direction: [f64; 3],
    /// `length`, in the file's length unit.
    pub length: f64,
    /// `axis` angles, in degrees: the bone's local frame in the rest pose.
    pub axis: [f64; 3],
    /// The order in which `axis` is applied (`XYZ`: x first).
    pub axis_order: [Axis; 3],
    /// `dof`: the rotation axes in AMC order, applied in this order.
    pub dofs: Vec<Axis>,
    /// The bones attached to this one's end, in `:hierarchy` order.
    pub children: Vec<usize>,
}

/// A parsed ASF file. Angles are in degrees whatever the file's unit.
#[derive(Debug, Clone, PartialEq)]
pub struct Asf {
    /// `:name`, or empty.
    pub name: String,
    /// `:units length`: the file's lengths are this many times the local unit (CMU and HDM05
    /// write 0.45: a unit is 1/0.45 inch).
    pub length_unit: f64,
    /// Whether `:units angle` is `rad` (AMC values follow it unless the AMC says otherwise).
    pub radians: bool,
    /// The root.
    pub root: Root,
    /// The bones in `:bonedata` order.
    pub bones: Vec<Bone>,
    /// The bones attached to the root, in `:hierarchy` order.
    pub root_children: Vec<usize>,
}

impl Asf {
    /// The bone with this name (names compare without regard to ASCII case, as in Vicon's
    /// tools).
    pub fn bone(&self, name: &str) -> Option<usize> {
        self.bones
            .iter()
            .position(|b| b.name.eq_ignore_ascii_case(name))
    }
}
