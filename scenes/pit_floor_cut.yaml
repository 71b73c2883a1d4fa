# The epoch pair of the point-cloud estimator tests and benchmarks (docs/point_clouds.md): the
# terraced pit of open_pit.yaml without its ramp (6 benches of 10 m at 65 degrees, 8 m berms, a
# 90 m x 55 m elliptic floor), and a second epoch in which the whole floor is excavated 5 m deep
# (walls at 60 degrees, 3 m inside the toe): 67,180 m^3, about 14,000 m^2, 11 % of the 400 m x
# 320 m area the tests sample and 7.5 % of the 480 m x 390 m area of the benchmarks.
name: pit_floor_cut
seed: 3
anchor: {lat_deg: 39.13, lon_deg: 27.58, h_m: 250}
open_pit:
  outline: {shape: ellipse, semi_axis_x_m: 90, semi_axis_y_m: 55, sides: 28, rotation_deg: 20}
  extent_m: [-300, -260, 300, 260]
  ground: {amplitude_m: 3.0, wavelength_m: 220.0, apron_m: 25.0, grid_m: 10.0}
epochs:
  - name: floor_cut
    edits:
      - {type: cut, footprint: floor, inset_m: 3, depth_m: 5, wall_angle_deg: 60}
