#!/usr/bin/env bash
# Installs what is missing, builds everything and runs every test, then the hardening run: the unit tests
# under AddressSanitizer + UndefinedBehaviorSanitizer and a short bounded run of every fuzz target
# (scripts/sanitize.sh; FACEDRIVE_SKIP_SANITIZERS=1 leaves it out of a quick local run, CI always runs it).
# Exits non-zero on any failure or sanitizer/fuzzer finding. Each part's time goes to stderr.
set -euo pipefail
FACEDRIVE_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source "$FACEDRIVE_ROOT/scripts/bootstrap.sh"
test_sh_start=$(date +%s)
facedrive_install_deps
facedrive_install_node_tools
start=$(date +%s)
facedrive_build
echo "facedrive: build took $(($(date +%s) - start)) s" >&2
start=$(date +%s)
(cd "${FACEDRIVE_BUILD_DIR:-$FACEDRIVE_ROOT/build}" && ctest --output-on-failure --timeout 900 "$@")
echo "facedrive: tests took $(($(date +%s) - start)) s" >&2
if [[ "${FACEDRIVE_SKIP_SANITIZERS:-0}" == 1 ]]; then
    echo "facedrive: sanitizer build and short fuzz runs skipped (FACEDRIVE_SKIP_SANITIZERS=1; CI never sets it)" >&2
else
    "$FACEDRIVE_ROOT/scripts/sanitize.sh"
fi
echo "facedrive: ./test.sh took $(($(date +%s) - test_sh_start)) s in all" >&2
