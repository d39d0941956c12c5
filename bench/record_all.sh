#!/usr/bin/env bash
# Records every shipped scenario under every one of its controllers with the current release
# build of `singular`, one MCAP per run, into OUT/<scenario>/. Two builds are then compared
# byte for byte with `diff -r OUT_A OUT_B`: how "byte-identical recordings" is checked when a
# change claims to keep the numbers.
#
#   cargo build --release -p singular && bench/record_all.sh /tmp/rec_new
#   diff -r /tmp/rec_old /tmp/rec_new && echo identical
#
# The published-robot scenarios need example-robot-data's package path; by default the one
# `.ci/run` installs into target/pyvenv.
set -euo pipefail
out=${1:?usage: bench/record_all.sh OUT [PACKAGE_PATH]}
cd "$(dirname "$0")/.."
pkg=${2:-$PWD/target/pyvenv/lib/python3.11/site-packages/cmeel.prefix/share}
bin=${SINGULAR_BIN:-target/release/singular}
mkdir -p "$out"
for f in scenarios/*.toml scenarios/published/*.toml; do
  name=$(basename "$f" .toml)
  "$bin" compare "$f" --package-path "$pkg" --record "$out/$name" > /dev/null
done
find "$out" -name '*.mcap' | wc -l | xargs echo "recordings:"
