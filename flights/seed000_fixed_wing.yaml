# Seed 000's survey flight (000_be59827f543a9206.txt, section IV): a Skywalker X8 fixed wing with
# a Canon S100 (12.1 MP, CHDK), 150 m AGL, parallel lines 50 m apart, 1.2 pictures per second.
# The seed's 3.5 cm/px at 150 m needs the zoom at 8 mm (docs/simulation.md: "Seed 000's numbers
# checked"); then 50 m between lines is 64 % side overlap, and 1.2 Hz at 50 km/h is 89 % forward
# (the seed says 60 / 60 %). Rendered at half the sensor (2000 x 1500 px, 7 cm GSD) to
# keep the study to minutes; the body-fixed camera pitched by the cruise attitude. GNSS: DGPS
# class (the seed: "with DGPS device an accuracy of <1m"); the pool's 8 targets surveyed by RTK.
name: seed000_fixed_wing
seed: 7
camera: {preset: canon_s100, focal_mm: 8.0, scale: 0.5}
plan:
  area: extent
  altitude_agl_m: 150.0
  side_overlap: 0.64
  trigger_rate_hz: 1.2
  speed_mps: 13.9
  direction_deg: 0.0
  platform: fixed_wing
gnss: {mode: dgps}
attitude_sigma_deg: 0.5
gcp_survey: {sigma_h_m: 0.025, sigma_v_m: 0.05}
marking_sigma_px: 0.5
render: {antialias: 0.1}
effects: {distortion: false, exposure_s: 0.001, vignetting: 0.1, noise_sigma: 1.5, jpeg_quality: 95}
start_utc: "2017-06-15T09:00:00Z"
