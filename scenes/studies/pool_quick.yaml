# The rendered pool study at a tenth of the sensor's resolution (flights/pool_quick.yaml: 21
# images, 8.2 cm GSD, under a minute to render on 2 cores): the whole render -> SfM -> GCP-BA ->
# dense -> DSM -> volume chain in about two minutes; the suite runs it (tests/cli/study_test.cpp).
name: pool_quick
scene: ../pool.yaml
flight: ../../flights/pool_quick.yaml
simulation: render
reconstruction: {method: pitlab, features: sift, max_features: 4000, prior_sigma_h_m: 0.025, prior_sigma_v_m: 0.05}
georeferencing: {method: gcp-ba, gnss_sigma_h_m: 0.025, gnss_sigma_v_m: 0.05}
dense: {step_px: 1}
dsm: {method: tin}
volume: {truth: pool_below_deck, plane_z_m: 0.0}
