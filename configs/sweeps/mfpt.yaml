# Rough ground (issue 12): the mean first-passage time over (terrain sigma, K_vs) for law 2, one Markov
# chain per cell (copwalk.analysis.mfpt; 500 bins, 8 strata, as docs/robustness.md's sigma table).
# For law 1, copy this file with control.law: 1 and the kvs axis removed (law 1 does not read K_vs).
# Resumable: rerun the same command to continue; `--scheduler ADDRESS` sends the cells to Dask.
name: mfpt
description: law 2, MFPT on normal terrain, sigma x K_vs
base:
  control: {law: 2, target: cyclic}
  terrain: {distribution: normal}
  mfpt: {bins: 500, samples: 8}
analysis: mfpt
axes:
  - key: terrain.sigma
    values: [0.004, 0.005, 0.006, 0.008]
  - key: control.kvs
    values: [2.0, 20.0]
combine: product
