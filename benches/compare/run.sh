#!/bin/sh
# The side-by-side comparison of issue #7, all three steps in one session (run by hand; needs
# python3 with numpy, scipy, slycot, control and threadpoolctl). Writes the ratio tables into
# docs/performance.md. Takes a few minutes on 2 cores (n = 400 dominates).
set -e
cd "$(dirname "$0")/../.."
cargo bench --bench compare -- generate
python3 benches/compare/incumbents.py
cargo bench --bench compare -- run
