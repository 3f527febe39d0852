"""Plots a soak run's samples (scripts/soak.sh): resident memory and open file descriptors of
the launcher and of every node against time, as an SVG (no plotting package needed), and prints
each process's first, last and largest values.

usage: python3 scripts/soak_plot.py DIR/samples.csv OUT.svg
"""
import csv
import sys
from collections import defaultdict

rows = list(csv.DictReader(open(sys.argv[1])))
# Samples taken after every node had ended (only the launcher left, printing the run's summary)
# are not part of the streaming: left out, and reported.
per_time = defaultdict(int)
for r in rows:
    per_time[r["time_s"]] += 1
after = [r for r in rows if per_time[r["time_s"]] == 1]
rows = [r for r in rows if per_time[r["time_s"]] > 1]
for r in after:
    print(f"after the nodes ended, at {r['time_s']} s: {r['process']} {int(r['rss_kb']) / 1024:.1f} MB, {r['fds']} fds (left out of the plot)")
series = defaultdict(list)  # process -> [(t, rss_kb, fds)]
seen_at = defaultdict(int)
for r in rows:
    t = int(r["time_s"])
    name = r["process"]
    # Two processes are called brash: the launcher (sampled first) and the recorder node.
    if name == "brash":
        k = seen_at[t]
        seen_at[t] += 1
        name = "brash run (launcher)" if k == 0 else "recorder"
    series[name].append((t, int(r["rss_kb"] or 0), int(r["fds"] or 0)))

colours = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"]
W, H, M = 900, 300, 60
t_max = max(t for s in series.values() for t, _, _ in s) or 1


def panel(y0, key, label, unit_scale):
    vals = [v[key] * unit_scale for s in series.values() for v in s]
    v_max = max(vals) * 1.15 or 1
    out = [f'<text x="{M}" y="{y0 - 8}" font-size="14">{label}</text>',
           f'<rect x="{M}" y="{y0}" width="{W - 2 * M}" height="{H - M}" fill="none" stroke="#444"/>']
    for i in range(6):
        v = v_max * i / 5
        y = y0 + (H - M) * (1 - i / 5)
        out.append(f'<text x="{M - 6}" y="{y + 4}" font-size="11" text-anchor="end">{v:.0f}</text>')
    for i in range(6):
        t = t_max * i / 5
        x = M + (W - 2 * M) * i / 5
        out.append(f'<text x="{x}" y="{y0 + H - M + 16}" font-size="11" text-anchor="middle">{t / 60:.0f}</text>')
    out.append(f'<text x="{W / 2}" y="{y0 + H - M + 32}" font-size="12" text-anchor="middle">time (min)</text>')
    for (name, s), c in zip(sorted(series.items()), colours):
        pts = " ".join(
            f"{M + (W - 2 * M) * t / t_max:.1f},{y0 + (H - M) * (1 - v[key] * unit_scale / v_max):.1f}"
            for t, *rest in s for v in [dict(zip((1, 2), rest))])
        out.append(f'<polyline points="{pts}" fill="none" stroke="{c}" stroke-width="1.5"/>')
    return out


svg = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{2 * H + 80}" font-family="sans-serif">',
       '<rect width="100%" height="100%" fill="white"/>']
svg += panel(30, 1, "Resident memory (VmRSS), MB", 1 / 1024)
svg += panel(H + 70, 2, "Open file descriptors", 1)
for i, ((name, _), c) in enumerate(zip(sorted(series.items()), colours)):
    svg.append(f'<text x="{W - M + 5 - 150}" y="{50 + 16 * i}" font-size="12" fill="{c}">{name}</text>')
svg.append("</svg>")
open(sys.argv[2], "w").write("\n".join(svg))
for name, s in sorted(series.items()):
    rss = [v[1] for v in s]
    fds = [v[2] for v in s]
    print(f"{name:22} samples {len(s):4}  RSS first {rss[0] / 1024:6.1f} MB, last {rss[-1] / 1024:6.1f} MB, "
          f"max {max(rss) / 1024:6.1f} MB;  fds first {fds[0]}, last {fds[-1]}, min {min(fds)}, max {max(fds)}")
