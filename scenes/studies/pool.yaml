# The default study (the README's main command): seed 000's swimming-pool reference test flown by
# an RTK multirotor (flights/pool_rtk.yaml: DJI FC6310S at 30 m, 80/70 % overlap, 40 images
# rendered by POV-Ray at a fifth of the sensor's resolution, 4.1 cm GSD), reconstructed by
# pitlab's SfM with the RTK positions as priors, georeferenced with the surveyed GCPs inside the
# bundle adjustment, gridded to a DSM and the pool's volume below its deck estimated. About
# 5-10 minutes on 2 cores the first time; seconds when re-run (stage manifests, render cache).
name: pool
scene: ../pool.yaml
flight: ../../flights/pool_rtk.yaml
simulation: render
reconstruction: {method: pitlab, features: sift, max_features: 4000, prior_sigma_h_m: 0.025, prior_sigma_v_m: 0.05}
georeferencing: {method: gcp-ba, gnss_sigma_h_m: 0.025, gnss_sigma_v_m: 0.05}
# PatchMatch (slanted planes: no sub-pixel bands on the sloping floor, the walls' points within a
# GSD), a plane every second pixel and a point at every pixel on them; the renders smoothed first
# (POV-Ray leaves the deck's sub-pixel granite aliased); the NCC windows weighted bilaterally
# (a window across the coping's edge matches the side its centre is on: the deck no longer
# spreads 10-20 cm over the basin). docs/reconstruction.md, "On the pool".
dense: {step_px: 1, matcher: patchmatch, pm_smoothing_px: 0.8, pm_bilateral_sigma: 12}
dsm: {method: tin}
volume: {truth: pool_below_deck, plane_z_m: 0.0, stable: outside_mask}   # the deck: its DSM - plane values measure the random and correlated error
