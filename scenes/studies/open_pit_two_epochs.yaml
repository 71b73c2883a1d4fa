# The rendered two-epoch study of the open pit (scenes/open_pit.yaml, seed 002's situation): the
# pit is flown twice by flights/pit_rtk.yaml (FC6310S at 100 m, a cross-hatch of 20-degree
# obliques, 70/60 % overlap, 173 images at 18 cm GSD rendered by POV-Ray), the second time after
# epoch_2, which holds all the scene's edits since the first survey: a 5 m cut and a 5 m spoil
# heap on the floor, a landslide block sliding 3.5 m, benches 4-5 cut back 2.5 m. Each flight is
# reconstructed, georeferenced (GCP-BA with its own GCP survey draw) and densified on its own by
# PatchMatch (its slanted planes hold the 65-degree faces); trimmed ICP aligns the later cloud on
# the ground the epoch left unchanged (the scene's map of the works, as a surveyor knows where the
# pit was worked) for the DEM of difference inside the crest, gridded with the TIN's default
# longest edge. The volume's error is measured on that unchanged ground, whose mean difference is
# taken off as the co-registration's vertical step (Nuth & Kaab 2011). M3C2 compares the two
# georeferenced clouds as seed 002 does, with the external test from each epoch's check points.
# The fast variant is open_pit_two_epochs_raycast.yaml. About 39 minutes on 2 cores (docs/studies.md:
# -0.11 %).
name: open_pit_two_epochs
scene: ../open_pit.yaml
flight: ../../flights/pit_rtk.yaml
set: {scene.targets.size_m: 2.0}   # 2 m targets: 11 pixels across at the crest, 7 on the floor
simulation: render
epoch: epoch_2
reconstruction: {method: pitlab, features: sift, max_features: 4000, prior_sigma_h_m: 0.025, prior_sigma_v_m: 0.05}
georeferencing: {method: gcp-ba, gnss_sigma_h_m: 0.025, gnss_sigma_v_m: 0.05}
dense: {step_px: 2, matcher: patchmatch, pm_smoothing_px: 0.8}   # renders smoothed first: POV-Ray's sub-pixel texture is aliased
cloud: {clip: extent, outliers: {neighbours: 8, n_sigma: 3}}
dsm: {method: tin}
icp: {stable: unchanged}
volume: {area: mask, stable: unchanged, correct_bias: true}
m3c2:
  normal_scale_m: 3.0
  projection_scale_m: 2.0
  max_depth_m: 6.0
  core_spacing_m: 2.0
  external: {rtk_sigma_xy_m: 0.03, rtk_sigma_z_m: 0.05, alpha: 0.05}
