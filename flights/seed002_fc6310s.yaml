# Seed 002's survey flights (002_3ed566cfbf11e0e8.txt, Table 1): a DJI Phantom 4 Pro, whose
# FC6310S (8.8 mm, 2.41 um pixels, mechanical shutter) flew 168-245 m above take-off over a lignite
# mine for 5.3-6.8 cm mean GSD. Here 208 m above the crest (the seed's median altitude; 5.7 cm at
# full resolution), over the crest outline of scenes/open_pit.yaml. The seed gives no overlaps:
# 80 % / 70 % is the usual mapping setting of the Phantom's planners (an assumption). Rendered
# at a quarter of the sensor (1368 x 912 px, 22.8 cm GSD at the crest, 29 cm on the floor) to keep
# the study to minutes. The camera positions are the Phantom's own GNSS (autonomous, 3 / 6 m);
# the targets are surveyed by network RTK (the seed: TUSAGA-Aktif, 3 cm / 5 cm).
name: seed002_fc6310s
seed: 29
camera: {preset: dji_fc6310s, scale: 0.25}
plan:
  area: mask
  altitude_agl_m: 208.0
  forward_overlap: 0.8
  side_overlap: 0.7
  direction_deg: 0.0
  platform: multirotor
  speed_mps: 10.0
gnss: {mode: autonomous}
attitude_sigma_deg: 0.5
gcp_survey: {sigma_h_m: 0.03, sigma_v_m: 0.05}
marking_sigma_px: 0.5
render: {antialias: 0.4, antialias_depth: 2}
effects: {distortion: false, exposure_s: 0.001, vignetting: 0.1, noise_sigma: 1.5, jpeg_quality: 95}
start_utc: "2021-08-23T08:00:00Z"
