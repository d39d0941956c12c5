#!/usr/bin/env bash
# Regenerates the pictures in this folder:
# - compare_boundary.png: the README's demo comparison plot (`singular compare --plots`);
# - rerun_view.png: the demo's osc_type2 run in the Rerun web viewer with the shipped blueprint,
#   rendered in headless Chromium by the browser test (SINGULAR_BLESS_IMAGES=1 copies it here).
# Needs what .ci/run installs: target/pyvenv (tests/py/requirements.txt), tests/js/node_modules
# (npm ci) and Debian's chromium.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=target/images
cargo run -q -p singular -- compare scenarios/type2_boundary.toml --plots "$out" >/dev/null
cp "$out/compare.png" docs/images/compare_boundary.png
SINGULAR_BLESS_IMAGES=1 cargo test -p singular --test view_browser -- --nocapture
