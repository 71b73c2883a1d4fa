# The benchmark flight of bench/reconstruct_vs_colmap.sh: the pool scene with the RTK DJI FC6310S
# (seed 002's camera) at 25 m above the deck, 80 % forward and 75 % side overlap, rendered at a
# quarter of the sensor's resolution (1368 x 912 px, 1.25 MP, 2.7 cm/px): 55 images, a realistic
# block for timing the reconstruction stages and comparing them with COLMAP.
name: pool_bench
seed: 11
camera: {preset: dji_fc6310s, scale: 0.25}
plan:
  area: extent
  altitude_agl_m: 25.0
  forward_overlap: 0.8
  side_overlap: 0.75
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
