#!/usr/bin/env bash
# The hardening run of ./test.sh (and CI): an AddressSanitizer + UndefinedBehaviorSanitizer build of the
# library, the CLI, the unit tests and the libFuzzer targets (clang, -O1, any finding aborts), then
#   1. the unit tests under the sanitizers (integration tests, which read the large shared assets, left out),
#   2. a short bounded run of every fuzz target (scripts/fuzz.sh --seconds N).
# Exits non-zero on any failure or finding. Times each part on stderr.
#   scripts/sanitize.sh [--fuzz-seconds N] [--no-fuzz] [--no-tests]
# Environment: FACEDRIVE_SANITIZE_BUILD_DIR (default build-sanitize), FACEDRIVE_FUZZ_SECONDS (default 20).
set -euo pipefail
FACEDRIVE_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$FACEDRIVE_ROOT/scripts/bootstrap.sh"

fuzz_seconds="${FACEDRIVE_FUZZ_SECONDS:-20}"
run_tests=1
run_fuzz=1
while (($# > 0)); do
    case "$1" in
    --fuzz-seconds) fuzz_seconds="$2"; shift 2 ;;
    --no-fuzz) run_fuzz=0; shift ;;
    --no-tests) run_tests=0; shift ;;
    *) echo "usage: scripts/sanitize.sh [--fuzz-seconds N] [--no-fuzz] [--no-tests]" >&2; exit 2 ;;
    esac
done

build_dir="$(facedrive_sanitize_build_dir)"
stopwatch() { date +%s; }

start=$(stopwatch)
facedrive_sanitize_build
echo "facedrive: sanitizer build took $(($(stopwatch) - start)) s" >&2

if ((run_tests)); then
    start=$(stopwatch)
    # The modules whose unit tests have run clean under the sanitizers so far. Left out until they do: track
    # and render (third-party leaks still to be classified: OpenCV's video back ends, Mesa), anatomy (its
    # solver tests take tens of minutes at -O1 with ASan) and app (it runs those through the CLI).
    (cd "$build_dir" && facedrive_sanitizer_env ctest --output-on-failure --timeout 900 -LE integration \
        -L '^(core|mpeg4|candide|head|aam|afm|interop|serve|detect|fuzz)$' --parallel "$(nproc)")
    echo "facedrive: unit tests under ASan+UBSan took $(($(stopwatch) - start)) s" >&2
fi

if ((run_fuzz)); then
    start=$(stopwatch)
    "$FACEDRIVE_ROOT/scripts/fuzz.sh" --seconds "$fuzz_seconds" --jobs "$(nproc)" --no-build
    echo "facedrive: short fuzz runs took $(($(stopwatch) - start)) s" >&2
fi
