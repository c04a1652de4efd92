#!/usr/bin/env bash
# make validate, issue 22: coverage of predict's intervals on 1000 synthetic campaigns
# (tests/unit/test_analysis_coverage.c; docs/mapping.md "Uncertainty of a prediction").
# Nominal 95 % intervals must cover in 93-97 % of the trials; ~2 min on 2 cores.
set -euo pipefail
BUILD=${1:-build}
cd "$(dirname "$0")/.."
"$BUILD/test_analysis_coverage" 1000
