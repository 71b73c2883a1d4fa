# The Monte Carlo check of the pool volume's stated uncertainty (issue 11): one configuration of
# the fast pool study (every 2nd pixel, as scenes/sweeps/pool_raycast.yaml samples) repeated 40
# times, each with its own georeferencing draw and matching noise. The report's coverage section
# says how often the truth fell inside volume +- 1.96 sigma, sigma being the control's stated
# datum sigma over the area. About 2 minutes on 2 cores.
name: pool_raycast_coverage
study: ../studies/pool_raycast.yaml
set: {flight.raycast.spacing_px: 2.0}
axes:
  flight.plan.altitude_agl_m: [30]
repetitions: 40
seed: 4
