#!/usr/bin/env bash
# The fuzz tests' driver (tests/fuzz/fleet_fuzz.cmake registers them with ctest).
#   run_fuzz.sh fuzz   BINARY SECONDS SEED_CORPUS WORK_DIR   fuzz for SECONDS from the checked-in
#                                                            seeds and WORK_DIR/corpus (kept between
#                                                            runs); crashes go to WORK_DIR/artifacts
#   run_fuzz.sh replay BINARY REGRESSION_DIR                 run every file under REGRESSION_DIR once
# Exit status: 0 clean; the target's (non-zero) on a crash, leak, timeout or UB.
set -euo pipefail

# UB is compiled to abort (-fno-sanitize-recover); print where. Leaks are checked by libFuzzer.
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0}"
# Stack traces with file and line when LLVM's symbolizer is there (Debian: llvm-14, optional).
if [ -z "${ASAN_SYMBOLIZER_PATH:-}" ] && ! command -v llvm-symbolizer >/dev/null 2>&1 &&
   [ -x /usr/lib/llvm-14/bin/llvm-symbolizer ]; then
  export ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-14/bin/llvm-symbolizer
fi

mode="${1:?usage: run_fuzz.sh fuzz|replay BINARY ...}"
binary="${2:?binary}"
[ -x "$binary" ] || { echo "run_fuzz.sh: $binary is not built" >&2; exit 1; }

case "$mode" in
  fuzz)
    seconds="${3:?seconds}"
    seeds="${4:?seed corpus}"
    work="${5:?work dir}"
    mkdir -p "$work/corpus" "$work/artifacts"
    # The format's words (tests/fuzz/<target>.dict), if there is a dictionary for the target.
    dict=()
    words="$(dirname "$0")/$(basename "$binary").dict"
    [ -f "$words" ] && dict=(-dict="$words")
    # -timeout: one input longer than this is a finding (a hang); -rss_limit_mb: so is a blow-up.
    exec "$binary" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=8192 \
      -print_final_stats=1 -artifact_prefix="$work/artifacts/" "${dict[@]}" "$work/corpus" "$seeds"
    ;;
  replay)
    dir="${3:?regression dir}"
    shopt -s nullglob
    files=("$dir"/*)
    if ((${#files[@]} == 0)); then
      echo "run_fuzz.sh: no regression inputs under $dir"
      exit 0
    fi
    echo "run_fuzz.sh: replaying ${#files[@]} input(s) from $dir"
    # Given files (not a directory), libFuzzer runs each once and stops.
    exec "$binary" -timeout=30 -rss_limit_mb=2048 "${files[@]}"
    ;;
  *)
    echo "run_fuzz.sh: unknown mode $mode" >&2
    exit 2
    ;;
esac
