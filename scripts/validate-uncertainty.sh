#!/usr/bin/env bash
# make validate, issue 22: coverage of predict's intervals on 1000 synthetic campaigns
# (tests/unit/test_analysis_coverage.c; docs/mapping.md "Uncertainty of a prediction"):
# OLS, the run's part alone, and the Lasso with a 1000-resample pairs bootstrap of the
# whole fit (make test runs 200 trials with 50 resamples).  Nominal 95 % intervals must
# cover in 93-97 % of the trials; ~12 CPU minutes (the bootstrap is ~0.6 s a trial).
set -euo pipefail
BUILD=${1:-build}
cd "$(dirname "$0")/.."
"$BUILD/test_analysis_coverage" 1000 1000
