#!/usr/bin/env bash
# Runs every cargo-fuzz target for SECONDS (default 30) each, seeded from the shipped files
# (booth, scenarios, motion clips, plugins). Needs the nightly toolchain and cargo-fuzz:
#   rustup toolchain install nightly && cargo install cargo-fuzz
# A crash leaves its input in fuzz/artifacts/TARGET/; keep it as a regression test beside the
# property it broke (model/src/fuzz.rs, sim/src/fuzz.rs, camera-agent/src/fuzz.rs).
#   fuzz/run.sh [SECONDS] [TARGET...]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-30}"
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(raw_frame feature_frame score_request score_reply booth_toml scenario_toml bvh motion_csv plugin_module score_service)
command -v cargo-fuzz >/dev/null || { echo "fuzz: cargo-fuzz not found (cargo install cargo-fuzz)" >&2; exit 1; }

corpus=fuzz/corpus
mkdir -p "$corpus"/{booth_toml,scenario_toml,bvh,motion_csv,plugin_module}
cp config/booth.toml "$corpus/booth_toml/"
cp config/scenarios/*.toml config/scenarios/examples/*.toml "$corpus/scenario_toml/"
cp plugins/dist/*.wasm "$corpus/plugin_module/"
head -n 12 config/scenarios/examples/punch-3s.csv > "$corpus/motion_csv/punch-12-lines.csv"
# The shipped clip's hierarchy and its first 20 frames.
awk '/^MOTION/ { m = 1; print; print "Frames: 20"; next }
     m && /^Frames:/ { next }
     m && /^Frame Time/ { print; n = 0; next }
     m { if (n++ < 20) print; next }
     { print }' config/scenarios/motion/cmu-02_05-punch-strike-60fps.bvh > "$corpus/bvh/punch-20-frames.bvh"

for t in "${targets[@]}"; do
  mkdir -p "$corpus/$t"
  echo "== fuzz $t for ${seconds}s" >&2
  features=()
  case "$t" in plugin_module|score_service) features=(--features agent) ;; esac
  cargo +nightly fuzz run --fuzz-dir fuzz "${features[@]}" "$t" "$corpus/$t" -- -max_total_time="$seconds" -rss_limit_mb=4096 2>&1 \
    | grep -E "^(#[0-9]+.*(DONE|INITED)|Done|==[0-9]+==|SUMMARY|artifact_prefix|Test unit written)" || true
  if ls fuzz/artifacts/"$t"/crash-* fuzz/artifacts/"$t"/oom-* fuzz/artifacts/"$t"/timeout-* >/dev/null 2>&1; then
    echo "fuzz: $t found inputs that break it: fuzz/artifacts/$t/" >&2
    exit 1
  fi
done
echo "fuzz: every target ran ${seconds}s without a failure" >&2
