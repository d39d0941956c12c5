#!/usr/bin/env bash
# Regenerates the pictures in this folder:
# - compare_boundary.png: the README's demo comparison plot (`singular compare --plots`);
# - rerun_view.png: the demo's osc_type2 run in the Rerun web viewer with the shipped blueprint,
#   rendered in headless Chromium by the browser test (SINGULAR_BLESS_IMAGES=1 copies it here);
# - rerun_ur5.png: the published UR5 table press (osc_type2) drawn from its embedded meshes, by
#   the same test;
# - foxglove_view.png: the same run in Lichtblick (the open-source continuation of Foxglove
#   Studio) with crates/record/foxglove/singular_layout.json, at t = 1.0 s, in headless Chromium.
#   Only when FOXGLOVE_WEB_DIR names a built Lichtblick web bundle (its `web/.webpack` after
#   `yarn web:build:dev`); this repository does not build or ship the app.
# - lichtblick_ur5.png: the published UR5 table press (osc_type2, embedded meshes) in Lichtblick
#   with the layout `singular view` writes for it, at t = 1.6 s; with FOXGLOVE_WEB_DIR as above
#   and ERD_SHARE naming example-robot-data's share directory (README, "Your own robot").
# Needs what .ci/run installs: target/pyvenv (tests/py/requirements.txt), tests/js/node_modules
# (npm ci) and Debian's chromium.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=target/images
cargo run -q -p singular -- compare scenarios/type2_boundary.toml --plots "$out" >/dev/null
cp "$out/compare.png" docs/images/compare_boundary.png
SINGULAR_BLESS_IMAGES=1 cargo test -p singular --test view_browser -- --nocapture
if [[ -n "${FOXGLOVE_WEB_DIR:-}" ]]; then
  node tests/js/screenshot_foxglove.mjs "$FOXGLOVE_WEB_DIR" target/view-browser/boundary_osc_type2.mcap \
    crates/record/foxglove/singular_layout.json docs/images/foxglove_view.png 240 1.0
  if [[ -n "${ERD_SHARE:-}" ]]; then
    cargo run -q -p singular -- run scenarios/published/ur5_press_table.toml --package-path "$ERD_SHARE" \
      --controller osc_type2 --out "$out/ur5_press_table.mcap" >/dev/null
    cargo run -q -p singular -- view "$out/ur5_press_table.mcap" --print --out-dir "$out" >/dev/null
    node tests/js/screenshot_foxglove.mjs "$FOXGLOVE_WEB_DIR" "$out/ur5_press_table.mcap" \
      "$out/ur5_press_table.foxglove.json" docs/images/lichtblick_ur5.png 240 1.6
  fi
else
  echo "FOXGLOVE_WEB_DIR not set: docs/images/foxglove_view.png left as it is" >&2
fi
