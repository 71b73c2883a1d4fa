# Seed 000's pool test reproduced (000_be59827f543a9206.txt: "the deviation is between 1 and 2 %"):
# the swimming pool flown as the seed flew its quarry (flights/seed000_fixed_wing.yaml: Canon
# S100 at 150 m on a fixed wing, DGPS positions, rendered at 7 cm GSD), with the survey-grade
# realism profile (its lens self-calibrated: k1, k2), reconstructed with the DGPS positions as
# weak priors (0.5 / 1 m), georeferenced by the RTK-surveyed targets in the bundle adjustment,
# gridded and the pool's volume below its deck estimated. docs/realism.md has the numbers beside
# the seed's.
name: seed000_pool_fixed_wing
scene: ../pool.yaml
flight: ../../flights/seed000_fixed_wing.yaml
realism: survey_grade
# 2 m targets: 28 px across at the render's 7 cm, as the seed's 1 m at its 3.5 cm (at 14 cm
# pixels 2 m targets were 14 px and only 3 of their observations passed the checkerboard test).
set: {scene.targets.size_m: 2.0}
simulation: render
reconstruction: {method: pitlab, features: sift, max_features: 4000, refine: [radial], prior_sigma_h_m: 0.5, prior_sigma_v_m: 1.0}
georeferencing: {method: gcp-ba, gnss_sigma_h_m: 0.5, gnss_sigma_v_m: 1.0}
dense: {step_px: 1}
dsm: {method: tin}
volume: {truth: pool_below_deck, plane: surveyed}   # against its own deck, as the seed measured
