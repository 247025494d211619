//! The AMC reader: frames of degrees of freedom, laid out bone by bone.

use super::asf::{Asf, Dof};
use super::error::{AcclaimError, AcclaimErrorKind as Kind, AcclaimFile, quoted};
use super::lines::{At, decode, lines};

/// Where each bone's values sit in a row of [`Amc::values`]: the root's first, then each bone's
/// in `:bonedata` order.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// The first value of each bone (the root's are at 0).
    pub starts: Vec<usize>,
    /// Values per row.
    pub width: usize,
}

impl Layout {
    /// The layout of `asf`'s degrees of freedom.
    pub fn of(asf: &Asf) -> Layout {
        let mut width = asf.root.order.len();
        let starts = asf
            .bones
            .iter()
            .map(|bone| {
                let start = width;
                width += bone.dofs.len();
                start
            })
            .collect();
        Layout { starts, width }
    }
}

/// A parsed AMC file: one row per frame, angles in degrees.
#[derive(Debug, Clone, PartialEq)]
pub struct Amc {
    /// The number of the first frame as written (CMU and HDM05 start at 1).
    pub first_frame: u64,
    /// Rows of [`Layout::width`] values.
    pub values: Vec<f64>,
    /// The layout of each row.
    pub layout: Layout,
}

impl Amc {
    /// Number of frames.
    pub fn len(&self) -> usize {
        self.values
            .len()
            .checked_div(self.layout.width)
            .unwrap_or(0)
    }

    /// Whether there are no frames.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }
}

const AT: At = At {
    file: AcclaimFile::Amc,
};

/// A frame being read.
struct Open {
    number: u64,
    line: usize,
    /// Which slots (0 = root, 1 + bone) have their values.
    filled: Vec<bool>,
}

/// Parses AMC bytes against the skeleton they were captured on. Every bone with degrees of
/// freedom must appear once in every frame (`:FULLY-SPECIFIED`); bones without any may be
/// left out. Frame numbers must count up by one.
pub fn parse_amc(bytes: &[u8], asf: &Asf) -> Result<Amc, AcclaimError> {
    let text = decode(bytes, AcclaimFile::Amc)?;
    let layout = Layout::of(asf);
    let mut radians = asf.radians;
    let mut values: Vec<f64> = Vec::new();
    let mut open: Option<Open> = None;
    let mut first_frame = None;
    // Slot 0 is the root, slot 1 + i bone i; the value count and whether each value is an angle.
    let dof_count = |slot: usize| match slot {
        0 => asf.root.order.len(),
        bone => asf.bones[bone - 1].dofs.len(),
    };
    let slot_name = |slot: usize| match slot {
        0 => "root".to_string(),
        bone => asf.bones[bone - 1].name.clone(),
    };
    let close = |open: &Open| -> Result<(), AcclaimError> {
        match (0..open.filled.len()).find(|&s| !open.filled[s] && dof_count(s) > 0) {
            Some(slot) => Err(AT.line(
                open.line,
                Kind::MissingBone {
                    frame: open.number,
                    bone: quoted(&slot_name(slot)),
                },
            )),
            None => Ok(()),
        }
    };
    for line in lines(&text) {
        let first = line.tokens[0];
        if let Some(keyword) = first.text.strip_prefix(':') {
            match keyword.to_ascii_uppercase().as_str() {
                "DEGREES" => radians = false,
                "RADIANS" => radians = true,
                _ => {}
            }
            continue;
        }
        if line.tokens.len() == 1
            && let Ok(number) = first.text.parse::<u64>()
        {
            if let Some(previous) = open.take() {
                close(&previous)?;
                if Some(number) != previous.number.checked_add(1) {
                    return Err(AT.token(
                        &line,
                        &first,
                        Kind::FrameNumber {
                            previous: previous.number,
                            found: number,
                        },
                    ));
                }
            }
            first_frame.get_or_insert(number);
            open = Some(Open {
                number,
                line: line.number,
                filled: vec![false; asf.bones.len() + 1],
            });
            values.resize(values.len() + layout.width, 0.0);
            continue;
        }
        let Some(frame) = open.as_mut() else {
            return Err(AT.token(&line, &first, Kind::ValuesBeforeFrame));
        };
        let slot = if first.text.eq_ignore_ascii_case("root") {
            0
        } else {
            1 + asf.bone(first.text).ok_or_else(|| {
                AT.token(
                    &line,
                    &first,
                    Kind::UnknownBone {
                        name: quoted(first.text),
                    },
                )
            })?
        };
        let given = &line.tokens[1..];
        if given.len() != dof_count(slot) {
            return Err(AT.token(
                &line,
                &first,
                Kind::ValueCount {
                    bone: quoted(&slot_name(slot)),
                    expected: dof_count(slot),
                    found: given.len(),
                },
            ));
        }
        if std::mem::replace(&mut frame.filled[slot], true) {
            return Err(AT.token(
                &line,
                &first,
                Kind::BoneTwice {
                    bone: quoted(&slot_name(slot)),
                    frame: frame.number,
                },
            ));
        }
        let row = values.len() - layout.width;
        let start = row
            + if slot == 0 {
                0
            } else {
                layout.starts[slot - 1]
            };
        for (i, token) in given.iter().enumerate() {
            let value = AT.number(&line, token)?;
            let angle = slot > 0 || matches!(asf.root.order[i], Dof::Rotation(_));
            values[start + i] = if angle && radians {
                value.to_degrees()
            } else {
                value
            };
        }
    }
    if let Some(last) = &open {
        close(last)?;
    }
    Ok(Amc {
        first_frame: first_frame.unwrap_or(1),
        values,
        layout,
    })
}
