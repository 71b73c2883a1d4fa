#!/usr/bin/env bash
# M3C2 by pitlab on the issue-8 pit pair (bench/pit_pair.hpp, registered, floor cut 5 m) beside
# CloudCompare's -C2C_DIST on the same two files in the same run, as the timing reference issue 9
# asks for: Debian's CloudCompare 2.11 has no qM3C2 plugin, so its cloud-to-cloud distance (one
# nearest-neighbour query per compared point, octree) stands in. Times exclude loading: pitlab's
# is the computation it reports in m3c2.json; CloudCompare's is its process time less that of
# loading the same two files.
#   bench/m3c2_vs_cloudcompare.sh BUILD_DIR [N ...]      (default N: 1000000)
# BUILD_DIR must be configured with -DPITLAB_BUILD_BENCH=ON; CloudCompare comes with
# scripts/install-deps --peers.
set -euo pipefail
build=${1:?usage: bench/m3c2_vs_cloudcompare.sh BUILD_DIR [N ...]}
shift
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(1000000)
cmake --build "$build" --target pitlab pit_pair_tool >/dev/null
tool=$build/bench/pit_pair_tool
work=${TMPDIR:-/tmp}/pitlab_m3c2_peers
export QT_QPA_PLATFORM=offscreen
now() { date +%s.%N; }
printf '%-10s %-10s %-28s %10s %14s\n' points core tool time_s per_s
for n in "${sizes[@]}"; do
  d=$work/$n
  rm -rf "$d"
  "$tool" make "$n" "$d" --registered
  # About 100,000 core points: one per cube of this size over the 480 m x 390 m area.
  spacing=1.4
  "$build/cli/pitlab" --log-level warn m3c2 "$d/ref.ply" "$d/mov.ply" --normal-scale 2 --projection-scale 2 --max-depth 6 \
    --core "subsample:${spacing}" -o "$d/m3c2.ply" >/dev/null
  core=$(grep -o '"core_points": [0-9]*' "$d/m3c2.json" | awk '{print $2}')
  t=$(grep -o '"time_s": [0-9.e+-]*' "$d/m3c2.json" | awk '{print $2}')
  printf '%-10s %-10s %-28s %10.2f %14.0f\n' "$n" "$core" pitlab-m3c2-D2-d2 "$t" "$(awk -v c="$core" -v t="$t" 'BEGIN{print c/t}')"
  if command -v CloudCompare >/dev/null; then
    t0=$(now); CloudCompare -SILENT -AUTO_SAVE OFF -O "$d/mov.ply" -O "$d/ref.ply" >/dev/null 2>&1; t1=$(now)
    CloudCompare -SILENT -AUTO_SAVE OFF -O "$d/mov.ply" -O "$d/ref.ply" -C2C_DIST >"$d/cc.log" 2>&1; t2=$(now)
    t=$(awk -v a="$t0" -v b="$t1" -v c="$t2" 'BEGIN{print (c-b)-(b-a)}')
    printf '%-10s %-10s %-28s %10.2f %14.0f\n' "$n" "$n" cloudcompare-c2c "$t" "$(awk -v c="$n" -v t="$t" 'BEGIN{print c/t}')"
  else
    echo "m3c2_vs_cloudcompare: CloudCompare not installed (scripts/install-deps --peers)" >&2
  fi
done
