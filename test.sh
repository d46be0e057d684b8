#!/usr/bin/env bash
# Installs what is missing, builds everything and runs every test. Exits non-zero on any failure.
set -euo pipefail
FACEDRIVE_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source "$FACEDRIVE_ROOT/scripts/bootstrap.sh"
facedrive_install_deps
facedrive_install_node_tools
facedrive_build
cd "${FACEDRIVE_BUILD_DIR:-$FACEDRIVE_ROOT/build}"
ctest --output-on-failure --timeout 900 "$@"
