//! A 2-D game is the 3-D game of depth 1 (SPEC section 10): for `tiny`, E1 and E3, simulate,
//! analyze, train (300 episodes) and solve with `--set game.depth=1` write the very bytes the
//! binary wrote before the third axis existed. The hashes in `data/depth_one.sha256` were made
//! by the binary of the commit its header names, with the commands below (without the `--set`).

mod common;

use common::{ok, p, pursuit};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::Path;

/// `path -> sha256` from the committed file.
fn expected() -> BTreeMap<String, String> {
    let text = include_str!("data/depth_one.sha256");
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let (hash, path) = l.split_once("  ").expect("sha256sum's 'HASH  PATH' lines");
            (path.to_owned(), hash.to_owned())
        })
        .collect()
}

fn sha256(path: &Path) -> String {
    let bytes = std::fs::read(path).unwrap();
    Sha256::digest(&bytes).iter().map(|b| format!("{b:02x}")).collect()
}

#[test]
fn a_depth_one_game_writes_the_bytes_of_the_2d_game() {
    let dir = tempfile::tempdir().unwrap();
    let at = |name: &str| dir.path().join(name);
    for c in ["tiny", "e1-default", "e3-obstacles"] {
        let config = format!("configs/{c}.toml");
        let depth = ["--set", "game.depth=1"];
        let (sim, run, solve) = (at(&format!("{c}-sim")), at(&format!("{c}-run")), at(&format!("{c}-solve")));
        ok(&pursuit(
            &[&["simulate", "--config", &config, "--games", "100", "--out", p(&sim)][..], &depth].concat(),
        ));
        ok(&pursuit(&["analyze", p(&sim)]));
        ok(&pursuit(
            &[&["train", "--config", &config, "--episodes", "300", "--out", p(&run)][..], &depth].concat(),
        ));
        ok(&pursuit(&[&["solve", "--config", &config, "--out", p(&solve)][..], &depth].concat()));
    }
    let want = expected();
    assert!(want.len() > 100, "the committed hashes cover every output ({} files)", want.len());
    let mut differ = Vec::new();
    for (path, hash) in &want {
        let file = dir.path().join(path);
        assert!(file.exists(), "{path} was not written");
        if &sha256(&file) != hash {
            differ.push(path.as_str());
        }
    }
    assert!(differ.is_empty(), "a depth-1 game wrote other bytes than the 2-D game in: {differ:?}");
}
