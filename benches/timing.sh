# Shared by the benchmark scripts (sourced): wall-clock seconds of one
# command, and the least of a column of them.

# The seconds `"$@"` takes, its stdout discarded.
seconds() {
    local s e
    s=$(date +%s.%N)
    "$@" >/dev/null
    e=$(date +%s.%N)
    echo "$e - $s" | bc
}

# The least number on stdin.
best() {
    sort -g | head -1
}

# 100 `$sailstab eig "$@"` processes in a row (the caller sets $sailstab).
eig100() {
    for _ in $(seq 100); do "$sailstab" eig "$@" >/dev/null; done
}
