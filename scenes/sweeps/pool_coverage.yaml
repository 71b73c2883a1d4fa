# The default pool study (scenes/studies/pool.yaml: 40 images rendered at 4.1 cm GSD, SfM with
# RTK priors, GCP bundle adjustment, PatchMatch with the bilateral NCC, TIN DSM, volume) repeated
# 8 times with independent GNSS, GCP survey, marking and image-noise draws (the renders shared
# through the sweep's cache): how much of the volume's error is the datum's draw and how much
# the surface's (docs/reconstruction.md). About 45 minutes on 2 cores.
name: pool_coverage
study: ../studies/pool.yaml
axes:
  flight.plan.altitude_agl_m: [30]
repetitions: 8
seed: 11
