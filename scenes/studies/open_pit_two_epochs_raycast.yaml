# The fast two-epoch study of the open pit (scenes/open_pit.yaml, seed 002's situation): the pit is
# flown twice by flights/pit_raycast.yaml over its crest, the second time after epoch_2, which
# holds all the scene's edits since the first survey: a 5 m cut and a 5 m spoil heap on the floor
# (epoch_1), a landslide block sliding 3.5 m and benches 4-5 cut back 2.5 m (epoch_2). Each flight
# carries its own noise and georeferencing draw. ICP aligns the later epoch for the DEM of
# difference on the ground the epoch left unchanged (the scene's map of the works, as a surveyor
# knows where the pit was worked: change ICP pairs with biases the alignment by more than its
# sigma); the DoD's error is measured on that ground and its mean offset taken off (Nuth & Kaab
# 2011); M3C2 compares the two georeferenced clouds as seed 002 does (no fine registration),
# with the external test from each epoch's check points and the horizontal-change ratio.
name: open_pit_two_epochs_raycast
scene: ../open_pit.yaml
flight: ../../flights/pit_raycast.yaml
set: {flight.plan.area: mask}
simulation: raycast
epoch: epoch_2
cloud: {clip: extent, outliers: none}
dsm: {method: tin}
icp: {stable: unchanged}
volume: {area: mask, stable: unchanged, correct_bias: true}
m3c2:
  normal_scale_m: 3.0
  projection_scale_m: 2.0
  max_depth_m: 6.0
  core_spacing_m: 2.0
  external: {rtk_sigma_xy_m: 0.03, rtk_sigma_z_m: 0.05, alpha: 0.05}
