//! Files of tensors as safetensors: network weights, and the complete trainer state that
//! `--resume` continues from ([`crate::state`]).
//!
//! Each network is one flat `f32` tensor (`actor.{i}`, `critic.{i}`, ...); other arrays are
//! tensors of their own dtype. One metadata entry, `pursuit`, holds JSON with the format tag,
//! every network's layer sizes and whatever the writer adds (`{"format": "pursuit-weights-1",
//! "sizes": {"actor.0": [6, 128, 128, 5], ...}, ...}`). One entry, with sorted keys, because
//! safetensors writes its metadata map in hash order: several entries would make the same
//! weights give different bytes. Files are written to a temporary file and renamed, so a
//! killed run never leaves a torn file; they are read back with every check, and a corrupted
//! or mismatched file is refused with the reason.

use crate::mlp::Mlp;
use safetensors::tensor::{Dtype, SafeTensors, TensorView};
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use thiserror::Error;

/// The format tag written into every file.
pub const FORMAT: &str = "pursuit-weights-1";

/// The largest weights or checkpoint file read: 64 GiB (a checkpoint holds the replay buffer).
const FILE_LIMIT: u64 = 64 << 30;

/// The largest safetensors header (its own limit).
const MAX_HEADER: u64 = 100_000_000;

/// Why a file could not be saved or loaded.
#[derive(Debug, Error)]
pub enum CheckpointError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The file is not valid safetensors, or not ours.
    #[error("{path} is not a valid weights file: {reason}")]
    Corrupt {
        /// The file.
        path: String,
        /// What is wrong.
        reason: String,
    },
    /// The file's networks do not fit the game.
    #[error("{path}: {reason}")]
    Mismatch {
        /// The file.
        path: String,
        /// What does not fit.
        reason: String,
    },
}

/// Collects tensors, then writes them as one file.
#[derive(Default)]
pub struct Writer {
    tensors: Vec<(String, Dtype, usize, Vec<u8>)>,
    sizes: BTreeMap<String, Vec<usize>>,
}

impl Writer {
    /// Adds a network under `name`.
    pub fn network(&mut self, name: &str, net: &Mlp) {
        self.sizes.insert(name.to_owned(), net.sizes().to_vec());
        self.f32s(name, &net.params);
    }

    /// Adds a flat `f32` array.
    pub fn f32s(&mut self, name: &str, values: &[f32]) {
        let bytes = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        self.tensors.push((name.to_owned(), Dtype::F32, values.len(), bytes));
    }

    /// Adds a flat `i32` array.
    pub fn i32s(&mut self, name: &str, values: &[i32]) {
        let bytes = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        self.tensors.push((name.to_owned(), Dtype::I32, values.len(), bytes));
    }

    /// Adds a flat `u8` array.
    pub fn u8s(&mut self, name: &str, values: &[u8]) {
        self.tensors.push((name.to_owned(), Dtype::U8, values.len(), values.to_vec()));
    }

    /// Writes the file atomically, with `extra`'s fields (a JSON object) added to the header.
    pub fn save(self, path: &Path, extra: serde_json::Value) -> Result<(), CheckpointError> {
        let io = |source| CheckpointError::Io { path: path.display().to_string(), source };
        let views: Vec<(String, TensorView<'_>)> = self
            .tensors
            .iter()
            .map(|(n, d, len, b)| (n.clone(), TensorView::new(*d, vec![*len], b).expect("length matches")))
            .collect();
        let mut header = serde_json::json!({ "format": FORMAT, "sizes": self.sizes });
        if let serde_json::Value::Object(fields) = extra {
            header.as_object_mut().expect("an object").extend(fields);
        }
        let info: HashMap<String, String> = HashMap::from([("pursuit".to_owned(), header.to_string())]);
        let buf = safetensors::tensor::serialize(views, Some(info)).map_err(|e| {
            CheckpointError::Corrupt { path: path.display().to_string(), reason: e.to_string() }
        })?;
        // A temporary name of this process's own (`.NAME.tmp-PID`), renamed into place.
        pursuit_io::files::write_file(path, buf).map_err(io)
    }
}

/// A file read back and checked: the tensors are validated when taken out.
pub struct Reader {
    path: PathBuf,
    buf: Vec<u8>,
    header: serde_json::Value,
}

impl Reader {
    /// Reads `path` and checks that it is safetensors with our format tag. Before the file is
    /// read whole it must be a regular file (not `/dev/zero`, a pipe or a folder), its header
    /// must fit in it, and its size must fit the memory budget: a wrong path ends in a clear
    /// error, not in memory running out.
    pub fn open(path: &Path) -> Result<Self, CheckpointError> {
        let shown = path.display().to_string();
        let io = |source| CheckpointError::Io { path: shown.clone(), source };
        let corrupt = |reason: String| CheckpointError::Corrupt { path: path.display().to_string(), reason };
        let meta = std::fs::metadata(path).map_err(io)?;
        if !meta.is_file() {
            return Err(corrupt("it is not a regular file".into()));
        }
        let size = meta.len();
        let mut file = std::fs::File::open(path).map_err(io)?;
        let mut head = [0u8; 8];
        std::io::Read::read_exact(&mut file, &mut head)
            .map_err(|_| corrupt(format!("it holds {size} bytes, fewer than a header")))?;
        // safetensors: an 8-byte little-endian header length, the JSON header, the tensors.
        let header_len = u64::from_le_bytes(head);
        if header_len == 0 || header_len > MAX_HEADER || header_len.saturating_add(8) > size {
            return Err(corrupt(format!("its header length {header_len} does not fit its {size} bytes")));
        }
        if size > FILE_LIMIT {
            return Err(corrupt(format!("it is larger than {}", pursuit_io::files::bytes_text(FILE_LIMIT))));
        }
        pursuit_io::limits::check_memory(format!("reading {shown}"), size, "")
            .map_err(|e| CheckpointError::Mismatch { path: shown.clone(), reason: e.to_string() })?;
        drop(file);
        let buf = pursuit_io::files::read_bytes(path, size).map_err(io)?;
        let (_, metadata) = SafeTensors::read_metadata(&buf).map_err(|e| corrupt(e.to_string()))?;
        SafeTensors::deserialize(&buf).map_err(|e| corrupt(e.to_string()))?;
        let meta = metadata.metadata().clone().unwrap_or_default();
        let header: serde_json::Value =
            meta.get("pursuit").and_then(|h| serde_json::from_str(h).ok()).unwrap_or(serde_json::Value::Null);
        if header.get("format").and_then(|f| f.as_str()) != Some(FORMAT) {
            return Err(corrupt(format!("no '{FORMAT}' format tag")));
        }
        Ok(Self { path: path.to_owned(), buf, header })
    }

    /// The header's JSON (format, sizes and the writer's fields).
    pub fn header(&self) -> &serde_json::Value {
        &self.header
    }

    /// A "file is corrupt" error for this file.
    pub fn corrupt(&self, reason: String) -> CheckpointError {
        CheckpointError::Corrupt { path: self.path.display().to_string(), reason }
    }

    /// A "file does not fit" error for this file.
    pub fn mismatch(&self, reason: String) -> CheckpointError {
        CheckpointError::Mismatch { path: self.path.display().to_string(), reason }
    }

    fn raw(&self, name: &str, dtype: Dtype, len: Option<usize>) -> Result<Vec<u8>, CheckpointError> {
        let st = SafeTensors::deserialize(&self.buf).map_err(|e| self.corrupt(e.to_string()))?;
        let view = st.tensor(name).map_err(|_| self.corrupt(format!("no tensor '{name}'")))?;
        if view.dtype() != dtype {
            return Err(self.corrupt(format!("tensor '{name}' is {:?}, not {dtype:?}", view.dtype())));
        }
        let count = view.shape().iter().product::<usize>();
        if let Some(len) = len.filter(|&l| l != count) {
            return Err(self.mismatch(format!("tensor '{name}' holds {count} values, expected {len}")));
        }
        Ok(view.data().to_vec())
    }

    /// The `f32` array `name`, which must hold `len` values (any length if `None`) and be
    /// finite.
    pub fn f32s(&self, name: &str, len: Option<usize>) -> Result<Vec<f32>, CheckpointError> {
        let values: Vec<f32> = self
            .raw(name, Dtype::F32, len)?
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        if values.iter().any(|v| !v.is_finite()) {
            return Err(self.corrupt(format!("tensor '{name}' holds NaN or infinite values")));
        }
        Ok(values)
    }

    /// The `i32` array `name` of `len` values.
    pub fn i32s(&self, name: &str, len: usize) -> Result<Vec<i32>, CheckpointError> {
        Ok(self
            .raw(name, Dtype::I32, Some(len))?
            .chunks_exact(4)
            .map(|c| i32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect())
    }

    /// The `u8` array `name` of `len` values.
    pub fn u8s(&self, name: &str, len: usize) -> Result<Vec<u8>, CheckpointError> {
        self.raw(name, Dtype::U8, Some(len))
    }

    /// The network `name`, which must map `inputs` to `outputs`.
    pub fn network(&self, name: &str, inputs: usize, outputs: usize) -> Result<Mlp, CheckpointError> {
        let params = self.f32s(name, None)?;
        let sizes: Vec<usize> = self
            .header
            .get("sizes")
            .and_then(|s| s.get(name))
            .and_then(|v| serde_json::from_value(v.clone()).ok())
            .ok_or_else(|| self.corrupt(format!("no layer sizes for '{name}'")))?;
        let net = Mlp::from_params(&sizes, params)
            .ok_or_else(|| self.corrupt(format!("tensor '{name}' does not fit its layer sizes")))?;
        if net.inputs() != inputs || net.outputs() != outputs {
            return Err(self.mismatch(format!(
                "{name} maps {} inputs to {} outputs, but this game needs {inputs} to {outputs} (a run of another game?)",
                net.inputs(),
                net.outputs()
            )));
        }
        Ok(net)
    }

    /// The network `name`, which must have exactly the layers `sizes`; `setting` names the
    /// settings they come from, for the reason a mismatch is refused.
    pub fn network_of(&self, name: &str, sizes: &[usize], setting: &str) -> Result<Mlp, CheckpointError> {
        let net = self.network(name, sizes[0], sizes[sizes.len() - 1])?;
        if net.sizes() != sizes {
            return Err(
                self.mismatch(format!("{name} has layers {:?}, and {setting} gives {sizes:?}", net.sizes()))
            );
        }
        Ok(net)
    }
}

/// The header's JSON (`pursuit` metadata) of the file `path`, read without its tensors.
pub fn read_header(path: &Path) -> Result<serde_json::Value, CheckpointError> {
    let shown = path.display().to_string();
    let corrupt = |reason: String| CheckpointError::Corrupt { path: shown.clone(), reason };
    let mut file =
        std::fs::File::open(path).map_err(|source| CheckpointError::Io { path: shown.clone(), source })?;
    let size = file.metadata().map(|m| m.len()).unwrap_or(0);
    let mut head = [0u8; 8];
    std::io::Read::read_exact(&mut file, &mut head)
        .map_err(|_| corrupt("it is shorter than a header".into()))?;
    let n = u64::from_le_bytes(head);
    if n == 0 || n > MAX_HEADER || n.saturating_add(8) > size {
        return Err(corrupt(format!("its header length {n} does not fit its {size} bytes")));
    }
    let mut text = vec![0u8; n as usize];
    std::io::Read::read_exact(&mut file, &mut text).map_err(|e| corrupt(e.to_string()))?;
    let all: serde_json::Value = serde_json::from_slice(&text).map_err(|e| corrupt(e.to_string()))?;
    let meta =
        all.get("__metadata__").and_then(|m| m.get("pursuit")).and_then(|p| p.as_str()).unwrap_or("null");
    serde_json::from_str(meta).map_err(|e| corrupt(e.to_string()))
}

/// Saves named networks to `path` atomically, with `extra`'s fields in the header.
pub fn save(path: &Path, nets: &[(String, &Mlp)], extra: serde_json::Value) -> Result<(), CheckpointError> {
    let mut w = Writer::default();
    for (name, net) in nets {
        w.network(name, net);
    }
    w.save(path, extra)
}

/// Loads `count` networks `prefix.0`, `prefix.1`, ... from `path`, checking that each takes
/// `inputs` inputs and gives `outputs` outputs.
pub fn load(
    path: &Path,
    prefix: &str,
    count: usize,
    inputs: usize,
    outputs: usize,
) -> Result<Vec<Mlp>, CheckpointError> {
    let r = Reader::open(path)?;
    load_from(&r, prefix, count, inputs, outputs)
}

/// [`load`] from a file already open.
pub fn load_from(
    r: &Reader,
    prefix: &str,
    count: usize,
    inputs: usize,
    outputs: usize,
) -> Result<Vec<Mlp>, CheckpointError> {
    (0..count).map(|i| r.network(&format!("{prefix}.{i}"), inputs, outputs)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn weights_round_trip_and_damage_is_refused() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let nets = [Mlp::new(&[6, 8, 8, 5], &mut rng), Mlp::new(&[6, 8, 8, 5], &mut rng)];
        let dir = std::env::temp_dir().join(format!("pursuit-ckpt-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("w.safetensors");
        save(&path, &[("actor.0".into(), &nets[0]), ("actor.1".into(), &nets[1])], serde_json::json!({}))
            .unwrap();
        assert_eq!(load(&path, "actor", 2, 6, 5).unwrap(), nets.to_vec());
        // Another game's inputs.
        let err = load(&path, "actor", 2, 8, 5).unwrap_err().to_string();
        assert!(err.contains("needs 8 to 5"), "{err}");
        // A missing network.
        let err = load(&path, "actor", 3, 6, 5).unwrap_err().to_string();
        assert!(err.contains("no tensor 'actor.2'"), "{err}");
        // A truncated file.
        let bytes = std::fs::read(&path).unwrap();
        std::fs::write(&path, &bytes[..bytes.len() - 10]).unwrap();
        let err = load(&path, "actor", 2, 6, 5).unwrap_err().to_string();
        assert!(err.contains("not a valid weights file"), "{err}");
        // Garbage.
        std::fs::write(&path, b"hello").unwrap();
        assert!(load(&path, "actor", 2, 6, 5).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn arrays_round_trip_with_their_dtype_and_length_checked() {
        let dir = std::env::temp_dir().join(format!("pursuit-ckpt-arrays-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.safetensors");
        let mut w = Writer::default();
        w.f32s("x", &[1.5, -2.0]);
        w.i32s("p", &[-3, 7, 9]);
        w.u8s("a", &[4, 0]);
        w.save(&path, serde_json::json!({ "step": 12 })).unwrap();
        let r = Reader::open(&path).unwrap();
        assert_eq!(r.header()["step"], 12);
        assert_eq!(r.f32s("x", Some(2)).unwrap(), vec![1.5, -2.0]);
        assert_eq!(r.i32s("p", 3).unwrap(), vec![-3, 7, 9]);
        assert_eq!(r.u8s("a", 2).unwrap(), vec![4, 0]);
        assert!(r.f32s("x", Some(3)).unwrap_err().to_string().contains("holds 2 values, expected 3"));
        assert!(r.u8s("x", 2).unwrap_err().to_string().contains("not U8"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
