#!/bin/sh
# The runs behind docs/robustness.md (from the repository's root; PYTHONPATH=$PWD in a worktree).
set -e
command -v copwalk >/dev/null || copwalk() { python -m copwalk "$@"; }
W=${WORKERS:-2}
copwalk simulate configs/paper-model-error.yaml --set actuators.torque_limit=paper --no-save
copwalk simulate configs/paper-model-error.yaml --set actuators.torque_limit=paper --set control.law=2 --no-save
copwalk simulate --set actuators.torque_limit=paper --no-save
copwalk simulate --set actuators.torque_limit=paper --set control.law=2 --no-save
copwalk simulate configs/paper-model-error.yaml --no-save
copwalk simulate configs/paper-model-error.yaml --set control.law=2 --no-save
for L in 1 2; do copwalk simulate configs/paper-model-error.yaml --set sim.speed_factor=1.0 --set control.law=$L --no-save; copwalk simulate configs/paper-model-error.yaml --set sim.speed_factor=1.0 --set control.law=$L --set actuators.torque_limit=paper --no-save; done
copwalk push --workers $W -o results/push.h5
for D in 0.05 0.2; do copwalk push --set push.duration=$D --workers $W -o results/push-d$D.h5; done
copwalk mfpt --curve 1 --curve 2:2 --curve 2:20 --sigma 0 --sigma 0.004 --sigma 0.005 --sigma 0.006 --sigma 0.008 \
    --set mfpt.bins=500 --set mfpt.samples=8 --workers $W -o results/mfpt-sigma.h5  # (rerun on the merged plant: no cone)
# Monte Carlo cross-check (the default chain: 1000 bins, 16 strata), the paper's restart rule, a softer joint
# controller and a long MFPT (200 bins: the machine was shared by four jobs; the sigma sweep above uses 500)
copwalk mfpt --curve 1 --curve 2:2 --curve 2:20 --sigma 0.004 --sigma 0.005 --sigma 0.006 --monte-carlo 1000 \
    --set mfpt.mc_steps=3000 --workers $W -o results/mfpt-mc.h5
copwalk mfpt --curve 1 --sigma 0.006 --set sim.restart=paper --set mfpt.bins=200 --set mfpt.samples=8 \
    --workers $W -o results/mfpt-restart-paper.h5
copwalk mfpt --curve 1 --sigma 0.006 --set control.epsilon=0.1 --set mfpt.bins=200 --set mfpt.samples=8 \
    --workers $W -o results/mfpt-eps01.h5
copwalk mfpt --curve 1 --sigma 0.0014 --set mfpt.bins=200 --set mfpt.samples=8 --workers $W -o results/mfpt-small.h5
copwalk plot results/push.h5 -d docs/figures/robustness
copwalk plot results/push.h5 results/push-d0.05.h5 results/push-d0.2.h5 --kind push-durations --name push-finite \
    -d docs/figures/robustness
copwalk plot results/mfpt-sigma.h5 -d docs/figures/robustness
python tools/robustness_tables.py results/mfpt-sigma.h5 results/mfpt-mc.h5 results/mfpt-restart-paper.h5 \
    results/mfpt-eps01.h5 results/mfpt-small.h5 results/push.h5
python tools/mfpt_seed_check.py --sigma 0.004 --sigma 0.005 --sigma 0.006
python tools/push_finite_table.py results/push.h5 results/push-d0.05.h5 results/push-d0.2.h5
python tools/push_finite_cop.py
# issue 27: the plant's contact limits. terrain.friction none, 0.7 and 1 (the Coulomb cone at the stance foot,
# the landing impulse and a push's impulsive reaction), the swing sole against the ground ahead (the default
# edge). The chains at 200 bins and 4 strata (the shared machine; the issue-12 sigma table used 500 and 8).
# With a cone, each chain against 1000 full-order walks (short: 3-10 steps).
for MU in 0.7 1 null; do
    MC=""; [ "$MU" = null ] || MC="--monte-carlo 1000"
    copwalk mfpt --curve 1 --curve 2:2 --curve 2:20 --sigma 0.004 --sigma 0.006 --sigma 0.008 \
        --set terrain.friction=$MU --set mfpt.bins=200 --set mfpt.samples=4 $MC --workers $W -o results/mfpt-mu-$MU.h5
    copwalk push --workers $W --set terrain.friction=$MU -o results/push-mu-$MU.h5
done
python tools/contact_edges.py
python tools/contact_edges.py --friction none --curve 1 --phase-rule
for MU in 0.7 1 null; do
    for H in -0.004 -0.006 -0.008 0.02 0.04 0.045 0.06; do
        copwalk simulate --set terrain.distribution=table --set "terrain.heights=[$H]" --set sim.speed_factor=1.0 \
            --set terrain.friction=$MU --steps 2 --no-save
    done
    for L in 1 2; do
        copwalk simulate configs/paper-model-error.yaml --set control.law=$L --set terrain.friction=$MU --no-save
    done
done
python tools/robustness_tables.py results/mfpt-mu-0.7.h5 results/mfpt-mu-1.h5 results/mfpt-mu-null.h5 \
    results/push-mu-0.7.h5 results/push-mu-1.h5 results/push-mu-null.h5
# issue 27, the merged tree: finite pushes with the cone (mu = 0.7), the MFPT with and without the post-impact
# correction (mu = 0.7, full-order chains at 200 bins and 4 strata), the figure of both against sigma
copwalk push --set terrain.friction=0.7 --workers $W -o results/push-mu-0.7.h5
for D in 0.05 0.2; do
    copwalk push --set push.duration=$D --set terrain.friction=0.7 --workers $W -o results/push-d$D-mu-0.7.h5
done
copwalk plot results/push-mu-0.7.h5 results/push-d0.05-mu-0.7.h5 results/push-d0.2-mu-0.7.h5 --kind push-durations \
    --name push-finite-mu-0.7 -d docs/figures/robustness
python tools/push_finite_table.py results/push-mu-0.7.h5 results/push-d0.05-mu-0.7.h5 results/push-d0.2-mu-0.7.h5
C="--curve 1 --curve 2:2 --curve 2:20 --set terrain.friction=0.7 --set mfpt.bins=200 --set mfpt.samples=4 --workers $W"
copwalk mfpt $C --sigma 0.006 -o results/mfpt-six-mu-0.7.h5
copwalk mfpt $C --sigma 0.006 --set control.correction=bezier -o results/mfpt-six-mu-0.7-bezier.h5
copwalk mfpt $C --sigma 0.002 --sigma 0.004 --sigma 0.008 --sigma 0.012 -o results/mfpt-sigma-mu-0.7.h5
copwalk mfpt $C --sigma 0.002 --sigma 0.004 --sigma 0.008 --sigma 0.012 --set control.correction=bezier \
    -o results/mfpt-sigma-mu-0.7-bezier.h5
python tools/robustness_tables.py results/mfpt-six-mu-0.7.h5 results/mfpt-six-mu-0.7-bezier.h5 \
    results/mfpt-sigma-mu-0.7.h5 results/mfpt-sigma-mu-0.7-bezier.h5
python tools/mfpt_correction_figure.py results/mfpt-six-mu-0.7.h5 results/mfpt-sigma-mu-0.7.h5 \
    --corrected results/mfpt-six-mu-0.7-bezier.h5 results/mfpt-sigma-mu-0.7-bezier.h5 \
    -o docs/figures/robustness/mfpt-correction-mu-0.7.png
python tools/contact_edges.py --set control.correction=bezier --friction 0.7 --friction none
python tools/mfpt_reduced_check.py --sigma 0.013 --sigma 0.014 --sigma 0.016 --walks 1000 --six 0.006 --workers $W \
    --set terrain.friction=0.7
python benchmarks/bench_mfpt_reduced.py
python benchmarks/bench_mfpt_reduced.py --law 2 --kvs 20
# issue 27, mu = 1 with the correction: the reduced chain (mfpt.model=reduced, equal to the full-order one-step map
# to 1e-8: tests/robustness/test_reduced_chain.py) at the sigmas of the mu = 0.7 figure, the one-step edges and the
# full-order chains at 4-12 mm (200 bins, 4 strata, as for mu = 0.7)
copwalk mfpt --curve 1 --curve 2:2 --curve 2:20 --sigma 0.002 --sigma 0.004 --sigma 0.006 --sigma 0.008 --sigma 0.012 \
    --set mfpt.model=reduced --set control.correction=bezier --set terrain.friction=1 --workers 1 \
    -o results/mfpt-sigma-mu-1-bezier-reduced.h5
python tools/contact_edges.py --set control.correction=bezier --friction 1
copwalk mfpt --curve 1 --curve 2:2 --curve 2:20 --sigma 0.004 --sigma 0.006 --sigma 0.008 --sigma 0.012 \
    --set terrain.friction=1 --set control.correction=bezier --set mfpt.bins=200 --set mfpt.samples=4 --workers $W \
    -o results/mfpt-sigma-mu-1-bezier-full.h5
python tools/mfpt_correction_figure.py results/mfpt-sigma-mu-1-bezier-reduced.h5 results/mfpt-sigma-mu-1-bezier-full.h5
# issue 12's restart-rule and epsilon chains (the commands above: mfpt-restart-paper, mfpt-eps01, mfpt-small) rerun on
# the merged plant (no cone, the swing sole against the ground), with the projection rule on the same grid beside them
copwalk mfpt --curve 1 --sigma 0.006 --set sim.restart=projection --set mfpt.bins=200 --set mfpt.samples=8 \
    --workers 1 -o results/mfpt-restart-projection.h5
python tools/robustness_tables.py results/mfpt-restart-projection.h5 results/mfpt-restart-paper.h5 \
    results/mfpt-eps01.h5 results/mfpt-small.h5
# issue 27: finite pushes at mu = 1 (the same table as mu = 0.7's)
copwalk push --set terrain.friction=1 --workers $W -o results/push-mu-1.h5
for D in 0.05 0.2; do
    copwalk push --set push.duration=$D --set terrain.friction=1 --workers $W -o results/push-d$D-mu-1.h5
done
python tools/push_finite_table.py results/push-mu-1.h5 results/push-d0.05-mu-1.h5 results/push-d0.2-mu-1.h5
