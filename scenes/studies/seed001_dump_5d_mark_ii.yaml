# Seed 001's dump survey reproduced (001_efaf270d7c458382.txt: GCPs in the cloud sigma x 0.07 m,
# y 0.08 m, z 0.02 m at about 1 cm GSD; the dump's volume 1.55 % from the terrestrial laser
# scan's): the terraced dump of scenes/seed001_dump.yaml flown as the seed flew its own
# (flights/seed001_5d_mark_ii.yaml: Canon 5D Mark II, about 50 m above the dump, 32 images),
# with the survey-grade realism profile (a DSLR's mechanical shutter; its lens self-calibrated:
# k1, k2), SfM on the autopilot's GPS positions as weak priors (3 / 6 m), then, as the seed did,
# a 7-parameter Helmert (Bursa-Wolf) transformation onto the RTK-surveyed control after SfM, and
# the volume of the dump above its toe plane. Of the 17 targets, 12 are control (the seed
# registered on its GCPs and compared 12 of them) and 5 check points. docs/realism.md has the
# numbers beside the seed's. About 20 minutes on 2 cores.
name: seed001_dump_5d_mark_ii
scene: ../seed001_dump.yaml
flight: ../../flights/seed001_5d_mark_ii.yaml
realism: survey_grade
simulation: render
reconstruction: {method: pitlab, features: sift, max_features: 4000, refine: [radial], prior_sigma_h_m: 3.0, prior_sigma_v_m: 6.0}
georeferencing: {method: helmert}
dense: {step_px: 2, partners: 2}   # each image matched with the neighbours on both sides: 45 % of the dump covered with one
dsm: {method: tin, max_edge_m: 30}   # bridge the dense cloud's holes (91 % of the dump's 12 cm cells covered; the largest hole 75 m^2)
volume: {truth: dump_above_toe, plane_z_m: 0.0, area: mask}
