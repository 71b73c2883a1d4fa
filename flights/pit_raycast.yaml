# A survey of the terraced pit (scenes/pit_floor_cut.yaml) for the ray-cast studies: the DJI
# FC6310S at 120 m above the mean ground, 70 % / 60 % overlap, RTK, sampled at a tenth of the
# sensor's resolution (3.3 cm GSD at full resolution, 33 cm as sampled): about 130 images, no
# rendering (use --raycast or a raycast study).
name: pit_raycast
seed: 21
camera: {preset: dji_fc6310s, scale: 0.1}
plan:
  area: extent
  altitude_agl_m: 120.0
  forward_overlap: 0.7
  side_overlap: 0.6
  direction_deg: 0.0
  platform: multirotor
  speed_mps: 8.0
gnss: {mode: rtk}
attitude_sigma_deg: 0.05
gcp_survey: {sigma_h_m: 0.025, sigma_v_m: 0.05}
marking_sigma_px: 0.5
raycast: {spacing_px: 1.5, matching_sigma_px: 0.3, min_views: 2}
