# Seed 001's flight (001_efaf270d7c458382.txt, section 2): the BNU-D8-1 octocopter with a Canon
# EOS 5D Mark II (21 MP, 5616 x 3744 px, 6.4 um pixels), zoom and aperture fixed, about 50 m
# above the dump, 32 images "with high overlaps", about 1 cm/px. A 35 mm focal length gives the
# seed's 1 cm at 55 m (the seed gives none). The seed's flight followed the dump by hand at about
# 50 m; this one flies level 60 m above the toe: 60 m over the toe, 50 m over the berm, 40 m
# over the plateau (1.1 / 0.9 / 0.7 cm). 65 / 55 % overlap over the toe: 55 images, where the
# seed's flight took 32 (a level flight sees the plateau 40 m away, in smaller footprints, and
# needs more lines for the same overlap there). Rendered at a quarter of the sensor (1404 x 936
# px, 4.4 cm GSD at the toe). The autopilot's GPS positions (autonomous, 3 / 6 m) tag the images; the targets are surveyed by
# RTK, 2-3 cm in plane and 5 cm in height (the seed).
name: seed001_5d_mark_ii
seed: 17
camera: {preset: canon_5d_mark_ii, scale: 0.25}
plan:
  area: mask
  altitude_agl_m: 60.0
  forward_overlap: 0.65
  side_overlap: 0.55
  direction_deg: 15.0
  platform: multirotor
  speed_mps: 4.0
gnss: {mode: autonomous}
attitude_sigma_deg: 1.0
gcp_survey: {sigma_h_m: 0.025, sigma_v_m: 0.05}
marking_sigma_px: 0.5
render: {antialias: 0.4, antialias_depth: 2}
effects: {distortion: false, exposure_s: 0.001, vignetting: 0.1, noise_sigma: 1.5, jpeg_quality: 95}
start_utc: "2013-07-08T02:00:00Z"
