#!/usr/bin/env bash
# Every test of the project: the Rust workspace, then the Python package, built into the
# virtual environment .venv (created, with the pinned test requirements, when missing).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --workspace
if [ ! -x .venv/bin/python ]; then
    python3 -m venv .venv
fi
.venv/bin/python -m pip install -q --disable-pip-version-check -r crates/pursuit-py/requirements-test.txt
# The extension is built in the dev profile, beside what `cargo test` built (the library crates
# are optimised there too); `pip install ./crates/pursuit-py` builds a release wheel for users.
VIRTUAL_ENV="$PWD/.venv" PATH="$PWD/.venv/bin:$PATH" .venv/bin/maturin develop -q -m crates/pursuit-py/Cargo.toml
# The Python tests compare with the binary that `cargo test` built.
PURSUIT_BIN="$PWD/target/debug/pursuit" .venv/bin/python -m pytest -q crates/pursuit-py/tests
