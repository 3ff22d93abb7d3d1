#!/usr/bin/env bash
# Runs the fuzz targets, each for SECONDS of wall time (default 60, the CI smoke run), starting from the committed
# seeds, and fails if any target finds a crash, a timeout or a leak. Installs cargo-fuzz first when missing.
#
#   fuzz/run.sh              # every target, 60 s each
#   fuzz/run.sh 1800         # every target, 30 min each
#   fuzz/run.sh 60 bvh_parse labels_parse
#
# Each target reads `corpus/<target>/seed-*` (committed) and keeps what it discovers in `target/corpus/<target>`
# (not committed); a crashing input is saved under `artifacts/<target>/` and its path printed.
set -euo pipefail
cd "$(dirname "$0")"

seconds="${1:-60}"
shift || true
if [ "$#" -gt 0 ]; then
    targets=("$@")
else
    targets=(bvh_parse asf_amc_parse labels_parse model_load csv_parse)
fi
case "$seconds" in
    '' | *[!0-9]*) echo "run.sh: SECONDS must be a whole number, got '$seconds'" >&2; exit 2 ;;
esac

if ! cargo +nightly fuzz --version > /dev/null 2>&1; then
    echo "== installing cargo-fuzz"
    cargo +nightly install cargo-fuzz --locked
fi

failed=()
for target in "${targets[@]}"; do
    if [ ! -d "corpus/$target" ]; then
        echo "run.sh: no seeds for '$target' (corpus/$target)" >&2
        exit 2
    fi
    work="target/corpus/$target"
    mkdir -p "$work"
    echo "== $target: ${seconds} s"
    # -timeout: an input taking a minute is a hang (issue 14 counts hangs as failures); -rss_limit_mb: 2 GB.
    if ! cargo +nightly fuzz run -O "$target" "$work" "corpus/$target" -- \
        -max_total_time="$seconds" -timeout=60 -rss_limit_mb=2048 -print_final_stats=1; then
        failed+=("$target")
    fi
done

if [ "${#failed[@]}" -gt 0 ]; then
    echo "== failed: ${failed[*]} (inputs under fuzz/artifacts/)" >&2
    exit 1
fi
echo "== all ${#targets[@]} target(s) ran ${seconds} s without a crash"
