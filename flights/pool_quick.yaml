# A quick flight over the pool for tests and first tries: the FC6310S at a tenth of its resolution
# (547 x 365 px), 30 m above the deck, 70 % / 60 % overlap: 21 images on 3 lines at 8.2 cm/px
# that render in under a minute on 2 cores. RTK positions; the 1 m targets image 12 px across.
name: pool_quick
seed: 5
camera: {preset: dji_fc6310s, scale: 0.1}
plan:
  area: extent
  altitude_agl_m: 30.0
  forward_overlap: 0.7
  side_overlap: 0.6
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
