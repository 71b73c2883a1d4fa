# A consumer drone camera on a changeable day: a wide-angle lens with strong barrel distortion
# that has a k3 and decentring the usual self-calibration (f, k1, k2) does not model, a rolling
# shutter, longer exposures, visible vignetting and noise, stronger JPEG compression, cloud
# shadows drifting across the site, hand-marked targets and a GNSS that drifts. Literature values:
# - lens: k1 -0.12, k2 0.10, k3 -0.02, p1 8e-4, p2 -5e-4 (4-5 % radial displacement at the
#   corners: the uncorrected wide-angle lenses of small drones, James & Robson 2014, ESPL 39);
# - rolling shutter: 33 ms readout (consumer drone cameras read out in 30-75 ms, Vautherin et
#   al. 2016, ISPRS Annals III-3); exposure 1/500 s;
# - vignetting 0.3, automatic exposure wandering 5 % from image to image, noise 2.5 grey levels,
#   JPEG quality 85 (the cameras' default "fine" setting is about this);
# - cloud shadows: 30 % cover, 40 m shadows, 50 % darker, drifting at 6 m/s from the west;
# - targets marked by hand to 1 px; RTK drifting 3 mm / sqrt(s) (float fixes, a long flight).
name: consumer_drone
description: rolling shutter, strong wide-angle distortion beyond the estimated model, cloud shadows
set:
  flight.camera.distortion: {k1: -0.12, k2: 0.10, k3: -0.02, p1: 0.0008, p2: -0.0005}
  flight.effects.distortion: true
  flight.effects.exposure_s: 0.002
  flight.effects.readout_s: 0.033
  flight.effects.vignetting: 0.3
  flight.effects.gain_sigma: 0.05
  flight.effects.noise_sigma: 2.5
  flight.effects.jpeg_quality: 85
  flight.effects.cloud_shadows: {cover: 0.3, size_m: 40, darkness: 0.5, wind_mps: 6, wind_from_deg: 270}
  flight.effects.sun_motion: true
  flight.marking_sigma_px: 1.0
  flight.gnss.bias_walk_m_per_sqrt_s: 0.003
