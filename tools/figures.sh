#!/bin/bash
# The gallery (docs/figures.md), regenerated: Fig. 3 (the eigenvalues
# against Γ for the three k/k_min of its columns), Fig. 4 and Fig. 5 (the
# Sec. IV trajectory and its heat), Figs. 6–7 (the Sec. VI ensemble, from
# data/sec6-ensemble-81.json: 81 starts per group instead of the paper's
# 2401, so the script stays fast), a stability map of the MM sail, and the
# pendulum and grating designs' maps (docs/designs.md).
#
#   tools/figures.sh [DIR] [SAILSTAB]    (defaults: docs/figures, target/release/sailstab)
#
# tests/gallery.rs runs it into a temporary folder, so it keeps working,
# and checks every figure's layout (no text clipped, no line outside its
# panel).
set -euo pipefail
dir=${1:-docs/figures}
sailstab=${2:-target/release/sailstab}
mkdir -p "$dir"
"$sailstab" plot eig --preset fig3a --output "$dir/fig3.png"
"$sailstab" plot time --preset fig4 --init x=0.5 --init theta=0.35 --init vx=0.15 --init vtheta=0.15 \
    --output "$dir/fig4.png"
"$sailstab" plot heat --preset fig4 --init x=0.5 --init theta=0.35 --init vx=0.15 --init vtheta=0.15 \
    --output "$dir/fig5.png"
"$sailstab" plot ensemble --input data/sec6-ensemble-81.json --output "$dir/fig67.png"
"$sailstab" plot map --x phi_ratio --x-from 0.9 --x-to 1.3 --x-points 300 \
    --y k_ratio --y-from 0.5 --y-to 5 --y-points 300 --output "$dir/map.png"
"$sailstab" plot map --design data/designs/pendulum.toml --x ell --x-from -1 --x-to 1 \
    --y phi --y-from 0.5 --y-to 1.5 --x-points 200 --y-points 200 --output "$dir/pendulum-map.png"
"$sailstab" plot map --design data/designs/grating-table.toml --x phi --x-from 0.3 --x-to 1.4 \
    --y k --y-from 0 --y-to 0.02 --x-points 150 --y-points 150 --output "$dir/grating-map.png"
