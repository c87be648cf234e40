#!/bin/bash
# `sailstab optimize` on one thread, best of RUNS passes, beside a 101 × 101
# `map` of the same box (what a researcher would run instead, for a
# coarser answer), alternating:
#
#   benches/optimize.sh [SAILSTAB] [RUNS]
#
# Rows:
#   mm       the MM sail at the Sec. VI defaults over k/k_min ∈ [1.01, 40]
#            and Γ ∈ [1e-3, 1], both log (the optimum ties two modes)
#   design   data/designs/pendulum.toml over ℓ ∈ [0.2, 2] and Γ ∈ [1e-3, 1]
# Targets: mm ≤ 0.5 s, design ≤ 3 s (issue "Choosing a design").
set -euo pipefail
sailstab=${1:-target/release/sailstab}
runs=${2:-5}
export RAYON_NUM_THREADS=1

# shellcheck source=benches/timing.sh
. "$(dirname "$0")/timing.sh"

row() {
    local name=$1 x=$2 xf=$3 xt=$4 xlog=$5
    shift 5
    local o m
    o=$(mktemp) m=$(mktemp)
    for _ in $(seq "$runs"); do
        seconds "$sailstab" optimize "$@" --vary "$x=$xf:$xt$xlog" --vary gamma=1e-3:1:log >>"$o"
        seconds "$sailstab" map "$@" --x "$x" --x-from "$xf" --x-to "$xt" ${xlog:+--x-log} \
            --y gamma --y-from 1e-3 --y-to 1 --y-log >>"$m"
    done
    local to tm
    to=$(best <"$o") tm=$(best <"$m")
    printf '%-8s optimize %.3f s   map 101x101 %.3f s   ratio %.2f\n' \
        "$name" "$to" "$tm" "$(echo "$to / $tm" | bc -l)"
    rm -f "$o" "$m"
}

row mm k_ratio 1.01 40 :log
row design ell 0.2 2 "" --design data/designs/pendulum.toml
