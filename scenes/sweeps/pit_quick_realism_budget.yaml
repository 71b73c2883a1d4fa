# Issue 12's error budget on the rendered two-epoch pit (scenes/studies/open_pit_two_epochs.yaml
# at two thirds of its pixels: flights/pit_rtk.yaml's FC6310S at 10 % of the sensor, 87 images of
# 547 x 365 px per epoch, 27 cm GSD at the crest, 44 cm on the floor; 3 m targets, 11 and 7 px):
# the ideal world as the base, then each of the consumer drone's error sources switched on alone,
# then all together, as pool_quick_realism_budget.yaml does for the pool, plus the pit's own: haul
# trucks driving on the floor while it is flown (scene movers, not in the truth). Each run flies,
# reconstructs and georeferences both epochs; the metrics are the DoD volume error of the epoch's
# excavation, the first epoch's check points and DSM. The raw renders are shared by every run but
# the trucks' (the effects are applied after the render cache). Not here, as measured on the pool
# (pool_quick_realism_budget.yaml): motion blur (1/500 s at 8 m/s is 0.06 px at 27 cm, the blur
# model acts from 1 px) and marking (pitlab measures the targets itself; marking perturbs only the
# gcp_list.txt handed to other tools). About 90 minutes on 2 cores.
name: pit_quick_realism_budget
study: ../studies/open_pit_two_epochs.yaml
set:
  realism: ideal
  flight.camera.scale: 0.1
  scene.targets.size_m: 3.0
  reconstruction.refine: [radial]
  reconstruction.max_features: 2000   # matching 87 images x 20 neighbours is most of a run's time
  # The budget was measured on the study's earlier design (a nadir grid of 70/60 %, SGM, gaps
  # bridged by 20 m edges, the volume as the DoD gives it); kept so that its numbers stay comparable.
  flight.plan.pattern: grid
  flight.plan.oblique_pitch_deg: 0
  flight.plan.forward_overlap: 0.7
  flight.plan.side_overlap: 0.6
  dense.matcher: sgm
  dense.pm_smoothing_px: 0   # the study smooths the renders for its PatchMatch; SGM takes none
  dsm.max_edge_m: 20
  volume.correct_bias: false
  icp.stable: all
axes:
  flight.plan.altitude_agl_m: [100]
repetitions: 1
seed: 31
budget_mode: on
budget:
  lens: {flight.effects.distortion: true, flight.camera.distortion: {k1: -0.12, k2: 0.10, k3: -0.02, p1: 0.0008, p2: -0.0005}}
  rolling_shutter: {flight.effects.readout_s: 0.033}
  vignetting_gain: {flight.effects.vignetting: 0.3, flight.effects.gain_sigma: 0.05}
  cloud_shadows: {flight.effects.cloud_shadows: {cover: 0.3, size_m: 40, darkness: 0.5, wind_mps: 6, wind_from_deg: 270}}
  noise_jpeg: {flight.effects.noise_sigma: 2.5, flight.effects.jpeg_quality: 85}
  gnss_drift: {flight.gnss.bias_walk_m_per_sqrt_s: 0.003}
  haul_trucks:
    scene.movers:
      - {from: [10, -30], to: [60, -10], speed_mps: 6, size_m: [9, 5, 4.5]}
      - {from: [-70, 0], to: [-30, 15], speed_mps: 6, size_m: [9, 5, 4.5], phase_s: 4}
