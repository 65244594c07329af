//! Network weights as safetensors: one flat `f32` tensor per network (`actor.{i}`,
//! `critic.{i}`), and one metadata entry `pursuit` holding JSON with the format tag and every
//! network's layer sizes (`{"format": "pursuit-weights-1", "sizes": {"actor.0": [6, 128, 128,
//! 5], ...}}`). One entry, with sorted keys, because safetensors writes its metadata map in hash
//! order: several entries would make the same weights give different bytes. Written to a temporary file and renamed, so a killed run never leaves a torn
//! file; read back with every check, and a corrupted or mismatched file is refused with the
//! reason.

use crate::mlp::Mlp;
use safetensors::tensor::{Dtype, SafeTensors, TensorView};
use std::collections::HashMap;
use std::path::Path;
use thiserror::Error;

/// The format tag written into every file.
pub const FORMAT: &str = "pursuit-weights-1";

/// Why weights could not be saved or loaded.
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

fn bytes(params: &[f32]) -> Vec<u8> {
    params.iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// Saves named networks to `path` atomically.
pub fn save(path: &Path, nets: &[(String, &Mlp)]) -> Result<(), CheckpointError> {
    let io = |source| CheckpointError::Io { path: path.display().to_string(), source };
    let data: Vec<(String, Vec<u8>, usize)> =
        nets.iter().map(|(n, m)| (n.clone(), bytes(&m.params), m.n_params())).collect();
    let views: Vec<(String, TensorView<'_>)> = data
        .iter()
        .map(|(n, b, len)| (n.clone(), TensorView::new(Dtype::F32, vec![*len], b).expect("length matches")))
        .collect();
    let sizes: std::collections::BTreeMap<&str, &[usize]> =
        nets.iter().map(|(n, m)| (n.as_str(), m.sizes())).collect();
    let header = serde_json::json!({ "format": FORMAT, "sizes": sizes });
    let info: HashMap<String, String> = HashMap::from([("pursuit".to_owned(), header.to_string())]);
    let buf = safetensors::tensor::serialize(views, Some(info))
        .map_err(|e| CheckpointError::Corrupt { path: path.display().to_string(), reason: e.to_string() })?;
    let tmp = path.with_extension("safetensors.tmp");
    std::fs::write(&tmp, buf).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(io)
}

/// Loads the network `name` from the bytes of a weights file.
fn network(
    st: &SafeTensors<'_>,
    sizes: &serde_json::Value,
    name: &str,
    path: &Path,
) -> Result<Mlp, CheckpointError> {
    let corrupt = |reason: String| CheckpointError::Corrupt { path: path.display().to_string(), reason };
    let view = st.tensor(name).map_err(|_| corrupt(format!("no tensor '{name}'")))?;
    if view.dtype() != Dtype::F32 {
        return Err(corrupt(format!("tensor '{name}' is {:?}, not F32", view.dtype())));
    }
    let sizes: Vec<usize> = sizes
        .get(name)
        .and_then(|v| serde_json::from_value(v.clone()).ok())
        .ok_or_else(|| corrupt(format!("no layer sizes for '{name}'")))?;
    let params: Vec<f32> =
        view.data().chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
    if params.iter().any(|v| !v.is_finite()) {
        return Err(corrupt(format!("tensor '{name}' holds NaN or infinite weights")));
    }
    Mlp::from_params(&sizes, params)
        .ok_or_else(|| corrupt(format!("tensor '{name}' does not fit its layer sizes")))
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
    let io = |source| CheckpointError::Io { path: path.display().to_string(), source };
    let buf = std::fs::read(path).map_err(io)?;
    let corrupt = |reason: String| CheckpointError::Corrupt { path: path.display().to_string(), reason };
    let (_, metadata) = SafeTensors::read_metadata(&buf).map_err(|e| corrupt(e.to_string()))?;
    let st = SafeTensors::deserialize(&buf).map_err(|e| corrupt(e.to_string()))?;
    let meta = metadata.metadata().clone().unwrap_or_default();
    let header: serde_json::Value =
        meta.get("pursuit").and_then(|h| serde_json::from_str(h).ok()).unwrap_or(serde_json::Value::Null);
    if header.get("format").and_then(|f| f.as_str()) != Some(FORMAT) {
        return Err(corrupt(format!("no '{FORMAT}' format tag")));
    }
    let sizes = header.get("sizes").cloned().unwrap_or(serde_json::Value::Null);
    let mut nets = Vec::with_capacity(count);
    for i in 0..count {
        let net = network(&st, &sizes, &format!("{prefix}.{i}"), path)?;
        if net.inputs() != inputs || net.outputs() != outputs {
            return Err(CheckpointError::Mismatch {
                path: path.display().to_string(),
                reason: format!(
                    "{prefix}.{i} maps {} inputs to {} outputs, but this game needs {inputs} to {outputs} (a run of another game?)",
                    net.inputs(),
                    net.outputs()
                ),
            });
        }
        nets.push(net);
    }
    Ok(nets)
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
        save(&path, &[("actor.0".into(), &nets[0]), ("actor.1".into(), &nets[1])]).unwrap();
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
}
