#!/usr/bin/env bash
# Installs what is missing, builds everything and runs every test, then the hardening run: the unit tests
# under AddressSanitizer + UndefinedBehaviorSanitizer and a short bounded run of every fuzz target
# (scripts/sanitize.sh) when FACEDRIVE_SANITIZERS=1. Exits non-zero on any failure or sanitizer/fuzzer
# finding. Each part's time goes to stderr.
set -euo pipefail
FACEDRIVE_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source "$FACEDRIVE_ROOT/scripts/bootstrap.sh"
facedrive_install_deps
facedrive_install_node_tools
start=$(date +%s)
facedrive_build
echo "facedrive: build took $(($(date +%s) - start)) s" >&2
start=$(date +%s)
(cd "${FACEDRIVE_BUILD_DIR:-$FACEDRIVE_ROOT/build}" && ctest --output-on-failure --timeout 900 "$@")
echo "facedrive: tests took $(($(date +%s) - start)) s" >&2
if [[ "${FACEDRIVE_SANITIZERS:-0}" == 1 ]]; then
    "$FACEDRIVE_ROOT/scripts/sanitize.sh"
else
    echo "facedrive: sanitizer build and short fuzz runs left out (FACEDRIVE_SANITIZERS=1 runs them:" \
        "scripts/sanitize.sh; not yet clean on every module, docs/fuzzing.md)" >&2
fi
