#!/usr/bin/env bash
# Builds and runs a project outside the workspace that embeds a project controller in a rapier
# scene, with the singular crates as path dependencies: the workspace's `[patch]` does not apply,
# so it gets the published rapier3d-f64. Checks that it did, then that the arm tracks.
set -euo pipefail
ws="$(cd "$(dirname "$0")/../.." && pwd)"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
mkdir -p "$dir/src"
sed "s#@WORKSPACE@#$ws#g" "$ws/tests/downstream/Cargo.toml.in" > "$dir/Cargo.toml"
sed "s#@WORKSPACE@#$ws#g" "$ws/tests/downstream/src/main.rs" > "$dir/src/main.rs"
# the application's pins, as a user who copies them would have
cp "$ws/Cargo.lock" "$dir/Cargo.lock"
cd "$dir"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$ws/target/downstream}"
cargo metadata --format-version 1 | python3 -c '
import json, sys
pkgs = [p for p in json.load(sys.stdin)["packages"] if p["name"] in ("rapier3d-f64", "mcap")]
bad = [p["name"] + " " + p["version"] + " from " + str(p["source"]) for p in pkgs
       if not str(p["source"]).startswith("registry+")]
if not pkgs or bad:
    sys.exit("downstream: not the published crates: " + (", ".join(bad) or "rapier3d-f64 missing"))
print("downstream: " + ", ".join(p["name"] + " " + p["version"] + " (crates.io)" for p in pkgs))
'
cargo run --quiet
