#!/bin/bash
# A design file against the built-in model it describes, side by side:
# the same command with `--model M` and with `--design data/designs/M.toml`,
# alternating, best of RUNS passes each, and the ratio design/built-in.
#
#   benches/design_ratio.sh [SAILSTAB] [RUNS]
#
# Rows:
#   eig            100 `eig` processes in a row (start-up included)
#   table gamma    `table --over gamma --points 100000` (Fig. 3's sweep:
#                  the polynomial is affine in Γ, so both build it from
#                  three linearisations or closed forms)
#   table k        `table --over k --points 100000` (a linearisation per
#                  point for the design; the closed form for the MM model,
#                  the AD route through the hand-typed equations for MA)
#   simulate       one trajectory, x = θ = ẋ = θ̇ = 0.15 off the
#                  equilibrium to t = 1000 (the process's own time,
#                  `--timing --timing-runs 10`), and the same on the
#                  reference route (`--design-route reference`) and on the
#                  interpreter other architectures run
#                  (`SAILSTAB_MACHINE_CODE=0`)
# Every table is written to /dev/shm, one thread.
set -euo pipefail
sailstab=${1:-target/release/sailstab}
runs=${2:-5}
export RAYON_NUM_THREADS=1

# shellcheck source=benches/timing.sh
. "$(dirname "$0")/timing.sh"

row() {
    local name=$1 model=$2
    shift 2
    local a b
    a=$(mktemp)
    b=$(mktemp)
    for _ in $(seq "$runs"); do
        if [ "$name" = eig ]; then
            seconds eig100 --model "$model" >>"$a"
            seconds eig100 --design "data/designs/$model.toml" >>"$b"
        else
            seconds "$sailstab" table --model "$model" "$@" --output /dev/shm/design_ratio.csv >>"$a"
            seconds "$sailstab" table --design "data/designs/$model.toml" "$@" \
                --output /dev/shm/design_ratio.csv >>"$b"
        fi
    done
    local ta tb
    ta=$(best <"$a")
    tb=$(best <"$b")
    printf '%-12s %-3s built-in %8.3f s  design %8.3f s  ratio %6.2f\n' \
        "$name" "$model" "$ta" "$tb" "$(echo "$tb / $ta" | bc -l)"
    rm -f "$a" "$b"
}

# The milliseconds `simulate "$@" --timing` reports.
sim_ms() {
    "$sailstab" simulate "$@" --init x=0.15 --init theta=0.15 --init vx=0.15 --init vtheta=0.15 \
        --t-end 1000 --timing --timing-runs 10 --output /dev/shm/design_ratio.json 2>&1 |
        sed -n 's/.*simulate took \([0-9.]*\) ms.*/\1/p'
}

sim_row() {
    local model=$1 a b c d
    a=$(sim_ms --model "$model")
    b=$(sim_ms --design "data/designs/$model.toml")
    c=$(sim_ms --design "data/designs/$model.toml" --design-route reference)
    d=$(SAILSTAB_MACHINE_CODE=0 sim_ms --design "data/designs/$model.toml")
    printf '%-12s %-3s built-in %8.3f ms design %8.3f ms ratio %6.2f  (reference route %8.3f ms, ratio %6.2f; interpreter %8.3f ms, ratio %6.2f)\n' \
        simulate "$model" "$a" "$b" "$(echo "$b / $a" | bc -l)" "$c" "$(echo "$c / $a" | bc -l)" \
        "$d" "$(echo "$d / $a" | bc -l)"
}

echo "# $(date -u +%F) $(git rev-parse --short HEAD) best of $runs, one thread"
row eig mm
row eig ma
row "table gamma" mm --over gamma --from 1e-4 --to 1 --log --points 100000
row "table gamma" ma --over gamma --from 1e-4 --to 1 --log --points 100000
row "table k" mm --over k --from 0.004 --to 0.1 --points 100000
row "table k" ma --over k --from 0.5 --to 2 --points 100000
sim_row mm
rm -f /dev/shm/design_ratio.csv /dev/shm/design_ratio.json
