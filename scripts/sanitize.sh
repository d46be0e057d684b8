#!/usr/bin/env bash
# The hardening run of ./test.sh (and so of CI): an AddressSanitizer + UndefinedBehaviorSanitizer build
# (clang, -O1, any finding aborts) of what it needs only: the libFuzzer targets and the unit tests of the
# modules below (not the CLI, benchmarks or renderer), then
#   1. those unit tests under the sanitizers (the tests named *Integration*, which read the large shared
#      assets, are left out, as are the few too slow under ASan, listed below),
#   2. a short bounded run of every fuzz target (scripts/fuzz.sh --seconds N).
# Exits non-zero on any failure or finding. Times each part on stderr.
#   scripts/sanitize.sh [--fuzz-seconds N] [--no-fuzz] [--no-tests]
# Environment: FACEDRIVE_SANITIZE_BUILD_DIR (default build-sanitize), FACEDRIVE_FUZZ_SECONDS (default 20),
# FACEDRIVE_FUZZ_NICE (niceness of the fuzzers and the sanitized tests, default 0).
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

# Every module that reads files, streams or messages, and those it stands on: core (.pts, JSON), mpeg4
# (.fap), candide (.wfm), detect, aam (.aam), video (the written video read back through FFmpeg), track
# (videos, image folders), head (OBJ/MTL, glTF, head JSON), afm (.afm.glb), anatomy (anatomy JSON), interop (Live Link CSV, VMC), serve (stream messages,
# HTTP). Left out: render, annotate and pipeline (no reader of their own; they combine the modules above) and app
# (its tests drive the CLI, whose readers are the modules above).
sanitized_modules=(core mpeg4 candide detect aam video track head afm anatomy interop serve)
# Tests left out under the sanitizers, too slow there (docs/fuzzing.md): the anatomy solver synthesises
# the targets of a head of ~7,500 skin vertices per test, minutes each at -O1 with ASan; the anatomy
# readers keep their tests (AnatomyConfig, TargetRealism) and the anatomy fuzz target. AnatomySharedHeads
# (the shared heads, 534 s for one of its tests under ASan) reads the shared assets like an integration test.
too_slow_under_asan='^(AnatomySynthesis|AnatomyDecoupling|AnatomyFaceModel|AnatomyRefinement|AnatomySharedHeads)\.'
left_out="Integration|$too_slow_under_asan"

targets=(facedrive_fuzzers)
for module in "${sanitized_modules[@]}"; do
    targets+=("facedrive_${module}_tests")
done
labels="^($(IFS='|'; echo "${sanitized_modules[*]}")|fuzz)\$"

start=$(stopwatch)
facedrive_sanitize_build --target "${targets[@]}"
echo "facedrive: sanitizer build took $(($(stopwatch) - start)) s" >&2

if ((run_tests)); then
    start=$(stopwatch)
    (cd "$build_dir" && facedrive_sanitizer_env nice -n "${FACEDRIVE_FUZZ_NICE:-0}" ctest --output-on-failure \
        --timeout 900 -L "$labels" -E "$left_out" --parallel "$(nproc)")
    echo "facedrive: unit tests under ASan+UBSan took $(($(stopwatch) - start)) s" >&2
fi

if ((run_fuzz)); then
    start=$(stopwatch)
    "$FACEDRIVE_ROOT/scripts/fuzz.sh" --seconds "$fuzz_seconds" --jobs "$(nproc)" --no-build
    echo "facedrive: short fuzz runs took $(($(stopwatch) - start)) s" >&2
fi
