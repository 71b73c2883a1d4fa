# Flight design for the rendered two-epoch pit (issue 25 item 4): nadir or 20-degree forward
# obliques, single grid or cross-hatch, with PatchMatch and the TIN's default longest edge, so
# that the dense metrics and the DoD volume show what each plan buys on 65-degree bench faces.
# Measured so far (docs/reconstruction.md): epoch 1 of the nadir grid leaves the outer face and
# the cut-back benches without data (91.9 % of the crest covered), the cross-hatch of obliques
# covers 99.9 %. Cost: 87 images per epoch for a grid, 173 for a cross-hatch; about 25 and 60
# minutes per plan on 2 cores (4 plans: about 3 hours; pitlab sweep --slurm spreads them).
name: open_pit_flight_design
study: ../studies/open_pit_two_epochs.yaml
# The volume's error is measured on the scene's map of the works (volume.stable: unchanged), and
# with and without the stable ground's median subtracted (only the volume stage differs: the
# runs share every other stage through the sweep's cache).
set: {dense.matcher: patchmatch, dsm.max_edge_m: auto, volume.stable: unchanged}
axes:
  flight.plan.pattern: [grid, double_grid]
  flight.plan.oblique_pitch_deg: [0, 20]
  volume.correct_bias: [false, true]
design: grid
repetitions: 1
seed: 1
metrics: [volume.error_pct, volume.coverage, dense.score.at_1gsd.f_score, dense.score.classes.steep.at_2gsd.completeness, dsm.error.nmad_m]
