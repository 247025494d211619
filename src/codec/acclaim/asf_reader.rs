//! The ASF reader: one pass over the lines, section by section.

use std::collections::HashMap;

use super::asf::{Asf, Bone, Dof, Root};
use super::error::{AcclaimError, AcclaimErrorKind as Kind, AcclaimFile, quoted};
use super::lines::{At, Line, Token, decode, lines};
use crate::skeleton::Axis;

const AT: At = At {
    file: AcclaimFile::Asf,
};

const XYZ: [Axis; 3] = [Axis::X, Axis::Y, Axis::Z];

fn axis_of(letter: char) -> Option<Axis> {
    match letter.to_ascii_lowercase() {
        'x' => Some(Axis::X),
        'y' => Some(Axis::Y),
        'z' => Some(Axis::Z),
        _ => None,
    }
}

/// An order such as `XYZ` (any case).
fn axis_order(line: &Line, token: &Token) -> Result<[Axis; 3], AcclaimError> {
    let axes: Vec<Option<Axis>> = token.text.chars().map(axis_of).collect();
    match axes[..] {
        [Some(a), Some(b), Some(c)] if a != b && b != c && a != c => Ok([a, b, c]),
        _ => Err(AT.token(
            line,
            token,
            Kind::AxisOrder {
                text: quoted(token.text),
            },
        )),
    }
}

/// `rx`, `TY`, …
fn dof_of(text: &str) -> Option<Dof> {
    let mut chars = text.chars();
    let (Some(kind), Some(letter), None) = (chars.next(), chars.next(), chars.next()) else {
        return None;
    };
    let axis = axis_of(letter)?;
    match kind.to_ascii_lowercase() {
        't' => Some(Dof::Translation(axis)),
        'r' => Some(Dof::Rotation(axis)),
        _ => None,
    }
}

fn unsupported(line: &Line, token: &Token) -> AcclaimError {
    AT.token(
        line,
        token,
        Kind::UnsupportedDof {
            dof: quoted(token.text),
        },
    )
}

fn repeated(line: &Line, token: &Token) -> AcclaimError {
    let what = "degree of freedom";
    AT.token(
        line,
        token,
        Kind::Repeated {
            what,
            token: token.text.into(),
        },
    )
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Section {
    Skip,
    Units,
    Root,
    Bones,
    Hierarchy,
}

/// A bone being read, before its required fields are known to be there.
#[derive(Default)]
struct Draft {
    line: usize,
    name: Option<String>,
    direction: Option<[f64; 3]>,
    length: Option<f64>,
    axis: Option<([f64; 3], [Axis; 3])>,
    dofs: Vec<Axis>,
}

impl Draft {
    fn finish(self, index: usize) -> Result<Bone, AcclaimError> {
        let label = self
            .name
            .clone()
            .map_or_else(|| format!("number {}", index + 1), |n| quoted(&n));
        let missing = |field| {
            AT.line(
                self.line,
                Kind::MissingField {
                    bone: label.clone(),
                    field,
                },
            )
        };
        let direction = self.direction.ok_or_else(|| missing("direction"))?;
        let length = self.length.ok_or_else(|| missing("length"))?;
        let name = self.name.ok_or_else(|| missing("name"))?;
        let norm = direction.iter().map(|v| v * v).sum::<f64>().sqrt();
        let direction = if norm > 0.0 {
            direction.map(|v| v / norm)
        } else {
            direction
        };
        let (axis, axis_order) = self.axis.unwrap_or(([0.0; 3], XYZ));
        Ok(Bone {
            name,
            direction,
            length,
            axis,
            axis_order,
            dofs: self.dofs,
            children: Vec::new(),
        })
    }

    fn read(&mut self, key: &str, line: &Line) -> Result<(), AcclaimError> {
        match key {
            "name" => self.name = Some(AT.nth(line, 1, "a bone name")?.text.to_string()),
            "direction" => self.direction = Some(AT.vector(line, 1)?),
            "length" => self.length = Some(AT.number(line, &AT.nth(line, 1, "a length")?)?),
            "axis" => {
                let order = match line.tokens.get(4) {
                    Some(token) => axis_order(line, token)?,
                    None => XYZ,
                };
                self.axis = Some((AT.vector(line, 1)?, order));
            }
            "dof" => {
                for token in &line.tokens[1..] {
                    let Some(Dof::Rotation(axis)) = dof_of(token.text) else {
                        return Err(unsupported(line, token));
                    };
                    if self.dofs.contains(&axis) {
                        return Err(repeated(line, token));
                    }
                    self.dofs.push(axis);
                }
            }
            // `id`, `limits` and their continuation lines, `bodymass`, `cofmass`, and vendor
            // keys carry nothing the motion needs.
            _ => {}
        }
        Ok(())
    }
}

/// The reader's state between lines.
struct Reader {
    asf: Asf,
    section: Section,
    seen_root: bool,
    seen_hierarchy: bool,
    draft: Option<Draft>,
    /// Lower-case bone name → index.
    names: HashMap<String, usize>,
    /// Whether each bone has been given a parent.
    has_parent: Vec<bool>,
    /// `orientation` as written (converted once the angle unit is surely known).
    orientation: [f64; 3],
}

impl Reader {
    fn keyword(&mut self, keyword: &str, line: &Line) {
        self.section = match keyword.to_ascii_lowercase().as_str() {
            "name" => {
                let words: Vec<&str> = line.tokens[1..].iter().map(|t| t.text).collect();
                self.asf.name = words.join(" ");
                Section::Skip
            }
            "units" => Section::Units,
            "root" => {
                self.seen_root = true;
                Section::Root
            }
            "bonedata" => Section::Bones,
            "hierarchy" => {
                self.seen_hierarchy = true;
                // A second `:hierarchy` adds to the first; it cannot give a bone a second
                // parent (which could close a loop).
                self.has_parent.resize(self.asf.bones.len(), false);
                Section::Hierarchy
            }
            // `:version`, `:documentation` (its lines skipped up to the next keyword) and
            // vendor sections.
            _ => Section::Skip,
        };
    }

    fn units(&mut self, key: &str, line: &Line) -> Result<(), AcclaimError> {
        match key {
            "length" => {
                let token = AT.nth(line, 1, "a length unit")?;
                let value = token
                    .text
                    .parse::<f64>()
                    .ok()
                    .filter(|v| *v > 0.0 && v.is_finite());
                self.asf.length_unit = value.ok_or_else(|| {
                    AT.token(
                        line,
                        &token,
                        Kind::LengthUnit {
                            text: quoted(token.text),
                        },
                    )
                })?;
            }
            "angle" => {
                let token = AT.nth(line, 1, "deg or rad")?;
                self.asf.radians = match token.text.to_ascii_lowercase().as_str() {
                    "deg" | "degree" | "degrees" => false,
                    "rad" | "radian" | "radians" => true,
                    _ => {
                        return Err(AT.token(
                            line,
                            &token,
                            Kind::AngleUnit {
                                text: quoted(token.text),
                            },
                        ));
                    }
                };
            }
            _ => {}
        }
        Ok(())
    }

    fn root(&mut self, key: &str, line: &Line) -> Result<(), AcclaimError> {
        let root = &mut self.asf.root;
        match key {
            "order" => {
                for token in &line.tokens[1..] {
                    let dof = dof_of(token.text).ok_or_else(|| unsupported(line, token))?;
                    if root.order.contains(&dof) {
                        return Err(repeated(line, token));
                    }
                    root.order.push(dof);
                }
            }
            "axis" => root.axis_order = axis_order(line, &AT.nth(line, 1, "an axis order")?)?,
            "position" => root.position = AT.vector(line, 1)?,
            "orientation" => self.orientation = AT.vector(line, 1)?,
            _ => {}
        }
        Ok(())
    }

    fn bones(&mut self, key: &str, line: &Line) -> Result<(), AcclaimError> {
        match (key, self.draft.as_mut()) {
            ("begin", None) => {
                self.draft = Some(Draft {
                    line: line.number,
                    ..Draft::default()
                })
            }
            ("end", Some(_)) => {
                let Some(draft) = self.draft.take() else {
                    return Ok(());
                };
                let bone = draft.finish(self.asf.bones.len())?;
                let lower = bone.name.to_ascii_lowercase();
                if lower == "root" || self.names.insert(lower, self.asf.bones.len()).is_some() {
                    return Err(AT.line(
                        line.number,
                        Kind::DuplicateBone {
                            name: quoted(&bone.name),
                        },
                    ));
                }
                self.asf.bones.push(bone);
            }
            (key, Some(draft)) => draft.read(key, line)?,
            (_, None) => {
                let first = &line.tokens[0];
                return Err(AT.token(
                    line,
                    first,
                    Kind::Expected {
                        expected: "begin",
                        found: quoted(first.text),
                    },
                ));
            }
        }
        Ok(())
    }

    /// A bone by name, `None` for the root.
    fn find(&self, line: &Line, token: &Token) -> Result<Option<usize>, AcclaimError> {
        if token.text.eq_ignore_ascii_case("root") {
            return Ok(None);
        }
        match self.names.get(&token.text.to_ascii_lowercase()) {
            Some(&bone) => Ok(Some(bone)),
            None => Err(AT.token(
                line,
                token,
                Kind::UnknownBone {
                    name: quoted(token.text),
                },
            )),
        }
    }

    fn hierarchy(&mut self, key: &str, line: &Line) -> Result<(), AcclaimError> {
        if matches!(key, "begin" | "end") {
            return Ok(());
        }
        let parent = self.find(line, &line.tokens[0])?;
        for token in &line.tokens[1..] {
            let second = |_| {
                AT.token(
                    line,
                    token,
                    Kind::SecondParent {
                        name: quoted(token.text),
                    },
                )
            };
            let child = self.find(line, token)?.ok_or_else(|| second(()))?;
            if std::mem::replace(&mut self.has_parent[child], true) || parent == Some(child) {
                return Err(second(()));
            }
            match parent {
                None => self.asf.root_children.push(child),
                Some(p) => self.asf.bones[p].children.push(child),
            }
        }
        Ok(())
    }

    fn finish(mut self) -> Result<Asf, AcclaimError> {
        let missing = |section| Err(AT.line(0, Kind::MissingSection { section }));
        if !self.seen_root {
            return missing(":root");
        }
        if self.draft.is_some() {
            let found = "end of file".into();
            return Err(AT.line(
                0,
                Kind::Expected {
                    expected: "end",
                    found,
                },
            ));
        }
        if !self.seen_hierarchy && !self.asf.bones.is_empty() {
            return missing(":hierarchy");
        }
        let radians = self.asf.radians;
        let degrees = |v: [f64; 3]| if radians { v.map(f64::to_degrees) } else { v };
        self.asf.root.orientation = degrees(self.orientation);
        for bone in &mut self.asf.bones {
            bone.axis = degrees(bone.axis);
        }
        Ok(self.asf)
    }
}

/// Parses ASF bytes.
pub fn parse_asf(bytes: &[u8]) -> Result<Asf, AcclaimError> {
    let text = decode(bytes, AcclaimFile::Asf)?;
    let mut reader = Reader {
        asf: Asf {
            name: String::new(),
            length_unit: 1.0,
            radians: false,
            root: Root {
                order: Vec::new(),
                axis_order: XYZ,
                position: [0.0; 3],
                orientation: [0.0; 3],
            },
            bones: Vec::new(),
            root_children: Vec::new(),
        },
        section: Section::Skip,
        seen_root: false,
        seen_hierarchy: false,
        draft: None,
        names: HashMap::new(),
        has_parent: Vec::new(),
        orientation: [0.0; 3],
    };
    for line in lines(&text) {
        let first = line.tokens[0];
        if let Some(keyword) = first.text.strip_prefix(':') {
            reader.keyword(keyword, &line);
            continue;
        }
        let key = first.text.to_ascii_lowercase();
        match reader.section {
            Section::Skip => {}
            Section::Units => reader.units(&key, &line)?,
            Section::Root => reader.root(&key, &line)?,
            Section::Bones => reader.bones(&key, &line)?,
            Section::Hierarchy => reader.hierarchy(&key, &line)?,
        }
    }
    reader.finish()
}
