# The ideal camera and sky: a distortion-free pinhole, no blur, no rolling shutter, no noise,
# lossless-looking JPEG, constant light, perfectly marked targets, a GNSS without drift. What a
# method achieves in a world with no error but its own (and the survey's stated GCP and GNSS
# noise, which the flight keeps: those are the survey's, not the camera's).
name: ideal
description: no imaging error source at all
set:
  flight.effects.distortion: false
  flight.effects.exposure_s: 0
  flight.effects.readout_s: 0
  flight.effects.vignetting: 0
  flight.effects.gain_sigma: 0
  flight.effects.noise_sigma: 0
  flight.effects.jpeg_quality: 100
  flight.effects.cloud_shadows.cover: 0
  flight.effects.sun_motion: false
  flight.marking_sigma_px: 0
  flight.gnss.bias_walk_m_per_sqrt_s: 0
