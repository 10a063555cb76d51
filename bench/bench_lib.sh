# Sourced by the bench/*.sh scripts: what they all need of a RunLog
# (logging/metrics.csv, one row per update) and the default-learner set-up
# that bench_runtime.sh and bench_security.sh compare their runs with.

# median: the median of the numbers on stdin ("-" when there are none).
median() { sort -g | awk '{ v[NR] = $1 } END { print (NR ? v[int((NR + 1) / 2)] : "-") }'; }
# median_col CSV COLUMN: median over rows 2.. (the first update includes start-up).
median_col() {
  awk -F, -v c="$2" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == c) k = i; next }
                     NR > 2 { print $k }' "$1" | median
}

# bench_uavloc [BUILD_DIR]: sets build (default $here/build) and bin, the
# uavloc there; exits 2 saying so when it is not built.
bench_uavloc() {
  build="${1:-$here/build}"
  bin="$build/uavloc"
  [ -x "$bin" ] || { echo "no $bin (build first)" >&2; exit 2; }
}

# bench_default_learner NAME: a scratch dir (removed at exit), a private DDS
# domain and the base arguments of a default-learner run (T=128, B=32,
# nothing but training). Sets tmp, config, domain, T, B and base; needs here.
bench_default_learner() {
  tmp="$(mktemp -d "/tmp/uavloc_$1.XXXXXX")"
  trap 'rm -rf "$tmp"' EXIT
  config="$here/deploy/configs/loopback_fastdds.textproto"
  domain=$((100 + $$ % 100))
  T=128 B=32
  # learner.threads=1: in-process training on one core, the per-process
  # baseline these tables compare the (single-threaded) DDS processes with;
  # `bench_train --threads 1,2` gives the multi-core rate.
  base=(--config "$config" --set eval.every_env_steps=0 --set logging.checkpoint_every_env_steps=0
        --set logging.quiet=true --set topology.envs_per_world=$B --set learner.rollout_steps=$T
        --set topology.domain_id=$domain --set logging.run_dir="$tmp/runs" --set learner.threads=1)
}
