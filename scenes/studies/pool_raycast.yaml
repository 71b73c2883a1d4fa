# The fast variant of the pool study (seed 000's reference test): no rendering, no reconstruction.
# The ray-cast sampler (sim/raycast.hpp) samples the true surface from the quick flight's cameras
# with the photogrammetric error model and a georeferencing error drawn from the GCP survey; the
# DSM and the volume below the deck follow. About 10 s on 2 cores; CI gates it
# (gates_pool_raycast.yaml).
name: pool_raycast
seed: 5
scene: ../pool.yaml
flight: ../../flights/pool_quick.yaml
set:
  flight.raycast.spacing_px: 1.0
simulation: raycast
# The ray-cast error model has no blunders: no outlier filter (it would only thin the walls).
cloud: {clip: extent, outliers: none}
dsm: {method: tin}
volume: {truth: pool_below_deck, plane_z_m: 0.0}
gates: gates_pool_raycast.yaml
