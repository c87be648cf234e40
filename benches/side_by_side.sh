#!/bin/bash
# Two sailstab binaries side by side, so that both see the same speed
# periods of a shared machine.
#
#   benches/side_by_side.sh roots FILE OLD NEW [RUNS]
#       alternating: `sailstab roots --file FILE --timing --timing-runs 50
#       --json`, microseconds per polynomial as the binary reports them
#       (roots, radii and verdict; roots and radii alone); minimum and mean
#       per binary.
#   benches/side_by_side.sh paired FILE OLD NEW [RUNS]
#       both at the same time, one per core (the cores swapped every run),
#       the same measurement with 30 passes: the ratio NEW/OLD in each run,
#       and its median. The machine's swings hit both alike, so the ratio
#       is steadier than the alternating minima; the absolute figures are
#       not (the two runs share the machine).
#   benches/side_by_side.sh table OLD NEW [RUNS]
#       alternating: wall seconds of the one-core 10^6-point Fig. 3(a) Γ
#       table written to /dev/shm.
#
# An older binary comes from a git worktree, e.g.
#   git worktree add /tmp/old 061d79a && (cd /tmp/old && CARGO_TARGET_DIR=/tmp/oldtarget cargo build --release)
set -euo pipefail
mode=$1
shift
if [ "$mode" = roots ] || [ "$mode" = paired ]; then
    file=$1
    shift
fi
old=$1
new=$2
runs=${3:-10}

# "verdict radii" in µs per polynomial, best of $2 passes.
roots_timing() {
    "$1" roots --file "$file" --timing --timing-runs "$2" --json 2>&1 >/dev/null |
        sed -E 's/.*\(([0-9.]+) us each.*radii ([0-9.]+) us each.*/\1 \2/'
}

measure() {
    if [ "$mode" = roots ]; then
        roots_timing "$1" 50
    else
        local s e
        s=$(date +%s.%N)
        RAYON_NUM_THREADS=1 "$1" table --preset fig3a --over gamma --from 1e-4 --to 1 \
            --points 1000000 --log --output /dev/shm/sailstab_side_by_side.csv
        e=$(date +%s.%N)
        echo "$e - $s" | bc
    fi
}

if [ "$mode" = paired ]; then
    out=$(mktemp -d)
    export -f roots_timing
    export file
    for i in $(seq "$runs"); do
        c=$((i % 2))
        taskset -c "$c" bash -c 'roots_timing "$0" 30' "$old" >"$out/old" &
        taskset -c $((1 - c)) bash -c 'roots_timing "$0" 30' "$new" >"$out/new"
        wait
        echo "$(cat "$out/old") $(cat "$out/new")"
    done | awk '{ v[NR] = $3 / $1; r[NR] = $4 / $2; printf "run %d  NEW/OLD  verdict %.3f  radii %.3f\n", NR, v[NR], r[NR] }
        function median(a, n,   i, j, t) {
            for (i = 2; i <= n; i++) { t = a[i]; for (j = i - 1; j > 0 && a[j] > t; j--) a[j + 1] = a[j]; a[j + 1] = t }
            return n % 2 ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2
        }
        END { printf "median NEW/OLD over %d runs: verdict %.3f  radii %.3f\n", NR, median(v, NR), median(r, NR) }'
    rm -r "$out"
    exit 0
fi

for _ in $(seq "$runs"); do
    for b in "$old" "$new"; do
        echo "$b $(measure "$b")"
    done
done | awk '{ if (!($1 in m) || $2 < m[$1]) m[$1] = $2; s[$1] += $2; c[$1]++
              if (NF > 2) { if (!($1 in r) || $3 < r[$1]) r[$1] = $3; t[$1] += $3 } }
    END { for (k in m) if (k in r) printf "%s  verdict min %.3f mean %.3f  radii min %.3f mean %.3f  (%d runs)\n", k, m[k], s[k] / c[k], r[k], t[k] / c[k], c[k];
                       else printf "%s  min %.3f  mean %.3f  (%d runs)\n", k, m[k], s[k] / c[k], c[k] }'
