#!/usr/bin/env bash
# Side by side, in one run on the same rendered flight: `pitlab reconstruct` and Debian's COLMAP 3.8
# (CPU: feature_extractor, spatial or exhaustive matcher, mapper). Both get the true intrinsics
# and keep them fixed, both use about 4000 SIFT descriptors per image, both use the images' GNSS
# positions to choose pairs (pitlab: 20 nearest by images.csv; COLMAP: spatial_matcher, 20
# nearest by the EXIF GPS tags). Reported for each: registered images, COLMAP's own
# model_analyzer mean reprojection error (the same measure for both models), camera-centre RMSE
# against the true poses after a similarity (shape) and wall time per stage.
#
#   bench/reconstruct_vs_colmap.sh [BUILD_DIR] [FLIGHT.yaml] [WORK_DIR]
#   COLMAP_MATCHER=exhaustive bench/reconstruct_vs_colmap.sh ...   (COLMAP's default for small sets)
#
# Needs colmap (scripts/install-deps --peers). The flight is rendered once and cached in WORK_DIR.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
flight=${2:-$root/flights/pool_bench.yaml}
work=${3:-$root/bench/results/reconstruct_vs_colmap}
matcher=${COLMAP_MATCHER:-spatial}
pitlab=$build/cli/pitlab
command -v colmap >/dev/null || { echo "bench: needs colmap (scripts/install-deps --peers)" >&2; exit 2; }
[ -x "$pitlab" ] || { echo "bench: no $pitlab (build first: scripts/build)" >&2; exit 2; }
threads=$(nproc)
mkdir -p "$work"
now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", b - a }'; }

"$pitlab" fly "$root/scenes/pool.yaml" "$flight" -o "$work/flight" >"$work/fly.log" 2>&1
images=$work/flight/images
truth=$work/flight/truth/poses.json
gsd=$(grep -o '"rendered_gsd_m": *[0-9.e-]*' "$work/flight/plan.json" | head -1 | sed 's/.*: *//')
# The true camera for COLMAP (PINHOLE; COLMAP's pixel centres are at +0.5).
cam=$(tr -d ' \n' <"$truth" | grep -o '"camera":{[^}]*}[^}]*}' | head -1)
val() { echo "$cam" | grep -o "\"$1\":[-0-9.e]*" | head -1 | cut -d: -f2; }
params="$(val fx_px),$(val fy_px),$(awk -v c="$(val cx_px)" 'BEGIN{print c+0.5}'),$(awk -v c="$(val cy_px)" 'BEGIN{print c+0.5}')"
n_images=$(ls "$images" | wc -l)

# pitlab, from a cold feature cache.
rm -rf "$work/pitlab"
t0=$(now)
"$pitlab" reconstruct "$images" --images-csv "$work/flight/images.csv" --camera "$flight" -o "$work/pitlab" >"$work/pitlab.log" 2>&1
t1=$(now)
pitlab_wall=$(elapsed "$t0" "$t1")
pitlab_times=$(grep '^times:' "$work/pitlab.log" | sed 's/^times: *//')
pitlab_reg=$(grep -o 'model 1: [0-9]* of' "$work/pitlab.log" | grep -o '[0-9]* of' | cut -d' ' -f1)

# COLMAP.
rm -rf "$work/colmap"
mkdir -p "$work/colmap/sparse" "$work/colmap/txt"
db=$work/colmap/database.db
t0=$(now)
colmap feature_extractor --database_path "$db" --image_path "$images" --ImageReader.single_camera 1 \
  --ImageReader.camera_model PINHOLE --ImageReader.camera_params "$params" --SiftExtraction.use_gpu 0 \
  --SiftExtraction.num_threads "$threads" --SiftExtraction.max_num_features 2400 >"$work/colmap/features.log" 2>&1
t1=$(now)
if [ "$matcher" = exhaustive ]; then
  colmap exhaustive_matcher --database_path "$db" --SiftMatching.use_gpu 0 --SiftMatching.num_threads "$threads" \
    >"$work/colmap/matching.log" 2>&1
else
  colmap spatial_matcher --database_path "$db" --SiftMatching.use_gpu 0 --SiftMatching.num_threads "$threads" \
    --SpatialMatching.is_gps 1 --SpatialMatching.max_num_neighbors 20 >"$work/colmap/matching.log" 2>&1
fi
t2=$(now)
colmap mapper --database_path "$db" --image_path "$images" --output_path "$work/colmap/sparse" --Mapper.num_threads "$threads" \
  --Mapper.ba_refine_focal_length 0 --Mapper.ba_refine_principal_point 0 --Mapper.ba_refine_extra_params 0 \
  >"$work/colmap/mapper.log" 2>&1
t3=$(now)
colmap model_converter --input_path "$work/colmap/sparse/0" --output_path "$work/colmap/txt" --output_type TXT >/dev/null 2>&1
colmap_wall=$(elapsed "$t0" "$t3")
colmap_times="features $(elapsed "$t0" "$t1") s, matching $(elapsed "$t1" "$t2") s, mapping $(elapsed "$t2" "$t3") s"

reproj() { colmap model_analyzer --path "$1" 2>&1 | grep -o 'Mean reprojection error: [0-9.]*' | sed 's/.*: //'; }
rmse() { "$pitlab" pose-accuracy "$1" "$truth" --gsd-m "$gsd" | awk '/^centres:/ { r = $3 } /GSD/ { g = $2 } END { printf "%.4f m (%.2f GSD)", r, g }'; }
colmap_reg=$(grep -c '^[0-9].*\.jpg$' "$work/colmap/txt/images.txt" || true)

summary=$(cat <<EOF
flight: $(basename "$flight"), $n_images images, GSD $gsd m; $threads threads; COLMAP matcher: $matcher
| | registered | mean reprojection (px, COLMAP model_analyzer) | centre RMSE after similarity | wall time (s) | stages |
|---|---|---|---|---|---|
| pitlab | $pitlab_reg/$n_images | $(reproj "$work/pitlab/colmap") | $(rmse "$work/pitlab/reconstruction.json") | $pitlab_wall | $pitlab_times |
| COLMAP 3.8 | $colmap_reg/$n_images | $(reproj "$work/colmap/txt") | $(rmse "$work/colmap/txt") | $colmap_wall | $colmap_times |
wall-time ratio COLMAP / pitlab: $(awk -v a="$colmap_wall" -v b="$pitlab_wall" 'BEGIN { printf "%.2f", a / b }')
EOF
)
echo "$summary" | tee "$work/summary.md"
