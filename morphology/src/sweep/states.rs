//! The continuation states of a sweep on disk: one `.npy` file (NumPy format 1.0, a 1-D `<f8` array) per point
//! in the folder [`states_dir`] beside the results file, written to a temporary name, flushed and renamed, so a
//! state file is complete or absent. `numpy.load` reads them; the layout of the numbers is the state type's
//! ([`Checkpoint`]).

use std::{
    fs::File,
    io::Write,
    path::{Path, PathBuf},
};

use crate::error::{MorphologyError, Result};

use super::{results::sibling, SweepPoint};

/// A continuation state that a sweep can write beside its results and read back, so that a resumed sweep
/// continues its chains from the same states as an uninterrupted one.
///
/// `from_values(point, to_values(s))` must give back `s` exactly (the same `f64`s): the resumed run's next
/// point then starts from the very state the uninterrupted run's did.
///
/// ```
/// use morphology::sweep::{Checkpoint, SweepPoint};
/// let p = SweepPoint { alpha: 1.0, solid_area_fraction: 0.02, reduced_volume: 0.99, facets: 100 };
/// assert_eq!(f64::from_values(&p, &2.5f64.to_values()), Some(2.5));
/// assert!(!<() as Checkpoint>::WRITTEN);
/// ```
pub trait Checkpoint: Sized {
    /// Whether the states are written to disk at all (`false` for a sweep without continuation state).
    const WRITTEN: bool = true;
    /// The state as numbers.
    fn to_values(&self) -> Vec<f64>;
    /// The state of `point` from its numbers; `None` if they are not a state of this type (then the point is
    /// computed again).
    fn from_values(point: &SweepPoint, values: &[f64]) -> Option<Self>;
}

impl Checkpoint for () {
    const WRITTEN: bool = false;
    fn to_values(&self) -> Vec<f64> {
        Vec::new()
    }
    fn from_values(_: &SweepPoint, _: &[f64]) -> Option<Self> {
        Some(())
    }
}

impl Checkpoint for f64 {
    fn to_values(&self) -> Vec<f64> {
        vec![*self]
    }
    fn from_values(_: &SweepPoint, values: &[f64]) -> Option<Self> {
        match values {
            [v] => Some(*v),
            _ => None,
        }
    }
}

/// The folder of the continuation states of the results file `results`: `NAME.states` after its full name.
///
/// ```
/// use std::path::Path;
/// let d = morphology::sweep::states_dir(Path::new("out/fig3_sweep.csv"));
/// assert_eq!(d, Path::new("out/fig3_sweep.csv.states"));
/// ```
pub fn states_dir(results: &Path) -> PathBuf {
    sibling(results, ".states")
}

/// The 64-bit FNV-1a hash of `text`: the same on every platform and version, so that it can name files and
/// identify settings in results that outlive the program (the state files' names; a caller's fingerprint of its
/// protocol as a settings column).
///
/// ```
/// assert_eq!(morphology::sweep::fingerprint(""), 0xcbf2_9ce4_8422_2325);
/// assert_ne!(morphology::sweep::fingerprint("a"), morphology::sweep::fingerprint("b"));
/// ```
pub fn fingerprint(text: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// The state file of the point whose identity (key and settings cells joined by commas) is `identity`: the key
/// in readable form and a 64-bit FNV-1a hash of the whole identity.
pub(crate) fn state_path(dir: &Path, p: &SweepPoint, identity: &str) -> PathBuf {
    let h = fingerprint(identity);
    dir.join(format!(
        "a{}_phi{}_v{}_f{}_{h:016x}.npy",
        p.alpha, p.solid_area_fraction, p.reduced_volume, p.facets
    ))
}

const MAGIC: &[u8] = b"\x93NUMPY\x01\x00";

/// The bytes of a NumPy 1.0 file holding `values` as a 1-D little-endian `f64` array.
fn npy_bytes(values: &[f64]) -> Vec<u8> {
    let mut dict = format!(
        "{{'descr': '<f8', 'fortran_order': False, 'shape': ({},), }}",
        values.len()
    );
    // Magic (8) + header length (2) + dict + newline, padded to a multiple of 64.
    let unpadded = MAGIC.len() + 2 + dict.len() + 1;
    dict.push_str(&" ".repeat((64 - unpadded % 64) % 64));
    dict.push('\n');
    let mut out = Vec::with_capacity(MAGIC.len() + 2 + dict.len() + 8 * values.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&(dict.len() as u16).to_le_bytes());
    out.extend_from_slice(dict.as_bytes());
    for v in values {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}

/// The array of a file written by [`npy_bytes`]; `None` if the bytes are not such a file.
fn parse_npy(bytes: &[u8]) -> Option<Vec<f64>> {
    let rest = bytes.strip_prefix(MAGIC)?;
    let len = u16::from_le_bytes([*rest.first()?, *rest.get(1)?]) as usize;
    let dict = std::str::from_utf8(rest.get(2..2 + len)?).ok()?;
    let data = &rest[2 + len..];
    let n: usize = dict
        .strip_prefix("{'descr': '<f8', 'fortran_order': False, 'shape': (")?
        .split_once(",)")?
        .0
        .parse()
        .ok()?;
    if data.len() != 8 * n {
        return None;
    }
    Some(
        data.chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])))
            .collect(),
    )
}

/// Writes `values` to `path` atomically (temporary file, flushed, renamed); creates the folder.
pub(crate) fn write_state(path: &Path, values: &[f64]) -> Result<()> {
    let err = |message: String| MorphologyError::ResultsFile {
        path: path.display().to_string(),
        message,
    };
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| err(format!("cannot create the folder: {e}")))?;
    }
    let tmp = sibling(path, &format!(".tmp-{}", std::process::id()));
    File::create(&tmp)
        .and_then(|mut f| f.write_all(&npy_bytes(values)).and_then(|_| f.sync_all()))
        .and_then(|_| std::fs::rename(&tmp, path))
        .map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            err(format!("cannot write the continuation state: {e}"))
        })
}

/// The numbers of the state file `path`; `None` if it is missing or not a state file.
pub(crate) fn read_state(path: &Path) -> Option<Vec<f64>> {
    parse_npy(&std::fs::read(path).ok()?)
}

/// Copies every state file (`*.npy`) of the folder `from` into `to` (created if needed), each atomically; nothing
/// if `from` does not exist or is the same folder.
pub(crate) fn copy_states(from: &Path, to: &Path) -> Result<()> {
    let Ok(entries) = std::fs::read_dir(from) else {
        return Ok(());
    };
    if from.canonicalize().ok() == to.canonicalize().ok() {
        return Ok(());
    }
    for e in entries.flatten() {
        let path = e.path();
        if path.extension().is_some_and(|x| x == "npy") {
            if let Some(values) = read_state(&path) {
                write_state(&to.join(e.file_name()), &values)?;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn npy_round_trip_and_header_alignment() {
        for n in [0usize, 1, 7, 1000] {
            let v: Vec<f64> = (0..n).map(|i| i as f64 / 3.0 - 1e-300).collect();
            let b = npy_bytes(&v);
            let header = 10 + u16::from_le_bytes([b[8], b[9]]) as usize;
            assert_eq!(header % 64, 0, "n = {n}");
            assert_eq!(b[header - 1], b'\n');
            assert_eq!(parse_npy(&b).unwrap(), v);
            assert!(parse_npy(&b[..b.len().saturating_sub(1)]).is_none() || n == 0);
        }
        assert!(parse_npy(b"not a numpy file").is_none());
    }
}
