#!/bin/sh
# The side-by-side comparison of issue #7 (run by hand; needs python3 with numpy, scipy, slycot,
# control and threadpoolctl). Writes the ratio tables into docs/performance.md. Takes about
# five minutes per round on 2 cores (n = 400 dominates).
#
# A shared VM has slow periods lasting minutes, so timing one side entirely before the other
# can put a slow period on one side only. The sides therefore alternate, COMPARE_ROUNDS times
# (default 2): incumbents, lqcontrol, incumbents, lqcontrol, …; each side reports its fastest
# call over all its rounds, and the tables are rewritten after every round.
set -e
cd "$(dirname "$0")/../.."
# lqcontrol runs on one thread (faer without rayon), so the incumbents' BLAS does too unless the
# caller says otherwise; incumbents.py records the threads and the OpenBLAS kernel it got.
export OPENBLAS_NUM_THREADS="${OPENBLAS_NUM_THREADS:-1}"
rounds="${COMPARE_ROUNDS:-2}"
# `generate` also removes the measurements of an earlier comparison.
cargo bench --bench compare -- generate
round=1
while [ "$round" -le "$rounds" ]; do
    echo "round $round of $rounds"
    python3 benches/compare/incumbents.py
    cargo bench --bench compare -- run
    round=$((round + 1))
done
