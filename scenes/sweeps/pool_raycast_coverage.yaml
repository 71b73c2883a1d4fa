# The Monte Carlo check of the pool volume's stated uncertainty (issues 11 and 26): one
# configuration of the fast pool study (every 2nd pixel, as scenes/sweeps/pool_raycast.yaml
# samples) repeated 200 times, each with its own georeferencing draw and matching noise: enough
# runs for a Wilson interval of about +-3 points at 95 %. The report's coverage section says how
# often the truth fell inside volume +- 1.96 sigma, sigma the stated total (here the control's
# datum sigma over the area: the study measures no stable ground). About 10 minutes on 2 cores.
name: pool_raycast_coverage
study: ../studies/pool_raycast.yaml
set: {flight.raycast.spacing_px: 2.0}
axes:
  flight.plan.altitude_agl_m: [30]
repetitions: 200
seed: 4
