#!/bin/bash
# Two sailstab binaries side by side, alternating, so that both see the same
# speed periods of a shared machine; prints the minimum and mean per binary.
#
#   benches/side_by_side.sh roots FILE OLD NEW [RUNS]
#       `sailstab roots --file FILE --timing --json`: microseconds per
#       polynomial (roots, radii, verdict), as the binary reports it.
#   benches/side_by_side.sh table OLD NEW [RUNS]
#       wall seconds of the one-core 10^6-point Fig. 3(a) Γ table written
#       to /dev/shm.
#
# An older binary comes from a git worktree, e.g.
#   git worktree add /tmp/old 061d79a && (cd /tmp/old && CARGO_TARGET_DIR=/tmp/oldtarget cargo build --release)
set -euo pipefail
mode=$1
shift
if [ "$mode" = roots ]; then
    file=$1
    shift
fi
old=$1
new=$2
runs=${3:-10}

measure() {
    if [ "$mode" = roots ]; then
        "$1" roots --file "$file" --timing --json 2>&1 >/dev/null | sed -E 's/.*\(([0-9.]+) us each.*/\1/'
    else
        local s e
        s=$(date +%s.%N)
        RAYON_NUM_THREADS=1 "$1" table --preset fig3a --over gamma --from 1e-4 --to 1 \
            --points 1000000 --log --output /dev/shm/sailstab_side_by_side.csv
        e=$(date +%s.%N)
        echo "$e - $s" | bc
    fi
}

for _ in $(seq "$runs"); do
    for b in "$old" "$new"; do
        echo "$b $(measure "$b")"
    done
done | awk '{ if (!($1 in m) || $2 < m[$1]) m[$1] = $2; s[$1] += $2; c[$1]++ }
    END { for (k in m) printf "%s  min %.3f  mean %.3f  (%d runs)\n", k, m[k], s[k] / c[k], c[k] }'
