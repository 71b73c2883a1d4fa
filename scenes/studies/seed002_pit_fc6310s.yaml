# Seed 002's photogrammetric epochs reproduced (002_3ed566cfbf11e0e8.txt, Tables 1 and 2: check
# point RMSE X 0.7-3.2 cm, Y 0.3-2.7 cm, Z 1.7-5.2 cm at 5.3-6.8 cm GSD, from 5-14 GCPs and 3-15
# independent check points per epoch): the terraced pit flown as the seed flew its mine
# (flights/seed002_fc6310s.yaml: FC6310S at 208 m, 80 / 70 %, the Phantom's own GNSS), with the
# survey-grade realism profile (the Phantom 4 Pro has a mechanical shutter; its lens
# self-calibrated: k1, k2), 8 RTK control points in the bundle adjustment as Photoscan uses
# them, 8 independent check points, the camera positions as weak priors (3 / 6 m). The sweep
# scenes/sweeps/seed002_altitudes.yaml flies it at the seed's lowest and highest altitudes.
# docs/realism.md has the numbers beside the seed's. About 25 minutes on 2 cores (rendering 63 images
# of 1368 x 912 px).
name: seed002_pit_fc6310s
scene: ../open_pit.yaml
flight: ../../flights/seed002_fc6310s.yaml
realism: survey_grade
# 16 targets, 15 round the crest and one on the floor: 8 control, 8 check (the seed's epochs: 5-14
# / 3-15; more round the crest land on the haul ramp). 3 m targets are 13 px at the render's
# 22.8 cm, as a 0.8 m target at the seed's 5.7 cm.
set: {scene.targets.count: 16, scene.targets.check_count: 8, scene.targets.size_m: 3.0}
simulation: render
reconstruction: {method: pitlab, features: sift, max_features: 4000, refine: [radial], prior_sigma_h_m: 3.0, prior_sigma_v_m: 6.0}
georeferencing: {method: gcp-ba, gnss_sigma_h_m: 3.0, gnss_sigma_v_m: 6.0}
dense: {step_px: 2}
cloud: {clip: extent, outliers: {neighbours: 8, n_sigma: 3}}
dsm: {method: tin, max_edge_m: 20}
