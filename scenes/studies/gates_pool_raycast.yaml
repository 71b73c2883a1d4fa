# Accuracy gates on the fast pool study (CI). Measured at their introduction: volume -0.51 %
# (georeferencing error of the draw +0.44 %, TIN smearing of the walls -0.1 %), DSM NMAD 0.31 GSD,
# coverage 100 %, cloud RMSE_V 0.71 GSD (docs/studies.md).
gates:
  - {metric: volume.abs_error_pct, max: 1.0, name: "pool volume within 1 %"}
  - {metric: dsm.error.nmad_m, max: 0.5, per: gsd_m, name: "DSM NMAD <= 0.5 GSD"}
  - {metric: dsm.coverage_fraction, min: 0.98, name: "DSM covers >= 98 % of the truth's cells"}
  - {metric: cloud.error.rmse_v_m, max: 1.0, per: gsd_m, name: "cloud RMSE_V <= 1 GSD"}
