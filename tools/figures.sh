#!/bin/bash
# The README's figures, regenerated: Fig. 3 (the eigenvalues against Γ for
# the three k/k_min of the paper) and a stability map of the MM sail.
#
#   tools/figures.sh [DIR] [SAILSTAB]    (defaults: docs/figures, target/release/sailstab)
#
# tests/plot.rs runs it into a temporary folder, so it keeps working.
set -euo pipefail
dir=${1:-docs/figures}
sailstab=${2:-target/release/sailstab}
mkdir -p "$dir"
"$sailstab" plot eig --preset fig3a --output "$dir/fig3.png"
"$sailstab" plot map --x phi_ratio --x-from 0.9 --x-to 1.3 --x-points 300 \
    --y k_ratio --y-from 0.5 --y-to 5 --y-points 300 --output "$dir/map.png"
