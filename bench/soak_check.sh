#!/usr/bin/env bash
# Reads a soak TSV (tests/integration/soak.sh: t_s, process, pid, age_s,
# rss_kb, fds, threads; the run directory as process "run_dir" — shown, not
# judged — and "run_dir_but_record", sizes in rss_kb) and checks that nothing grew after the warm-up: for every process
# name and metric, the median over the last quarter of the run after warm-up
# ("end") is at most 10 % above the median over the first quarter ("start").
# A process's samples count once it has run --settle seconds (a process just
# restarted after a kill is still starting up; its level is not a leak).
#   bench/soak_check.sh TSV [--warmup S] [--settle S] [--limit PCT] [--by-role]
# --by-role pools the processes of one role (agent0.0 ... agent1.1 -> agent):
# for runs so short that a window holds one life of each process. A Fast DDS
# agent's level differs from life to life (31 to 44 MB settled at the start of
# lives in one ctest run, with steps of 5-12 MB near peer restarts; docs/soak.md),
# so one process's window median is one life's luck; the role's is a median
# over several lives, and a leak in the role still shows.
# Prints one table row per process and metric; exits 1 naming every one that grew.
#   bench/soak_check.sh TSV --lives [--settle S]
# Instead: each process (name and pid) that lived at least 600 s, its RSS over
# the first quarter of its settled samples against the last (growth within a
# life), and per role the range of RSS over all its lives.
set -euo pipefail
tsv="${1:?usage: soak_check.sh TSV [--warmup S] [--settle S] [--limit PCT]}"; shift
warmup="" settle=30 limit=10 lives=0 by_role=0
while [ $# -gt 0 ]; do
  case "$1" in
    --warmup) warmup="$2"; shift 2 ;;
    --settle) settle="$2"; shift 2 ;;
    --limit) limit="$2"; shift 2 ;;
    --lives) lives=1; shift ;;
    --by-role) by_role=1; shift ;;
    *) echo "soak_check: unknown option '$1'" >&2; exit 2 ;;
  esac
done
[ -s "$tsv" ] || { echo "soak_check: $tsv: missing or empty" >&2; exit 2; }
if [ "$lives" = 1 ]; then
  awk -F'\t' -v settle="$settle" 'NR > 1 && $2 !~ /^run_dir/ && $4 + 0 >= settle {
      k = $2 " (pid " $3 ")"; n[k]++; v[k, n[k]] = $5; if (!(k in t0)) t0[k] = $1; t1[k] = $1 }
    END { for (k in n) if (t1[k] - t0[k] >= 600) {
      m = int(n[k] / 4); a = 0; b = 0
      for (i = 1; i <= m; i++) { a += v[k, i]; b += v[k, n[k] - m + i] }
      printf "%s lived %d s: RSS %.0f -> %.0f kB (%+.1f %%)\n", k, t1[k] - t0[k], a / m, b / m, 100 * (b - a) / a } }' "$tsv" | sort
  # And per role, the range of every settled sample of all its lives.
  awk -F'\t' -v settle="$settle" 'NR > 1 && $2 !~ /^run_dir/ && $4 + 0 >= settle {
      r = $2; sub(/[0-9.]+$/, "", r); if (!(r in lo) || $5 + 0 < lo[r]) lo[r] = $5 + 0; if ($5 + 0 > hi[r]) hi[r] = $5 + 0 }
    END { for (r in lo) printf "every %s life: RSS %d..%d kB\n", r, lo[r], hi[r] }' "$tsv" | sort
  exit 0
fi
# Default warm-up: the first sixth of the run (5 min of 30).
end="$(awk -F'\t' 'NR > 1 { t = $1 } END { print t + 0 }' "$tsv")"
[ -n "$warmup" ] || warmup=$((end / 6))
awk -F'\t' -v w="$warmup" -v settle="$settle" -v end="$end" -v limit="$limit" -v by_role="$by_role" '
  function median(key,   n, i, j, t, v) {
    n = split(vals[key], v, " ")
    for (i = 2; i <= n; i++) { t = v[i] + 0; for (j = i - 1; j >= 1 && v[j] + 0 > t; j--) v[j + 1] = v[j]; v[j + 1] = t }
    return n ? (n % 2 ? v[(n + 1) / 2] : (v[n / 2] + v[n / 2 + 1]) / 2) : ""
  }
  NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
  {
    t = $1 + 0
    if (t < w) next
    if ($2 !~ /^run_dir/ && $4 + 0 < settle) next
    q = (end - w) / 4
    part = t < w + q ? "start" : (t >= end - q ? "end" : "")
    if (part == "") next
    p = $2
    if (by_role && p !~ /^run_dir/) sub(/[0-9.]+$/, "", p)
    names[p] = 1
    split("rss_kb fds threads", ms, " ")
    for (k = 1; k <= 3; k++) {
      if ($col[ms[k]] == "-") continue
      vals[p SUBSEP ms[k] SUBSEP part] = vals[p SUBSEP ms[k] SUBSEP part] " " $col[ms[k]]
    }
  }
  END {
    printf "| process | metric | start (median) | end (median) | change |\n| --- | --- | --- | --- | --- |\n"
    split("rss_kb fds threads", ms, " ")
    bad = 0
    n = 0
    for (p in names) { for (j = n; j >= 1 && sorted[j] > p; j--) sorted[j + 1] = sorted[j]; sorted[j + 1] = p; n++ }
    for (i = 1; i <= n; i++) for (k = 1; k <= 3; k++) {
      p = sorted[i]; m = ms[k]
      a = median(p SUBSEP m SUBSEP "start"); b = median(p SUBSEP m SUBSEP "end")
      if (a == "" && b == "") continue
      mname = p ~ /^run_dir/ ? "size_kb" : m
      if (a == "" || b == "") { printf "| %s | %s | %s | %s | (no settled samples in one window) |\n", p, mname, a, b; continue }
      c = a > 0 ? 100 * (b - a) / a : 0
      # The whole run dir includes the training record, which grows by design: shown, not judged.
      judged = p != "run_dir"
      printf "| %s | %s | %s | %s | %+.1f %%%s |\n", p, mname, a, b, c, (judged ? "" : " (not judged)")
      if (judged && c > limit) { bad = 1; grew = grew " " p "/" mname "(" sprintf("%+.1f", c) "%)" }
    }
    printf "(warm-up %d s; windows of %d s after it; samples of processes younger than %d s left out%s)\n", w, (end - w) / 4, settle, (by_role ? "; the processes of each role pooled" : "")
    if (bad) { print "soak_check: grew by more than " limit " %:" grew > "/dev/stderr"; exit 1 }
    print "soak_check: nothing grew by more than " limit " % after the warm-up"
  }' "$tsv"
