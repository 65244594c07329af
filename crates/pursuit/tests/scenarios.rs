//! The scenario files of `configs/`: every one loads with every table checked, and the
//! paper's experiments each have theirs.

use std::fs;
use std::path::PathBuf;

fn configs() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../configs")
}

#[test]
fn every_scenario_file_loads() {
    let mut n = 0;
    for entry in fs::read_dir(configs()).unwrap() {
        let p = entry.unwrap().path();
        let uses = pursuit::scenario::Uses { command: "test", game: true, analysis: true, train: true };
        let (scenario, _) = pursuit::scenario::Scenario::load(&p, &[], uses)
            .unwrap_or_else(|e| panic!("{}: {e:#}", p.display()));
        let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
        assert_eq!(scenario.name, stem, "the name field matches the file name");
        n += 1;
    }
    for id in [
        "e1-",
        "e2-",
        "e3-",
        "e4-semi-ratio1",
        "e4-semi-ratio2",
        "e4-free-ratio1",
        "e4-free-ratio2",
        "e5-",
        "tiny",
    ] {
        assert!(
            fs::read_dir(configs()).unwrap().any(|e| e
                .unwrap()
                .file_name()
                .to_string_lossy()
                .starts_with(id)),
            "no {id} config"
        );
    }
    assert!(n >= 9);
}
