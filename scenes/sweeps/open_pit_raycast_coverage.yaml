# The Monte Carlo check of the two-epoch pit's stated uncertainties (issues 11 and 26): the fast
# open-pit study (scenes/studies/open_pit_two_epochs_raycast.yaml) cut to the test's size (flown
# at 240 m over a 400 m x 360 m extent, 1 m DSM cells, M3C2 at D = 4 m, d = 3 m on a 3 m grid),
# 100 repetitions for each of two GCP survey accuracies: 200 runs, issue 26's count for a
# coverage statement. The report's coverage section says how often the truth fell inside the
# volume's stated 95 % interval, ICP's six parameters' and each M3C2 interval, core point by
# core point. About 25 s a run on 2 cores, some 90 minutes in all: run it in pieces (it
# resumes). All 200 are measured in docs/sweeps.md (volume 187 of 197 inside, RMS 0.96).
name: open_pit_raycast_coverage
study: ../studies/open_pit_two_epochs_raycast.yaml
set:
  flight.plan.altitude_agl_m: 240
  scene.open_pit.extent_m: [-200, -180, 200, 180]
  dsm.resolution_m: 1.0
  m3c2.normal_scale_m: 4.0
  m3c2.projection_scale_m: 3.0
  m3c2.core_spacing_m: 3.0
axes:
  flight.gcp_survey.sigma_v_m: [0.02, 0.05]
repetitions: 100
seed: 2
seeds: independent   # the coverage check needs independent draws in every run
