#!/usr/bin/env bash
# ICP on the issue-8 pit pair (bench/pit_pair.hpp: 3 cm noise, 7.5 % of the area excavated and
# left in, 1.2 degrees + 2.2 m misregistration) by pitlab, PCL, Open3D and CloudCompare, in one run:
# time and transform error side by side, and each peer's time as a ratio to pitlab's; then the 2.5D
# volume of the aligned pair by pitlab and by CloudCompare's -VOLUME against the known excavation.
#   bench/icp_vs_peers.sh BUILD_DIR [N ...]      (default N: 200000 1000000 2000000)
# BUILD_DIR must be configured with -DPITLAB_BUILD_BENCH=ON; the peers need
# scripts/install-deps --peers. Times are of the registration alone (after loading), except
# CloudCompare's, which is its process time less that of loading the same two files.
set -euo pipefail
build=${1:?usage: bench/icp_vs_peers.sh BUILD_DIR [N ...]}
shift
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(200000 1000000 2000000)
cmake --build "$build" --target pitlab pit_pair_tool >/dev/null
cmake --build "$build" --target pcl_icp open3d_icp >/dev/null 2>&1 || echo "icp_vs_peers: PCL or Open3D missing (scripts/install-deps --peers)" >&2
tool=$build/bench/pit_pair_tool
work=${TMPDIR:-/tmp}/pitlab_icp_peers
export QT_QPA_PLATFORM=offscreen
now() { date +%s.%N; }
printf '%-10s %-22s %10s %12s %12s %12s %10s\n' points tool time_s rot_err_deg centre_err_m corner_err_m ratio
vols=()
for n in "${sizes[@]}"; do
  d=$work/$n
  rm -rf "$d"
  "$tool" make "$n" "$d"
  "$build/cli/pitlab" --log-level warn icp "$d/ref.ply" "$d/mov.ply" -o "$d/pitlab" >/dev/null
  t_pitlab=$(grep -o '"time_s": [0-9.e+-]*' "$d/pitlab/icp.json" | awk '{print $2}')
  row() { printf '%-10s %-22s %10.2f %12s %12s %12s %10.1f\n' "$n" "$1" "$2" $3 "$(awk -v a="$2" -v b="$t_pitlab" 'BEGIN{print a/b}')"; }
  row pitlab "$t_pitlab" "$("$tool" error "$d/pitlab/icp.json")"
  "$build/cli/pitlab" --log-level warn icp "$d/ref.ply" "$d/mov.ply" -o "$d/pitlab20" --sample-fraction 0.2 >/dev/null
  row pitlab-20pct "$(grep -o '"time_s": [0-9.e+-]*' "$d/pitlab20/icp.json" | awk '{print $2}')" "$("$tool" error "$d/pitlab20/icp.json")"
  if [ -x "$build/bench/peers/pcl_icp" ]; then
    t=$("$build/bench/peers/pcl_icp" "$d/ref.ply" "$d/mov.ply" "$d/pcl.txt" | awk '{print $2}')
    row pcl-p2plane-trim80 "$t" "$("$tool" error "$d/pcl.txt")"
  fi
  if [ -x "$build/bench/peers/open3d_icp" ]; then
    t=$("$build/bench/peers/open3d_icp" "$d/ref.ply" "$d/mov.ply" "$d/open3d.txt" | awk '{print $2}')
    row open3d-p2plane-tukey "$t" "$("$tool" error "$d/open3d.txt")"
  fi
  if command -v CloudCompare >/dev/null; then
    t0=$(now); CloudCompare -SILENT -AUTO_SAVE OFF -O "$d/mov.ply" -O "$d/ref.ply" >/dev/null 2>&1; t1=$(now)
    CloudCompare -SILENT -AUTO_SAVE OFF -O "$d/mov.ply" -O "$d/ref.ply" -ICP -OVERLAP 90 -RANDOM_SAMPLING_LIMIT 200000 \
      -MIN_ERROR_DIFF 1e-8 -ITER 100 >"$d/cc.log" 2>&1; t2=$(now)
    m=$(ls -t "$d"/*REGISTRATION_MATRIX*.txt 2>/dev/null | head -1 || true)
    t=$(awk -v a="$t0" -v b="$t1" -v c="$t2" 'BEGIN{print (c-b)-(b-a)}')
    if [ -n "$m" ]; then row cloudcompare-ov90 "$t" "$("$tool" error "$m")"; else echo "$n cloudcompare: no registration matrix (see $d/cc.log)"; fi
  fi
  # 2.5D volume of the pitlab-aligned pair over the whole area (the unchanged ground nets to zero):
  # pitlab's TIN at 0.1 m against CloudCompare's -VOLUME on a grid of about 3 points per cell
  # (it leaves empty cells out).
  t0=$(now); "$build/cli/pitlab" --log-level warn volume --before "$d/ref.ply" --after "$d/pitlab/aligned.ply" --res 0.1 -o "$d/vol" >/dev/null; t1=$(now)
  vols+=("$(printf '%-10s %-22s %10.2f %14s %9s' "$n" pitlab-tin-0.1m "$(awk -v a="$t0" -v b="$t1" 'BEGIN{print b-a}')" $("$tool" volume "$d/vol/volume.json"))")
  if command -v CloudCompare >/dev/null; then
    step=$(awk -v n="$n" 'BEGIN{printf "%.2f", sqrt(3 * 480 * 390 / n)}')
    rm -f "$d"/pitlab/VolumeCalculationReport_*.txt
    t0=$(now); CloudCompare -SILENT -AUTO_SAVE OFF -O "$d/ref.ply" -O "$d/pitlab/aligned.ply" -VOLUME -GRID_STEP "$step" -GROUND_IS_FIRST >"$d/cc_vol.log" 2>&1; t1=$(now)
    r=$(ls "$d"/pitlab/VolumeCalculationReport_*.txt | head -1)
    vols+=("$(printf '%-10s %-22s %10.2f %14s %9s' "$n" "cloudcompare-${step}m" "$(awk -v a="$t0" -v b="$t1" 'BEGIN{print b-a}')" $("$tool" volume "$r"))")
  fi
done
echo
printf '%-10s %-22s %10s %14s %9s\n' points volume time_s net_m3 error_pct
printf '%s\n' "${vols[@]}"
