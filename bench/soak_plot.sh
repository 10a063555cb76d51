#!/usr/bin/env bash
# Draws a soak TSV (tests/integration/soak.sh) as one SVG: four panels over
# time — RSS (MiB), open file descriptors, threads per process, and the run
# directory's size (MiB) — one line per process name (a restarted process
# keeps its name; the dip after a kill is its new start). Vertical ticks on
# the time axis mark the kills read from the soak's own output, if given.
#   bench/soak_plot.sh TSV OUT.svg [TITLE] [SOAK_OUTPUT]
# Plain awk (mawk): the product ships no Python.
set -euo pipefail
tsv="${1:?usage: soak_plot.sh TSV OUT.svg [TITLE] [SOAK_OUTPUT]}" svg="${2:?usage: soak_plot.sh TSV OUT.svg [TITLE] [SOAK_OUTPUT]}"
title="${3:-soak}" kills="${4:-/dev/null}"
[ -s "$tsv" ] || { echo "soak_plot: $tsv: missing or empty" >&2; exit 2; }
# Kill times: "soak: +123 s kill -9 NAME ..." lines.
kill_times="$(sed -nE 's/^soak: \+([0-9]+) s kill -9 .*/\1/p' "$kills" | tr '\n' ' ')"
awk -F'\t' -v title="$title" -v kill_times="$kill_times" '
  BEGIN {
    W = 900; H = 190; L = 70; R = 150; TOP = 40; GAP = 30
    split("rss_kb fds threads size", metric, " ")
    split("RSS (MiB)|open file descriptors|threads|run directory (MiB)", label, "|")
    split("#1f77b4 #ff7f0e #2ca02c #d62728 #9467bd #8c564b #e377c2 #7f7f7f", color, " ")
  }
  NR == 1 { next }
  {
    t = $1 + 0; if (t > tmax) tmax = t
    p = $2
    if (!(p in idx)) { idx[p] = ++np; pname[np] = p }
    if (p ~ /^run_dir/) { add(4, p, t, $5 / 1024); next }
    add(1, p, t, $5 / 1024); add(2, p, t, $6 + 0); add(3, p, t, $7 + 0)
  }
  function add(m, p, t, v) {
    pts[m, p] = pts[m, p] " " t "," v
    if (!((m) in ymax) || v > ymax[m]) ymax[m] = v
  }
  function x(t) { return L + (tmax > 0 ? t / tmax : 0) * (W - L - R) }
  function y(m, v,   top) { top = TOP + (m - 1) * (H + GAP); return top + H - (ymax[m] > 0 ? v / (ymax[m] * 1.1) : 0) * H }
  END {
    total = TOP + 4 * (H + GAP) + 20
    printf "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" font-family=\"sans-serif\" font-size=\"11\">\n", W, total
    printf "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n"
    printf "<text x=\"%d\" y=\"20\" font-size=\"14\">%s</text>\n", L, title
    nk = split(kill_times, kt, " ")
    for (m = 1; m <= 4; m++) {
      top = TOP + (m - 1) * (H + GAP)
      printf "<rect x=\"%d\" y=\"%d\" width=\"%d\" height=\"%d\" fill=\"none\" stroke=\"#999\"/>\n", L, top, W - L - R, H
      printf "<text x=\"%d\" y=\"%d\">%s</text>\n", L + 4, top + 12, label[m]
      for (g = 0; g <= 4; g++) {
        v = ymax[m] * 1.1 * g / 4
        printf "<text x=\"%d\" y=\"%.1f\" text-anchor=\"end\">%.4g</text>\n", L - 4, y(m, v) + 4, v
      }
      for (k = 1; k <= nk; k++) printf "<line x1=\"%.1f\" x2=\"%.1f\" y1=\"%d\" y2=\"%d\" stroke=\"#c00\" stroke-opacity=\"0.35\"/>\n", x(kt[k]), x(kt[k]), top + H - 6, top + H
      for (i = 1; i <= np; i++) {
        p = pname[i]
        if (!((m, p) in pts)) continue
        n = split(pts[m, p], pt, " ")
        line = ""
        for (j = 1; j <= n; j++) { split(pt[j], xy, ","); line = line sprintf("%.1f,%.1f ", x(xy[1]), y(m, xy[2])) }
        printf "<polyline fill=\"none\" stroke=\"%s\" stroke-width=\"1.2\" points=\"%s\"/>\n", color[(i - 1) % 8 + 1], line
      }
    }
    for (i = 1; i <= np; i++) printf "<text x=\"%d\" y=\"%d\" fill=\"%s\">%s</text>\n", W - R + 10, TOP + 14 * i, color[(i - 1) % 8 + 1], pname[i]
    printf "<text x=\"%d\" y=\"%d\">time since start (s), 0 .. %d; red ticks: kill -9</text>\n", L, total - 6, tmax
    print "</svg>"
  }' "$tsv" > "$svg"
echo "soak_plot: wrote $svg"
