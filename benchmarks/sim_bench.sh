#!/usr/bin/env bash
# Reproduces benchmarks/results/sim.md: all five scenes side by side plus the vector-env figure.
set -euo pipefail
leacl sim bench --steps 300 --rounds 5 --vec-scene drawer "$@"
