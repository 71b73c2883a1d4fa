# A stepped rock face cut by three joint sets (seed 003_a8feef27fab69d1b.txt: the Canadian
# Wollastonite Mine trench at Seeley's Bay, Ontario; walls 7-8 m high; joint sets 329/85, 183/8 and
# 32/78 as strike/dip). Lengths in metres, angles in degrees.
name: rock_face
seed: 11
anchor: {lat_deg: 44.49, lon_deg: -76.23, h_m: 100.0}
rock_face:
  length_m: 30.0
  height_m: 8.0
  facing_azimuth_deg: 90.0   # the trench's west wall, facing east
  face_dip_deg: 80.0
  floor_depth_m: 6.0
  top_depth_m: 6.0
  cell_m: 1.6
  relief_m: 0.6
  grid_m: 0.1
  joint_sets:
    - {strike_deg: 329.0, dip_deg: 85.0}
    - {strike_deg: 183.0, dip_deg: 8.0}
    - {strike_deg: 32.0, dip_deg: 78.0}
targets:
  layout: random
  count: 6
  check_count: 2
  size_m: 0.5
  min_spacing_m: 3.0
sun: {azimuth_deg: 120.0, elevation_deg: 40.0}
dsm_resolution_m: 0.05
