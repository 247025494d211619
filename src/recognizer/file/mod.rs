//! The model file (`.motif`): a [`Recognizer`] on disk, versioned and checksummed.
//!
//! Layout: 8 bytes `MOTIFMDL`, the format version (u32, little-endian), the body's length
//! (u64 LE) and CRC-32 (u32 LE), then the body: gzipped JSON of [`ModelDocument`] (the schema
//! of `motif model export --json`, see [`super::params`]; since version 4 it holds
//! `training_scores`: `{"actions": {"walk": [..]}, "styles": {"walk": {"tired": [..]}}}`, each
//! class's training clips' per-frame log-likelihoods under its model, ascending). A wrong
//! magic, another version, a short file or a checksum mismatch each give their own
//! [`ModelFileError`]; nothing is trusted before the checksum passes.

mod document;
mod format;

use std::io::{Read, Write};

pub use self::document::ModelDocument;
pub use self::format::{FORMAT_VERSION, MAX_BODY, ModelFileError, OLDEST_VERSION};
use self::format::{HEADER, MAGIC};
pub use crate::model::forest::params::ForestParams;
use crate::recognizer::Recognizer;
pub use crate::recognizer::familiarity::TrainingScores;

impl Recognizer {
    /// Writes the model file.
    pub fn write_to(&self, mut out: impl Write) -> Result<(), ModelFileError> {
        let json = serde_json::to_vec(&self.document())
            .map_err(|e| ModelFileError::Invalid(e.to_string()))?;
        let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
        gz.write_all(&json)?;
        let body = gz.finish()?;
        out.write_all(MAGIC)?;
        out.write_all(&FORMAT_VERSION.to_le_bytes())?;
        out.write_all(&(body.len() as u64).to_le_bytes())?;
        out.write_all(&crc32fast::hash(&body).to_le_bytes())?;
        out.write_all(&body)?;
        Ok(())
    }

    /// Reads a model file's bytes.
    pub fn read_from(bytes: &[u8]) -> Result<Recognizer, ModelFileError> {
        Recognizer::from_document(read_document(bytes)?)
    }

    /// Reads a model file (see [`load_document`]).
    pub fn load(path: &std::path::Path) -> Result<Recognizer, ModelFileError> {
        Recognizer::from_document(load_document(path)?)
    }
}

/// A model file's document, checked: the header is read first, and then no more of the file
/// than the header says the body is (so a huge file that is not a model costs 24 bytes).
pub fn load_document(path: &std::path::Path) -> Result<ModelDocument, ModelFileError> {
    let mut file = std::fs::File::open(path)?;
    let mut head = Vec::with_capacity(HEADER);
    (&mut file).take(HEADER as u64).read_to_end(&mut head)?;
    let header = Header::read(&head)?;
    if header.length > MAX_BODY {
        return Err(ModelFileError::Invalid(format!(
            "the header gives a body of {} bytes, past the limit of {MAX_BODY}",
            header.length
        )));
    }
    let size = file.metadata()?.len().saturating_sub(HEADER as u64);
    let mut body = Vec::with_capacity(header.length.min(size) as usize);
    file.take(header.length).read_to_end(&mut body)?;
    header.body(&body, MAX_BODY)
}

/// A model file's header, checked.
struct Header {
    /// The body's length, in bytes.
    length: u64,
    /// The body's CRC-32.
    checksum: u32,
}

impl Header {
    /// The header at the start of `bytes`: the magic, a version this build reads, the body's
    /// length and checksum.
    fn read(bytes: &[u8]) -> Result<Header, ModelFileError> {
        if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
            return Err(ModelFileError::NotAModel);
        }
        if bytes.len() < HEADER {
            return Err(ModelFileError::Truncated {
                expected: HEADER as u64,
                found: bytes.len() as u64,
            });
        }
        let word = |at: usize| {
            u32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]])
        };
        let version = word(8);
        if !(OLDEST_VERSION..=FORMAT_VERSION).contains(&version) {
            return Err(ModelFileError::Version {
                found: version,
                supported: FORMAT_VERSION,
            });
        }
        let mut length = [0u8; 8];
        length.copy_from_slice(&bytes[12..20]);
        Ok(Header {
            length: u64::from_le_bytes(length),
            checksum: word(20),
        })
    }

    /// The document in `body` (what follows the header): all of it there, its checksum
    /// right, and expanding to at most `limit` bytes.
    fn body(&self, body: &[u8], limit: u64) -> Result<ModelDocument, ModelFileError> {
        if (body.len() as u64) < self.length {
            return Err(ModelFileError::Truncated {
                expected: self.length,
                found: body.len() as u64,
            });
        }
        let body = &body[..self.length as usize];
        let found = crc32fast::hash(body);
        if found != self.checksum {
            return Err(ModelFileError::Checksum {
                expected: self.checksum,
                found,
            });
        }
        // A small body must not expand without bound (a gzip bomb from an untrusted file).
        let mut json = Vec::new();
        flate2::read::GzDecoder::new(body)
            .take(limit + 1)
            .read_to_end(&mut json)
            .map_err(|e| ModelFileError::Invalid(e.to_string()))?;
        if json.len() as u64 > limit {
            return Err(ModelFileError::Invalid(format!(
                "the body expands past {limit} bytes"
            )));
        }
        serde_json::from_slice(&json).map_err(|e| ModelFileError::Invalid(e.to_string()))
    }
}

/// The JSON body of a model file, checked (for `motif model export`).
pub fn read_document(bytes: &[u8]) -> Result<ModelDocument, ModelFileError> {
    read_document_within(bytes, MAX_BODY)
}

/// [`read_document`] with a body that may expand to at most `limit` bytes.
pub fn read_document_within(bytes: &[u8], limit: u64) -> Result<ModelDocument, ModelFileError> {
    Header::read(bytes)?.body(&bytes[HEADER..], limit)
}

#[cfg(test)]
pub(crate) mod tests {
    use std::collections::BTreeMap;

    use super::*;
    use crate::model::forest::mlp::{Activation, Mlp};
    use crate::model::forest::{Forest, Net};
    use crate::model::hmm::{Emission, Hmm};
    use crate::model::knn::Knn;
    use crate::recognizer::params::Encoder;
    use crate::recognizer::{ClassModel, ModelInfo, PreprocessConfig};

    pub(crate) fn recognizer() -> Recognizer {
        let hmm = |m: f64| {
            Hmm::new(
                &[0.5, 0.5],
                &[0.9, 0.1, 0.2, 0.8],
                Emission::gaussian(2, vec![m, 0.0, -m, 1.0], vec![1.0, 2.0, 0.5, 1.0]),
            )
            .unwrap()
        };
        Recognizer {
            info: ModelInfo {
                name: "t".into(),
                ..Default::default()
            },
            preprocess: PreprocessConfig {
                fps: 30.0,
                filter: Default::default(),
                zero_phase: true,
                features: Default::default(),
            },
            columns: vec!["a".into(), "b".into()],
            encoder: Encoder::Standardize {
                mean: vec![0.0, 1.0],
                std: vec![1.0, 2.0],
            },
            actions: vec![
                ClassModel {
                    familiar: vec![-3.0, -2.0, -1.0],
                    ..ClassModel::new("walk", hmm(1.0))
                },
                ClassModel::new("run", hmm(3.0)),
            ],
            styles: [(
                "walk".to_string(),
                vec![ClassModel {
                    familiar: vec![-2.5, -1.5],
                    ..ClassModel::new("tired", hmm(0.3))
                }],
            )]
            .into_iter()
            .collect(),
            background: Some(ClassModel::new("background", hmm(0.0))),
            knn: Some(Knn {
                columns: vec![0, 1],
                scale: vec![1.0, 0.5],
                joints: vec![vec![0, 1]],
                band: 0.2,
                thresholds: vec![(crate::model::knn::Metric::Abs, 1.5)],
                references: vec![crate::model::knn::Reference {
                    action: "walk".into(),
                    style: "tired".into(),
                    file: "w.bvh".into(),
                    rows: vec![0.5, 0.25, 1.0, -0.5],
                }],
            }),
            forest: Some(Forest {
                actions: ["walk", "run"]
                    .iter()
                    .enumerate()
                    .map(|(i, name)| Net {
                        name: name.to_string(),
                        mlp: Mlp::new(
                            &[2, 3, 2],
                            &[Activation::Tanh, Activation::Linear],
                            i as u64,
                        ),
                        epochs: 4,
                        validation_error: 0.5,
                    })
                    .collect(),
                styles: BTreeMap::new(),
                mean: vec![0.0, 1.0],
                std: vec![1.0, 2.0],
            }),
            restyle: Vec::new(),
            restyle_forest: None,
            style_part: None,
            penalty_scale: 1.0,
        }
    }

    fn bytes(r: &Recognizer) -> Vec<u8> {
        let mut out = Vec::new();
        r.write_to(&mut out).unwrap();
        out
    }

    /// A file with a valid header around any JSON body.
    fn framed(json: &[u8]) -> Vec<u8> {
        framed_as(FORMAT_VERSION, json)
    }

    fn framed_as(version: u32, json: &[u8]) -> Vec<u8> {
        let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        gz.write_all(json).unwrap();
        let body = gz.finish().unwrap();
        let mut out = MAGIC.to_vec();
        out.extend(version.to_le_bytes());
        out.extend((body.len() as u64).to_le_bytes());
        out.extend(crc32fast::hash(&body).to_le_bytes());
        out.extend(body);
        out
    }

    #[test]
    fn the_penalty_scale_is_kept_and_checked() {
        let mut r = recognizer();
        r.penalty_scale = 0.25;
        let back = Recognizer::read_from(&bytes(&r)).unwrap();
        assert_eq!(back.penalty_scale, 0.25);
        let json = serde_json::to_value(recognizer().document()).unwrap();
        assert!(json.get("penalty_scale").is_none(), "1 is not written");
        for bad in [0.0, -1.0] {
            let mut doc = serde_json::to_value(r.document()).unwrap();
            doc["penalty_scale"] = bad.into();
            let body = serde_json::to_vec(&doc).unwrap();
            let err = Recognizer::read_from(&framed_as(FORMAT_VERSION, &body)).unwrap_err();
            assert!(err.to_string().contains("penalty_scale"), "{err}");
        }
    }

    #[test]
    fn round_trips_exactly() {
        let r = recognizer();
        let back = Recognizer::read_from(&bytes(&r)).unwrap();
        assert_eq!(back.document(), r.document());
        let obs = [0.5, 0.2, 1.5, -0.3, 2.0, 0.1];
        assert_eq!(
            back.classify_observations(&obs),
            r.classify_observations(&obs)
        );
    }

    #[test]
    fn training_scores_are_kept_checked_and_optional() {
        let r = recognizer();
        let back = Recognizer::read_from(&bytes(&r)).unwrap();
        let action = |name: &str| back.actions.iter().find(|m| m.name == name).unwrap();
        assert_eq!(action("walk").familiar, [-3.0, -2.0, -1.0]);
        assert_eq!(back.styles["walk"][0].familiar, [-2.5, -1.5]);
        assert!(action("run").familiar.is_empty(), "run has none");
        let doc = |edit: &dyn Fn(&mut serde_json::Value)| {
            let mut doc = serde_json::to_value(recognizer().document()).unwrap();
            edit(&mut doc);
            serde_json::to_vec(&doc).unwrap()
        };
        // A version 3 file has no training scores: it loads, with no familiarity.
        let old = doc(&|d| {
            d.as_object_mut().unwrap().remove("training_scores");
        });
        let old = Recognizer::read_from(&framed_as(3, &old)).unwrap();
        assert!(old.actions.iter().all(|m| m.familiar.is_empty()));
        let c = old.classify_observations(&[0.5, 0.2, 1.5, -0.3]);
        assert_eq!((c.familiarity, c.style_familiarity), (None, None));
        for (edit, says) in [
            (
                &(|d: &mut serde_json::Value| {
                    d["training_scores"]["actions"]["walk"] = serde_json::json!([1.0, 0.0])
                }) as &dyn Fn(&mut serde_json::Value),
                "walk are not in ascending order",
            ),
            (
                &|d: &mut serde_json::Value| {
                    d["training_scores"]["actions"]["jump"] = serde_json::json!([1.0])
                },
                "unknown action jump",
            ),
            (
                &|d: &mut serde_json::Value| {
                    d["training_scores"]["styles"]["walk"]["old"] = serde_json::json!([1.0])
                },
                "unknown style walk/old",
            ),
        ] {
            let err = Recognizer::read_from(&framed(&doc(edit))).unwrap_err();
            assert!(
                matches!(&err, ModelFileError::Invalid(m) if m.contains(says)),
                "{err}"
            );
        }
    }

    #[test]
    fn bad_files_give_their_own_errors() {
        let good = bytes(&recognizer());
        assert!(matches!(
            Recognizer::read_from(b"HIERARCHY\nROOT"),
            Err(ModelFileError::NotAModel)
        ));
        assert!(matches!(
            Recognizer::read_from(&good[..10]),
            Err(ModelFileError::Truncated { .. })
        ));
        assert!(matches!(
            Recognizer::read_from(&good[..good.len() - 7]),
            Err(ModelFileError::Truncated { .. })
        ));
        let mut flipped = good.clone();
        let last = flipped.len() - 20;
        flipped[last] ^= 0x40;
        assert!(matches!(
            Recognizer::read_from(&flipped),
            Err(ModelFileError::Checksum { .. })
        ));
        let mut version = good.clone();
        version[8..12].copy_from_slice(&7u32.to_le_bytes());
        let err = Recognizer::read_from(&version).unwrap_err();
        assert!(matches!(
            err,
            ModelFileError::Version {
                found: 7,
                supported: FORMAT_VERSION
            }
        ));
        assert!(err.to_string().contains("version 7"));
        // A body that expands past the limit (a gzip bomb) is refused before it is all read.
        let limit = 512;
        let err = read_document_within(&good, limit).unwrap_err();
        assert!(err.to_string().contains("expands past 512 bytes"), "{err}");
        assert!(read_document_within(&good, 1 << 30).is_ok());

        let mut doc = serde_json::to_value(recognizer().document()).unwrap();
        doc["actions"]["walk"]["transitions"][0][0] = 2.0.into();
        let err = Recognizer::read_from(&framed(&serde_json::to_vec(&doc).unwrap())).unwrap_err();
        assert!(
            matches!(&err, ModelFileError::Invalid(m) if m.contains("walk")),
            "{err}"
        );
        assert!(matches!(
            Recognizer::read_from(&framed(b"{not json")),
            Err(ModelFileError::Invalid(_))
        ));
        for (path, value) in [
            ("/knn/references/0/rows", serde_json::json!([1.0, 2.0, 3.0])),
            ("/knn/columns", serde_json::json!([0, 9])),
            ("/forest/actions/walk/sizes", serde_json::json!([3, 3, 2])),
            ("/forest/std", serde_json::json!([1.0, 0.0])),
        ] {
            let mut doc = serde_json::to_value(recognizer().document()).unwrap();
            *doc.pointer_mut(path).unwrap() = value;
            let err =
                Recognizer::read_from(&framed(&serde_json::to_vec(&doc).unwrap())).unwrap_err();
            assert!(matches!(err, ModelFileError::Invalid(_)), "{path}: {err}");
        }
        let mut doc = serde_json::to_value(recognizer().document()).unwrap();
        doc["columns"] = serde_json::json!(["a"]);
        assert!(matches!(
            Recognizer::read_from(&framed(&serde_json::to_vec(&doc).unwrap())),
            Err(ModelFileError::Invalid(_))
        ));
    }
}
