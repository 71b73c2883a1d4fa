#!/usr/bin/env bash
# Dense matching, timed in one run on one finished rendered study (docs/benchmarks.md): pitlab
# densify as the study runs it (SGM pairs + multi-view fusion), without the fusion (--min-views 0:
# each matched pixel of the nearest paired image, the SGM cost alone) and matching at twice the
# resolution (--upsample 2); seconds per image and points per second for each, and the fusion's
# share of the time. COLMAP's dense stereo (patch_match_stereo) is tried on the same images with
# the study's own model exported to COLMAP: Debian's COLMAP 3.8 is built without CUDA and
# patch_match_stereo refuses to run ("requires CUDA"); the script records its answer.
#   bench/dense_vs_colmap.sh STUDY_DIR [BUILD_DIR] [WORK_DIR]    e.g. STUDY_DIR = out/pool (scripts/run-default)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
study=${1:?usage: bench/dense_vs_colmap.sh STUDY_DIR [BUILD_DIR] [WORK_DIR]}
build=${2:-$root/build}
work=${3:-$root/bench/results/dense_vs_colmap}
pitlab=$build/cli/pitlab
[ -x "$pitlab" ] || { echo "bench: no $pitlab (build first: scripts/build)" >&2; exit 2; }
[ -d "$study/georef/model" ] || { echo "bench: $study is not a finished rendered study (no georef/model)" >&2; exit 2; }
mkdir -p "$work"
work=$(cd "$work" && pwd)
images=$(grep -c '"path"' "$study/georef/model/reconstruction.json" || true)
row() {  # name, extra args
  local name=$1
  shift
  # Image paths in the model are relative to the study folder.
  (cd "$study" && "$pitlab" --log-level warn densify georef/model --step 2 "$@" -o "$work/$name" >"$work/$name.log")
  local s p
  s=$(grep -o '"seconds": *[0-9.e+-]*' "$work/$name/dense.json" | head -1 | sed 's/.*: *//')
  p=$(grep -o '"points": *[0-9]*' "$work/$name/dense.json" | head -1 | sed 's/.*: *//')
  echo "| $name | $p | $s | $(awk -v s="$s" -v n="$images" 'BEGIN { printf "%.3f", s / n }') | $(awk -v s="$s" -v p="$p" 'BEGIN { printf "%.0f", p / s }') |"
  eval "seconds_$name=$s"
}
{
  echo "study: $study ($images images); $(nproc) threads"
  echo "| run | points | seconds | s per image | points per second |"
  echo "|---|---|---|---|---|"
  row fused
  row pairs_only --min-views 0 --max-violations -1
  row upsample2 --upsample 2
  row partners2 --partners 2
  echo "fusion's share of the fused run: $(awk -v a="$seconds_fused" -v b="$seconds_pairs_only" 'BEGIN { printf "%.0f %%", 100 * (a - b) / a }')"
  if command -v colmap >/dev/null; then
    rm -rf "$work/colmap"
    colmap image_undistorter --image_path "$study/flight/images" --input_path "$study/georef/model/colmap" --output_path "$work/colmap" \
      >"$work/colmap_undistort.log" 2>&1 || true
    log=$(colmap patch_match_stereo --workspace_path "$work/colmap" 2>&1 || true)
    answer=$(echo "$log" | grep -m1 -i 'error\|cuda' || true)
    answer=${answer:-"ran (see $work/colmap)"}
    echo "COLMAP $(colmap -h 2>/dev/null | grep -o 'COLMAP [0-9.]*' | head -1 | cut -d' ' -f2) patch_match_stereo: $answer"
  else
    echo "COLMAP: not installed (scripts/install-deps --peers)"
  fi
} | tee "$work/summary.md"
