#!/bin/sh
# More runs behind docs/robustness.md: Monte Carlo at two more sigma, and a softer joint controller.
set -e
command -v copwalk >/dev/null || copwalk() { python -m copwalk "$@"; }
W=${WORKERS:-2}
copwalk mfpt --curve 1 --curve 2:2 --curve 2:20 --sigma 0.004 --sigma 0.005 --monte-carlo 1000 --set mfpt.mc_steps=3000 \
    --set mfpt.bins=500 --set mfpt.samples=8 --workers $W -o results/mfpt-mc45.h5
copwalk mfpt --curve 1 --curve 2:20 --sigma 0.006 --sigma 0.008 --set control.epsilon=0.1 --set mfpt.bins=500 \
    --set mfpt.samples=8 --workers $W -o results/mfpt-eps01.h5
