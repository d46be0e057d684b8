#!/usr/bin/env bash
# Shared by ./test.sh and ./facedrive: install missing Debian packages, then configure and build.
# Sourced, not executed; expects FACEDRIVE_ROOT to be set to the repository root.
set -euo pipefail

facedrive_install_deps()
{
    local missing=()
    local pkg
    while read -r pkg; do
        [[ -z "$pkg" || "$pkg" == \#* ]] && continue
        dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q 'install ok installed' || missing+=("$pkg")
    done < "$FACEDRIVE_ROOT/scripts/deps.txt"
    if ((${#missing[@]} > 0)); then
        echo "facedrive: installing missing Debian packages: ${missing[*]}" >&2
        local sudo=""
        [[ $(id -u) -ne 0 ]] && sudo="sudo"
        $sudo apt-get update -q >&2
        DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}" >&2
    fi
}

facedrive_ensure_npm()
{
    if ! command -v npm > /dev/null; then
        echo "facedrive: installing Node.js and npm (Debian)" >&2
        local sudo=""
        [[ $(id -u) -ne 0 ]] && sudo="sudo"
        DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q nodejs npm >&2 || true
    fi
    command -v npm > /dev/null
}

# npm ci in FOLDER when its node_modules lacks PACKAGE (lock files pin every version; no download URLs).
facedrive_npm_ci()
{
    local folder="$1" package="$2" what="$3"
    [[ -f "$FACEDRIVE_ROOT/$folder/node_modules/$package/package.json" ]] && return 0
    facedrive_ensure_npm || { echo "facedrive: warning: no npm; $what not installed" >&2; return 1; }
    echo "facedrive: installing $what (npm, $folder/)" >&2
    (cd "$FACEDRIVE_ROOT/$folder" && npm ci --no-audit --no-fund --loglevel=error >&2) ||
        { echo "facedrive: warning: could not install $what" >&2; return 1; }
}

# The web player's three.js (web/node_modules), which `facedrive serve` and `live --serve` serve.
facedrive_install_web_player()
{
    facedrive_npm_ci web three "three.js for the web player" || true
}

facedrive_install_node_tools()
{
    facedrive_install_web_player
    # The Khronos glTF-Validator checks every glTF file facedrive writes; puppeteer-core drives Debian's
    # chromium in the web player's browser tests.
    facedrive_npm_ci tools puppeteer-core "node test tools (gltf-validator, puppeteer-core, ws)" ||
        echo "facedrive: warning: glTF validation and browser tests will be skipped" >&2
}

facedrive_build()
{
    local build_dir="${FACEDRIVE_BUILD_DIR:-$FACEDRIVE_ROOT/build}" launcher=()
    if [[ ! -f "$build_dir/CMakeCache.txt" ]]; then
        # ccache, when a developer has it, makes a fresh clone's build reuse earlier objects; not required.
        command -v ccache > /dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
        cmake -S "$FACEDRIVE_ROOT" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" >&2 || return
    fi
    cmake --build "$build_dir" --parallel "$(nproc)" "$@" >&2 || return
}

# Like facedrive_build, but silent when the build succeeds; when it fails, the whole build log goes to
# stderr and the exit status is non-zero (the ./facedrive wrapper uses this so a successful rebuild does
# not clutter the command's output, while a broken one shows why).
facedrive_build_quietly()
{
    local log status=0
    log="$(mktemp "${TMPDIR:-/tmp}/facedrive-build.XXXXXX")"
    facedrive_build "$@" > "$log" 2>&1 || status=$?
    if ((status != 0)); then
        echo "facedrive: the build failed (exit $status); build log:" >&2
        cat "$log" >&2
    fi
    rm -f "$log"
    return "$status"
}

# The ASan+UBSan tree (scripts/sanitize.sh, scripts/fuzz.sh): clang at -O1 with the libFuzzer targets;
# ccache is used when installed. Builds the targets named (default: all).
facedrive_sanitize_build_dir()
{
    echo "${FACEDRIVE_SANITIZE_BUILD_DIR:-$FACEDRIVE_ROOT/build-sanitize}"
}

facedrive_sanitize_build()
{
    local build_dir launcher=()
    build_dir="$(facedrive_sanitize_build_dir)"
    if [[ ! -f "$build_dir/CMakeCache.txt" ]]; then
        command -v ccache > /dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
        CXX=clang++ cmake -S "$FACEDRIVE_ROOT" -B "$build_dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
            -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" -DFACEDRIVE_BUILD_FUZZERS=ON \
            -DFACEDRIVE_BUILD_BENCHMARKS=OFF "${launcher[@]}" >&2 || return
    fi
    cmake --build "$build_dir" --parallel "$(nproc)" "$@" >&2 || return
}

# Runs a command with the sanitizer options facedrive's tests use: abort on the first finding with a
# stack trace, detect leaks, and UBSan reports as errors (suppressions for third-party code in fuzz/).
facedrive_sanitizer_env()
{
    ASAN_OPTIONS="${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:check_initialization_order=1:strict_string_checks=1}" \
        UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}" \
        LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$FACEDRIVE_ROOT/fuzz/lsan.supp:print_suppressions=0}" \
        "$@"
}
