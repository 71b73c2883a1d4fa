# The Monte Carlo check of the rendered path's stated uncertainties (issue 11): the quick pool
# study (21 rendered images at 8.2 cm GSD, SfM, GCP bundle adjustment, dense matching, DSM,
# volume) repeated 40 times, each with its own GNSS, GCP survey, marking and image-noise draws.
# The renders are shared through the sweep's cache (content-hashed), so a run costs its
# reconstruction only. The report's coverage section says how often the truth fell inside the
# volume's stated 95 % interval and inside each Helmert parameter's (1.96 sigma, as the
# adjustment states it; the truth is the similarity onto the true camera centres).
name: pool_quick_coverage
study: ../studies/pool_quick.yaml
axes:
  flight.plan.altitude_agl_m: [30]
repetitions: 40   # issue 26: >= 40 rendered runs for a coverage statement (docs/sweeps.md: 39 of 40, RMS 1.06)
seed: 11
