#!/usr/bin/env bash
# Runs fuzz targets for a while each and prints libFuzzer's run counts:
#   bash fuzz/run.sh SECONDS TARGET...   (from the repository root or fuzz/)
# Needs `cargo install cargo-fuzz` and a nightly toolchain (for the sanitizer), or on stable
# `cargo fuzz run -s none` (see fuzz/README.md). Crashes land in fuzz/artifacts/TARGET/.
set -euo pipefail
cd "$(dirname "$0")"
seconds=${1:?seconds per target}; shift
for target in "$@"; do
  mkdir -p "corpus/$target" "artifacts/$target" logs
  cargo +nightly fuzz run -O "$target" "corpus/$target" -- \
    -max_total_time="$seconds" -max_len=65536 -rss_limit_mb=2048 -timeout=10 \
    -artifact_prefix="artifacts/$target/" > "logs/$target.log" 2>&1 || true
  echo "$target: $(grep -E '^Done [0-9]+ runs' "logs/$target.log" || tail -n 3 "logs/$target.log")"
done
