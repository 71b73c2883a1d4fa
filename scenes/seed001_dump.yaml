# A terraced detritus dump (seed 001_efaf270d7c458382.txt: the new dump at Zijin Mine, Fujian,
# "100 x 100 m with complex topography and large elevation difference", under accumulation in
# July 2013). Two 10 m lifts of tipped rock at its angle of repose with a 6 m berm between them,
# on gently undulating ground: 110 m x 100 m at the toe, a 45 m x 35 m plateau 20 m up. The seed
# gives no lift geometry; 10 m lifts at 37 degrees are the usual for end-tipped waste rock.
# Lengths in metres, angles in degrees.
name: seed001_dump
seed: 13
anchor: {lat_deg: 25.19, lon_deg: 116.41, h_m: 400.0}   # Zijin Mine, Shanghang, Fujian
dump:
  outline: {shape: ellipse, semi_axis_x_m: 55.0, semi_axis_y_m: 50.0, sides: 20, rotation_deg: 15.0}
  lifts: 2
  lift_height_m: 10.0
  face_angle_deg: 37.0
  berm_width_m: 6.0
  extent_m: [-75.0, -70.0, 75.0, 70.0]
  ground: {amplitude_m: 2.0, wavelength_m: 120.0, apron_m: 15.0, grid_m: 5.0}
# The seed's 17 cross targets "approximately evenly distributed over the site": a grid over the
# site, on the flat ground round the dump, its berm and its plateau. The seed registered its cloud
# on the GCPs and compared 12 of them ("12 control points are participated"): here 12 control
# points and 5 check points spread through the grid (12 checks would leave 5 control points on
# one diagonal, a tilt the Helmert fit cannot fix: 34 cm at the far checks).
targets: {layout: grid, count: 17, check_count: 5, size_m: 0.6}
sun: {utc: "2013-07-08T02:00:00Z"}   # 10:00 China Standard Time on the seed's flight day
dsm_resolution_m: 0.1
