#!/usr/bin/env bash
# The pose benchmark (docs/pose-benchmark.md): renders the Lee Perry-Smith and ICT heads through the pose
# sweeps (fixed seed) over a plain and a cluttered background, with and without an expression stream,
# trains a model on each clip's frontal-ish part and scores the sweep with the plain 2D fit and with the
# 2D+3D constraint. Writes OUT/<case>/{train.mp4,sweep.mp4,truth.json,model*.aam,report*.md,plot*.png}
# and OUT/summary.md. Usage: scripts/pose_benchmark.sh [OUT] (default build/pose-benchmark).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="${1:-$ROOT/build/pose-benchmark}"
FD="$ROOT/facedrive"
ASSETS="${FACEDRIVE_ASSETS:-$ROOT/../shared/assets}"
mkdir -p "$OUT"
summary="$OUT/summary.md"
: > "$summary"

run_case() { # name head background [face_model expression]
    local name=$1 head=$2 background=$3 face_model=${4:-} expression=${5:-}
    local dir="$OUT/$name"
    local extra=()
    [[ -n $face_model ]] && extra+=(--face-model "$face_model" --expression "$expression")
    "$FD" pose-clip "$head" --out "$dir" --background "$background" --seed 1 "${extra[@]}"
    for variant in plain augmented; do
        local flags=()
        [[ $variant == plain ]] && flags+=(--no-pose-augmentation)
        "$FD" train --video "$dir/train.mp4" --auto --frames 40 --out "$dir/model-$variant.aam" "${flags[@]}"
        for weight in 0 0.5; do
            local tag="$variant-w$weight"
            "$FD" pose-bench "$dir" --model "$dir/model-$variant.aam" --constraint-3d "$weight" \
                --report "$dir/report-$tag.md" --plot "$dir/plot-$tag.png" > /dev/null
            { echo "### $name: shape model $variant, constraint weight $weight"; echo; cat "$dir/report-$tag.md"; echo; } >> "$summary"
        done
    done
}

run_case lps-plain "$ROOT/data/heads/leeperrysmith.head.json" plain
run_case lps-cluttered "$ROOT/data/heads/leeperrysmith.head.json" cluttered
run_case ict-plain "$ROOT/data/heads/ict.head.json" plain
if [[ ${POSE_BENCHMARK_EXPRESSIONS:-1} == 1 ]]; then
    [[ -f "$OUT/ict.afm.glb" ]] || "$FD" build-head "$ROOT/data/heads/ict.head.json" --out "$OUT/ict.afm.glb"
    run_case ict-joy-cluttered "$ROOT/data/heads/ict.head.json" cluttered "$OUT/ict.afm.glb" "$ASSETS/fap/joy.fap"
fi
echo "wrote $summary"
