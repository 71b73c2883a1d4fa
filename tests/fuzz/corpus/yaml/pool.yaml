# The swimming-pool reference scene of seed 000_be59827f543a9206.txt: an empty pool whose volume
# is known exactly, surveyed like the paper's tape-measure test. Lengths in metres.
name: pool
seed: 1
# WGS84 origin of the local ENU frame: the deck level at the pool centre (an arbitrary mid-latitude site).
anchor: {lat_deg: 47.4979, lon_deg: 19.0402, h_m: 110.0}
pool:
  length_m: 25.0
  width_m: 12.5
  shallow_depth_m: 1.2
  deep_depth_m: 2.0
  deck_width_m: 5.0
  coping_width_m: 0.3
targets:
  layout: perimeter     # along the middle of the deck
  count: 8
  check_count: 3
  size_m: 1.0
sun: {azimuth_deg: 135.0, elevation_deg: 50.0}
dsm_resolution_m: 0.1
