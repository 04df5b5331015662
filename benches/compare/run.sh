#!/bin/sh
# The side-by-side comparison of issue #7, all three steps in one session (run by hand; needs
# python3 with numpy, scipy, slycot, control and threadpoolctl). Writes the ratio tables into
# docs/performance.md. Takes a few minutes on 2 cores (n = 400 dominates).
set -e
cd "$(dirname "$0")/../.."
# lqcontrol runs on one thread (faer without rayon), so the incumbents' BLAS does too unless the
# caller says otherwise; incumbents.py records the threads and the OpenBLAS kernel it got.
export OPENBLAS_NUM_THREADS="${OPENBLAS_NUM_THREADS:-1}"
cargo bench --bench compare -- generate
python3 benches/compare/incumbents.py
cargo bench --bench compare -- run
