# A rendered RTK survey of the terraced pit (scenes/open_pit.yaml) for the rendered two-epoch
# study: the DJI FC6310S at 100 m above the crest, flown as a cross-hatch (north-south lines,
# then east-west lines) with the camera tilted 20 degrees forward, 60 % forward and 50 % side
# overlap over the crest outline (the volume mask): 112 images rendered by POV-Ray at 15 % of the
# sensor's resolution (820 x 547 px: 18 cm GSD at the crest, 29 cm on the floor 60 m lower).
# Why a cross-hatch of obliques: the pit's 65-degree bench faces are seen by too few nadir views
# (the nadir grid of 70/60 %, 87 images, left 7-10 % of the crest without data in an epoch, where
# much of the change is); four viewing directions see every face (docs/reconstruction.md, "Where
# the pit's holes are"). 60/50 % instead of 70/60 % keeps the two-epoch study inside 45 minutes
# on 2 cores (173 images took 71 minutes while other work ran). At these pixels the pit's centimetre grain averages out (it aliases a little: anti-aliasing at depth 2,
# at most 9 rays a pixel, threshold 0.4, about 3 s an image on one core) and matching rests on
# its rubble blocks (0.8 m, scenes/povray.cpp). The study sets 2 m targets (11 and 7 pixels).
name: pit_rtk
seed: 23
camera: {preset: dji_fc6310s, scale: 0.15}
plan:
  area: mask
  altitude_agl_m: 100.0
  forward_overlap: 0.7
  side_overlap: 0.6
  direction_deg: 0.0
  pattern: double_grid
  oblique_pitch_deg: 20.0
  platform: multirotor
  speed_mps: 8.0
gnss: {mode: rtk}
attitude_sigma_deg: 0.05
gcp_survey: {sigma_h_m: 0.025, sigma_v_m: 0.05}
marking_sigma_px: 0.5
render: {antialias: 0.4, antialias_depth: 2}
effects: {distortion: false, exposure_s: 0.0005, vignetting: 0.1, noise_sigma: 1.5, jpeg_quality: 95}
start_utc: "2024-09-15T08:00:00Z"
