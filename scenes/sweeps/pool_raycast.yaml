# A Monte Carlo sweep of the fast pool study (scenes/studies/pool_raycast.yaml): flying height x
# side overlap x GCP count, 4 repetitions each, with the error budget of the first configuration
# (the georeferencing draw and the matching noise switched off one at a time, then both). The
# ray-cast cloud is sampled every 2 pixels (a quarter of the study's points) to keep a run at a
# few seconds: 84 runs in about 5 minutes on 2 cores (docs/sweeps.md has the numbers).
name: pool_raycast_sweep
study: ../studies/pool_raycast.yaml
set: {flight.raycast.spacing_px: 2.0}
axes:
  flight.plan.altitude_agl_m: [20, 30, 45]
  flight.plan.side_overlap: [0.6, 0.8]
  scene.targets.count: [6, 8, 12]     # 3 of them check points: 3, 5 and 9 GCPs
repetitions: 4
seed: 1
budget:
  georeferencing: {flight.gcp_survey.sigma_h_m: 0, flight.gcp_survey.sigma_v_m: 0}
  matching: {flight.raycast.matching_sigma_px: 0}
