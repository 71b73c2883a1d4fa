# The quick pool study with COLMAP's sparse reconstruction in place of pitlab's: the same flight
# (flights/pool_quick.yaml, 21 POV-Ray images at 8.2 cm GSD), COLMAP 3.8's model imported
# (pitlab import colmap), then pitlab's own georeferencing (GCPs in the bundle adjustment), dense
# matching, DSM and volume, and the same report: the difference between the two reports is the
# difference between the two reconstructions (pitlab compare). Make the model first:
#   pitlab study scenes/studies/pool_quick.yaml -o out/pool_quick
#   scripts/colmap-model out/pool_quick out/colmap_pool_quick
#   pitlab study scenes/studies/pool_quick_colmap.yaml -o out/pool_quick_colmap
#   pitlab compare out/pool_quick/report/report.json out/pool_quick_colmap/report/report.json -o out/cmp
# (copy out/pool_quick/flight/cache to out/pool_quick_colmap/flight/ first to skip rendering again).
name: pool_quick_colmap
scene: ../pool.yaml
flight: ../../flights/pool_quick.yaml
simulation: render
reconstruction: {method: colmap, model: ../../out/colmap_pool_quick/txt}
georeferencing: {method: gcp-ba, gnss_sigma_h_m: 0.025, gnss_sigma_v_m: 0.05}
dense: {step_px: 1}
dsm: {method: tin}
volume: {truth: pool_below_deck, plane_z_m: 0.0}
