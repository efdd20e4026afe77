//! The policy format: lossless, versioned, readable metadata. Layout of a buffer:
//!
//! ```text
//! 8 bytes   magic "SHPOLICY"
//! u32 LE    format version (FORMAT_VERSION)
//! u32 LE    length H of the header
//! H bytes   JSON header: format_version, kind, metadata (feature layout, training config
//!           hash, seed, …) and the name and shape of every array
//! f64 LE    the arrays' values, in header order, each row-major; nothing after
//! ```
//!
//! Weights round-trip bit for bit. A truncated buffer, another version, unknown header
//! fields or trailing bytes are refused with a [`PolicyFileError`].

use crate::error::PolicyFileError;
use ndarray::{ArrayD, IxDyn};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

pub const MAGIC: &[u8; 8] = b"SHPOLICY";
/// 2: push features from the crate's own `atan2` and `ln_1p`; 3: `ln_1p` from a table,
/// the mean squashed by the crate's own `tanh`; 4: trained after the sheep presets were
/// renamed (docs/model.md §1.5). An older policy's features and actions would be
/// recomputed slightly differently, or it was trained in a world whose preset name now
/// means another, so it is refused, not reread.
pub const FORMAT_VERSION: u32 = 4;

/// Why a policy of format `found` is no longer read, beyond the version number.
pub fn retired_because(found: u32) -> &'static str {
    match found {
        3 => {
            "; it was trained when the sheep preset `paper` meant Table 1's reading A \
              (R_πβ = 45, R_Λ = 5), now `paper-45-5`, and `paper-4-55` meant reading B, \
              now the default `paper`: retrain it"
        }
        1 | 2 => "; its features were computed with other approximations: retrain it",
        _ => "",
    }
}

/// One stored array.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArraySpec {
    /// What the array is, e.g. `"actor"`.
    pub name: String,
    /// Its shape; the values follow row-major.
    pub shape: Vec<usize>,
}

/// The JSON header.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolicyHeader<M> {
    /// [`FORMAT_VERSION`], repeated for readers of the text.
    pub format_version: u32,
    /// What the policy is, e.g. `"push-gaussian"`.
    pub kind: String,
    /// The policy's own description (feature layout, training config hash, seed, …).
    pub metadata: M,
    /// The stored arrays, in the order their values follow the header.
    pub arrays: Vec<ArraySpec>,
}

/// A buffer holding `metadata` and `arrays` (name, values).
pub fn encode<M: Serialize>(kind: &str, metadata: &M, arrays: &[(&str, &ArrayD<f64>)]) -> Vec<u8> {
    let header = PolicyHeader {
        format_version: FORMAT_VERSION,
        kind: kind.to_owned(),
        metadata,
        arrays: arrays
            .iter()
            .map(|(name, a)| ArraySpec {
                name: (*name).to_owned(),
                shape: a.shape().to_vec(),
            })
            .collect(),
    };
    let json = serde_json::to_vec_pretty(&header).expect("policy metadata serialises");
    let values: usize = arrays.iter().map(|(_, a)| a.len()).sum();
    let mut out = Vec::with_capacity(16 + json.len() + 8 * values);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(&json);
    for (_, a) in arrays {
        // `iter` walks in logical (row-major) order whatever the memory layout.
        for v in a.iter() {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    out
}

/// The header and arrays of a buffer of kind `kind`.
pub fn decode<M: DeserializeOwned>(
    bytes: &[u8],
    kind: &str,
) -> Result<(PolicyHeader<M>, Vec<ArrayD<f64>>), PolicyFileError> {
    let mut rest = bytes;
    let magic = take(&mut rest, 8, "magic bytes")?;
    if magic != MAGIC {
        return Err(PolicyFileError::NotAPolicy);
    }
    let version = u32::from_le_bytes(take(&mut rest, 4, "format version")?.try_into().unwrap());
    if version != FORMAT_VERSION {
        return Err(PolicyFileError::UnsupportedVersion {
            found: version,
            supported: FORMAT_VERSION,
        });
    }
    let len = u32::from_le_bytes(take(&mut rest, 4, "header length")?.try_into().unwrap());
    let json = take(&mut rest, len as usize, "header")?;
    let header: PolicyHeader<M> =
        serde_json::from_slice(json).map_err(|e| PolicyFileError::Header(e.to_string()))?;
    if header.format_version != version {
        return Err(PolicyFileError::Header(format!(
            "the header says format version {}, the prefix {version}",
            header.format_version
        )));
    }
    if header.kind != kind {
        return Err(PolicyFileError::WrongKind {
            expected: kind.to_owned(),
            found: header.kind,
        });
    }
    let mut arrays = Vec::with_capacity(header.arrays.len());
    for spec in &header.arrays {
        let n = spec
            .shape
            .iter()
            .try_fold(1usize, |n, &d| n.checked_mul(d))
            .filter(|n| n.checked_mul(8).is_some())
            .ok_or_else(|| {
                PolicyFileError::Header(format!("array `{}` is too large", spec.name))
            })?;
        let raw = take(&mut rest, 8 * n, "weights")?;
        let values = raw
            .chunks_exact(8)
            .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
            .collect();
        let array = ArrayD::from_shape_vec(IxDyn(&spec.shape), values)
            .expect("the value count matches the shape");
        arrays.push(array);
    }
    if !rest.is_empty() {
        return Err(PolicyFileError::TrailingBytes { extra: rest.len() });
    }
    Ok((header, arrays))
}

fn take<'a>(
    rest: &mut &'a [u8],
    n: usize,
    section: &'static str,
) -> Result<&'a [u8], PolicyFileError> {
    if rest.len() < n {
        return Err(PolicyFileError::Truncated {
            section,
            needed: n,
            available: rest.len(),
        });
    }
    let (head, tail) = rest.split_at(n);
    *rest = tail;
    Ok(head)
}

/// FNV-1a (64 bit) of `bytes` as 16 hex digits: the training-configuration hash stored in
/// policies. Stable across platforms and versions.
pub fn fnv1a_hex(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Vec<u8> {
        let a = ArrayD::from_shape_vec(IxDyn(&[2, 2]), vec![0.1, -0.0, f64::MIN_POSITIVE, 1e300])
            .unwrap();
        encode("test", &"meta".to_owned(), &[("a", &a)])
    }

    #[test]
    fn round_trips_bit_for_bit() {
        let (h, arrays) = decode::<String>(&sample(), "test").unwrap();
        assert_eq!(h.metadata, "meta");
        let bits: Vec<u64> = arrays[0].iter().map(|v| v.to_bits()).collect();
        let want: Vec<u64> = [0.1, -0.0, f64::MIN_POSITIVE, 1e300]
            .iter()
            .map(|v: &f64| v.to_bits())
            .collect();
        assert_eq!(bits, want);
    }

    #[test]
    fn every_truncation_is_refused() {
        let bytes = sample();
        for n in 0..bytes.len() {
            let e = decode::<String>(&bytes[..n], "test").unwrap_err();
            assert!(
                matches!(e, PolicyFileError::Truncated { .. }),
                "cut at {n}: {e}"
            );
        }
    }

    #[test]
    fn other_versions_kinds_and_extra_bytes_are_refused() {
        let mut bytes = sample();
        bytes[8] = 1;
        assert_eq!(
            decode::<String>(&bytes, "test").unwrap_err(),
            PolicyFileError::UnsupportedVersion {
                found: 1,
                supported: FORMAT_VERSION
            }
        );
        assert!(matches!(
            decode::<String>(&sample(), "push-gaussian").unwrap_err(),
            PolicyFileError::WrongKind { .. }
        ));
        let mut bytes = sample();
        bytes.push(0);
        assert_eq!(
            decode::<String>(&bytes, "test").unwrap_err(),
            PolicyFileError::TrailingBytes { extra: 1 }
        );
        assert_eq!(
            decode::<String>(b"PK\x03\x04 not a policy", "test").unwrap_err(),
            PolicyFileError::NotAPolicy
        );
    }
}
