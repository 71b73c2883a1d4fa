# A terraced open pit (seed 000_be59827f543a9206.txt's quarry; seed 002_3ed566cfbf11e0e8.txt's
# lignite mine has benches of similar size). Lengths in metres, angles in degrees.
name: open_pit
seed: 7
# A real mining latitude (western Anatolia), ellipsoidal height of the crest plane.
anchor: {lat_deg: 39.13, lon_deg: 27.58, h_m: 250.0}
open_pit:
  outline: {shape: ellipse, semi_axis_x_m: 90.0, semi_axis_y_m: 55.0, sides: 28, rotation_deg: 20.0}
  benches: 6
  bench_height_m: 10.0
  face_angle_deg: 65.0
  berm_width_m: 8.0
  extent_m: [-400.0, -350.0, 400.0, 350.0]
  # A 15 m haul road at 10 % leaving the crest on the south-south-east side and spiralling down
  # clockwise (about 600 m long, most of a turn round the pit).
  ramp: {width_m: 15.0, grade_percent: 10.0, start_azimuth_deg: 160.0, descent: clockwise}
  ground: {amplitude_m: 3.0, wavelength_m: 220.0, apron_m: 25.0, grid_m: 10.0}
targets:
  layout: perimeter+centre   # around the crest, plus one on the pit floor
  count: 10
  check_count: 4
  size_m: 1.0
sun: {utc: "2024-09-15T08:00:00Z"}   # mid-morning local time; computed at the anchor (scenes/sun.hpp)
dsm_resolution_m: 0.5
# Later survey epochs, cumulative. Footprints are rectangles on the pit floor (ENU metres), here
# along the floor's axes (rotated 20 degrees like the outline).
epochs:
  - name: epoch_1
    edits:
      - {type: cut, centre_m: [-47.0, -17.1], size_m: [30.0, 20.0], rotation_deg: 20.0, depth_m: 5.0, wall_angle_deg: 60.0}
      - {type: spoil_heap, centre_m: [42.3, 15.4], size_m: [25.0, 18.0], rotation_deg: 20.0, height_m: 5.0, repose_angle_deg: 35.0}
  - name: epoch_2
    edits:
      # A block at the toe of the north-west faces, with 60-degree scarps, slides 3.5 m towards the
      # pit centre (seed 002: 3.3-4.0 m; its ratios of 0.7 and above need faces steeper than 44 degrees).
      - {type: landslide, centre_m: [-12.0, 32.9], size_m: [16.0, 10.0], rotation_deg: 20.0, height_m: 3.0,
         repose_angle_deg: 60.0, displacement_m: [1.2, -3.29]}
      # Benches 4 and 5 are cut back 2.5 m along the faces looking east-south-east, where the ramp
      # runs above them (the outline has 13-degree corners, so the cut ends taper along the
      # neighbouring faces).
      - {type: bench_cut, benches: [4, 5], azimuth_from_deg: 90.0, azimuth_to_deg: 150.0, depth_m: 2.5}
