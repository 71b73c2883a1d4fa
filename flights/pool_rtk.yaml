# A multirotor survey of the pool scene (scenes/pool.yaml) with an RTK drone: DJI FC6310S (seed
# 002's camera) at 30 m above the deck, 80 % forward and 70 % side overlap, rendered at a fifth of
# the sensor's resolution (1094 x 730 px, 4.1 cm/px instead of 0.8 cm/px) so that it renders in
# a few minutes on 2 cores.
name: pool_rtk
seed: 11
camera: {preset: dji_fc6310s, scale: 0.2}
plan:
  area: extent
  altitude_agl_m: 30.0
  forward_overlap: 0.8
  side_overlap: 0.7
  direction_deg: 0.0
  platform: multirotor
  speed_mps: 5.0
gnss: {mode: rtk}
attitude_sigma_deg: 0.05
gcp_survey: {sigma_h_m: 0.025, sigma_v_m: 0.05}
marking_sigma_px: 0.5
render: {antialias: 0.1}
effects: {distortion: false, exposure_s: 0.0005, vignetting: 0.1, noise_sigma: 1.5, jpeg_quality: 95}
start_utc: "2024-09-15T08:00:00Z"
