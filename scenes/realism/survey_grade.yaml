# A survey-grade mapping drone: mechanical (global) shutter, a well-corrected lens whose residual
# distortion the reconstruction must still self-calibrate, short exposures, high-quality JPEG,
# targets found by a detector, an RTK fix that drifts by millimetres. Literature values:
# - lens: Brown-Conrady (Brown 1971) k1 -0.02, k2 0.01 in normalised coordinates (0.8 % radial
#   displacement at the FC6310S's corners, r = 0.75), decentring 1e-4: typical of the calibrated
#   20 mm-class lenses reported in UAV self-calibration studies (e.g. Griffiths & Burningham 2019,
#   "Comparison of pre- and self-calibrated camera calibration models for UAS-derived nadir
#   imagery", Progress in Physical Geography 43);
# - exposure 1/1000 s (0.5 px of blur at 5 m/s and 5 mm GSD), no rolling shutter;
# - vignetting 0.1, automatic exposure steady to 2 %, sensor noise 1 grey level (ISO 100);
# - marking 0.3 px (a checkerboard's sub-pixel corner);
# - RTK bias random walk 0.5 mm / sqrt(s) (about 5 mm over a 100 s strip).
name: survey_grade
description: global shutter, calibrated-class lens self-calibrated, light effects small
set:
  flight.camera.distortion: {k1: -0.02, k2: 0.01, k3: 0.0, p1: 0.0001, p2: -0.0001}
  flight.effects.distortion: true
  flight.effects.exposure_s: 0.001
  flight.effects.readout_s: 0
  flight.effects.vignetting: 0.1
  flight.effects.gain_sigma: 0.02
  flight.effects.noise_sigma: 1.0
  flight.effects.jpeg_quality: 95
  flight.effects.cloud_shadows.cover: 0
  flight.effects.sun_motion: true
  flight.marking_sigma_px: 0.3
  flight.gnss.bias_walk_m_per_sqrt_s: 0.0005
