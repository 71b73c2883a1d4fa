# Seed 002's flight altitudes (002_3ed566cfbf11e0e8.txt, Table 1: 168-245 m): the seed-002 study
# at the lowest and the highest, one draw each (the seed has one flight per epoch). The check-point
# RMSE per axis in cm and in GSD are the figures to set beside the seed's Table 2. About 45 minutes
# on 2 cores (82 and 48 images of 1368 x 912 px to render; measured 46 minutes, part of it beside
# a test run).
name: seed002_altitudes
study: ../studies/seed002_pit_fc6310s.yaml
axes:
  flight.plan.altitude_agl_m: [168, 245]
repetitions: 1
seed: 2
metrics: [check.rmse_x_m, check.rmse_y_m, check.rmse_v_m, check.rmse_h_gsd, check.rmse_v_gsd, dsm.error.nmad_m, gsd_m]
