#!/usr/bin/env bash
# The portable build against a -march=native build of the same tree (issue 29:
# within 10 %), one after the other, round by round, so that load from other
# work falls on both alike; prints each figure side by side with its ratio.
#   bench/bench_levels.sh PORTABLE_BUILD NATIVE_BUILD [ROUNDS] [UPDATES]
# e.g. cmake -B build-native -DUAVLOC_NATIVE=ON && cmake --build build-native --target bench_nn bench_train
#      bench/bench_levels.sh build-portable build-native 3 3
# bench_nn: the median real time of each benchmark over ROUNDS (default 3);
# bench_train: the median env steps/s of deploy/configs/single.textproto, one
# thread, UPDATES updates per run (default 3). Also prints each build's kernel
# level (uavloc --version) and bench_train's parameter hash (equal hashes:
# bit-identical training).
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 2 ] || { sed -n '2,12p' "$0"; exit 2; }
port="$1" native="$2" rounds="${3:-3}" updates="${4:-3}"
for b in "$port" "$native"; do
  for t in bench/bench_nn bench/bench_train uavloc; do
    [ -x "$b/$t" ] || { echo "bench_levels: no $b/$t (build it first)" >&2; exit 2; }
  done
done
case "$rounds$updates" in *[!0-9]*) echo "bench_levels: ROUNDS and UPDATES are numbers" >&2; exit 2 ;; esac
out="$(mktemp -d)"; trap 'rm -rf "$out"' EXIT
for b in "$port" "$native"; do echo "$b: $("$b/uavloc" --version | sed -n 's/^nn kernels //p')"; done
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
for r in $(seq "$rounds"); do
  for side in port native; do
    b="$port"; [ $side = native ] && b="$native"
    "$b/bench/bench_nn" --benchmark_format=csv 2>/dev/null | grep '^"BM_' >> "$out/nn_$side.csv"
    "$b/bench/bench_train" --config deploy/configs/single.textproto --updates "$updates" --threads 1 \
      > "$out/train_${side}_$r.txt"
    awk '$1 == "1" { print $2, $6 }' "$out/train_${side}_$r.txt" >> "$out/train_$side.txt"
  done
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
# Median real time (3rd column of Google Benchmark's CSV; 5th: its unit) per benchmark.
median_nn() {
  awk -F, '{ gsub(/"/, "", $1); v[$1] = v[$1] " " $3; u[$1] = $5 } END { for (k in v) print k, u[k], v[k] }' "$1" |
    while read -r name unit vals; do
      echo "$name $(echo "$vals" | tr ' ' '\n' | sort -g | awk '{ a[NR] = $1 } END { print a[int((NR + 1) / 2)] }') $unit"
    done | sort
}
median_nn "$out/nn_port.csv" > "$out/nn_port.med"
median_nn "$out/nn_native.csv" > "$out/nn_native.med"
printf "%-28s %14s %14s %9s\n" "bench_nn (median, $rounds runs)" "portable" "native" "ratio"
join "$out/nn_port.med" "$out/nn_native.med" | while read -r name p unit n _; do
  printf "%-28s %11.1f %-2s %11.1f %-2s %8.3f\n" "$name" "$p" "$unit" "$n" "$unit" "$(echo "$p / $n" | bc -l)"
done
med() { cut -d' ' -f1 "$1" | sort -g | awk '{ a[NR] = $1 } END { print a[int((NR + 1) / 2)] }'; }
p="$(med "$out/train_port.txt")" n="$(med "$out/train_native.txt")"
printf "%-28s %11s /s %11s /s %8.3f  (native / portable time)\n" "bench_train env steps" "$p" "$n" "$(echo "$n / $p" | bc -l)"
echo "parameter hashes: portable $(cut -d' ' -f2 "$out/train_port.txt" | sort -u | tr '\n' ' ')" \
     "native $(cut -d' ' -f2 "$out/train_native.txt" | sort -u | tr '\n' ' ')"
