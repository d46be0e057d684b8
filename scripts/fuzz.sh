#!/usr/bin/env bash
# Fuzzes every reader listed in fuzz/CMakeLists.txt with libFuzzer under ASan+UBSan.
#   scripts/fuzz.sh --minutes N [--jobs J] [--only a,b] [--no-build]   a campaign, N minutes per target
#   scripts/fuzz.sh --seconds N ...                                    the short run ./test.sh makes
# Seeds are assembled at run time from the repository's test files, data/ and the shared assets
# ($FACEDRIVE_ASSETS) plus what facedrive_fuzz_seeds generates; the growing corpus, logs and any finding
# live in the sanitizer build folder (fuzz/corpus, fuzz/logs, fuzz/findings), never in the repository.
# Prints executions, coverage (cov) and features (ft) per target; exits non-zero on any finding (crash,
# leak, timeout, out-of-memory, UB), leaving the reproducer in fuzz/findings/<target>/.
set -euo pipefail
FACEDRIVE_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$FACEDRIVE_ROOT/scripts/bootstrap.sh"

seconds=""
jobs=1
only=""
build=1
usage() { echo "usage: scripts/fuzz.sh (--minutes N | --seconds N) [--jobs J] [--only a,b] [--no-build]" >&2; exit 2; }
while (($# > 0)); do
    case "$1" in
    --minutes) seconds=$(($2 * 60)); shift 2 ;;
    --seconds) seconds="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --only) only=",$2,"; shift 2 ;;
    --no-build) build=0; shift ;;
    *) usage ;;
    esac
done
[[ -n "$seconds" ]] || usage

build_dir="$(facedrive_sanitize_build_dir)"
if ((build)); then
    facedrive_sanitize_build --target facedrive_fuzzers
fi
list="$build_dir/fuzz/targets.txt"
[[ -f "$list" ]] || { echo "facedrive: $list is missing (is $build_dir a FACEDRIVE_BUILD_FUZZERS tree?)" >&2; exit 1; }
assets="${FACEDRIVE_ASSETS:-$FACEDRIVE_ROOT/../shared/assets}"
work="$build_dir/fuzz"
mkdir -p "$work/logs" "$work/findings"

# Generated seeds (binary formats), rewritten on every run.
rm -rf "$work/generated"
if [[ -x "$build_dir/bin/facedrive_fuzz_seeds" ]]; then
    facedrive_sanitizer_env "$build_dir/bin/facedrive_fuzz_seeds" "$work/generated"
else
    echo "facedrive: warning: facedrive_fuzz_seeds is not built; generated seeds left out" >&2
fi

# seeds NAME GLOBS: copies the seed files into $work/seeds/NAME (files over 1 MiB are left out: libFuzzer
# mutates small inputs far faster, and a large one tells it little more).
seeds()
{
    local name="$1" globs="$2" glob base file
    rm -rf "$work/seeds/$name"
    mkdir -p "$work/seeds/$name"
    IFS=',' read -r -a patterns <<< "$globs"
    for glob in "${patterns[@]}"; do
        case "$glob" in
        assets:*) base="$assets/" glob="${glob#assets:}" ;;
        generated:*) base="$work/generated/" glob="${glob#generated:}" ;;
        *) base="$FACEDRIVE_ROOT/" ;;
        esac
        for file in $base$glob; do
            [[ -f "$file" && $(stat -c %s "$file") -le 1048576 ]] || continue
            cp "$file" "$work/seeds/$name/$(basename "$file")"
        done
    done
}

# run_target NAME BINARY DICT: one bounded libFuzzer run; its summary line goes to $work/logs/NAME.summary.
run_target()
{
    local name="$1" binary="$2" dict="$3" log="$work/logs/$1.log" options=()
    mkdir -p "$work/corpus/$name" "$work/findings/$name"
    rm -f "$work/logs/$name.status"
    [[ -n "$dict" ]] && options+=("-dict=$dict")
    local status=0
    facedrive_sanitizer_env nice -n "${FACEDRIVE_FUZZ_NICE:-0}" "$binary" "${options[@]}" \
        -max_total_time="$seconds" -timeout=30 -rss_limit_mb=2560 -malloc_limit_mb=2048 -max_len=65536 \
        -print_final_stats=1 -artifact_prefix="$work/findings/$name/" \
        "$work/corpus/$name" "$work/seeds/$name" > "$log" 2>&1 || status=$?
    local execs cov ft corpus
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1 || true)
    cov=$({ grep -o 'cov: [0-9]*' "$log" || true; } | tail -1 | cut -d' ' -f2)
    ft=$({ grep -o 'ft: [0-9]*' "$log" || true; } | tail -1 | cut -d' ' -f2)
    corpus=$(find "$work/corpus/$name" -type f | wc -l)
    local verdict="ok"
    ((status == 0)) || verdict="FINDING (exit $status; see $log and $work/findings/$name/)"
    printf '%-18s %12s %8s %8s %8s  %s\n' "$name" "${execs:-?}" "${cov:-?}" "${ft:-?}" "$corpus" "$verdict" \
        > "$work/logs/$name.summary"
    echo "$status" > "$work/logs/$name.status"
}

# This run's list (its own file, so that two runs with different --only can share the build folder).
run_list="$(mktemp "$work/run.XXXXXX")"
trap 'rm -f "$run_list"' EXIT
names=()
while IFS='|' read -r name binary dict globs; do
    [[ -z "$name" || "$name" == \#* ]] && continue
    [[ -z "$only" || "$only" == *",$name,"* ]] || continue
    seeds "$name" "$globs"
    names+=("$name")
    printf '%s|%s|%s\n' "$name" "$binary" "$dict"
done < "$list" > "$run_list"

echo "facedrive: fuzzing ${#names[@]} target(s) for $seconds s each, $jobs at a time" >&2
pids=()
while IFS='|' read -r name binary dict; do
    run_target "$name" "$binary" "$dict" &
    pids+=($!)
    if ((${#pids[@]} >= jobs)); then
        wait "${pids[0]}" || true
        pids=("${pids[@]:1}")
    fi
done < "$run_list"
for pid in "${pids[@]}"; do
    wait "$pid" || true
done

printf '%-18s %12s %8s %8s %8s  %s\n' target executions cov ft corpus result >&2
failed=0
for name in "${names[@]}"; do
    cat "$work/logs/$name.summary" >&2
    [[ "$(cat "$work/logs/$name.status" 2> /dev/null)" == 0 ]] || failed=1
done
if ((failed)); then
    echo "facedrive: the fuzzers found a problem (reproducers in $work/findings/)" >&2
    exit 1
fi
