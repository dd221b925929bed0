#!/usr/bin/env python3
"""Stacked bars of the cycle's stage times against map size, like the paper's Fig. 6.

Usage: scripts/plot_cycle_times.py BENCH.json OUT.svg
BENCH.json: predmap_bench --benchmark_filter='FullCycle/' --benchmark_repetitions=5
            --benchmark_report_aggregates_only=true --benchmark_out=BENCH.json
Uses the median aggregates' per-stage counters; plain SVG, no plotting library needed.
"""
import json
import sys

STAGES = [("median_ms", "median filter", "#4c72b0"), ("shadow_ms", "shadow filling", "#8172b2"),
          ("normals_ms", "normals", "#64b5cd"), ("segmentation_ms", "segmentation", "#55a868"),
          ("detection_ms", "detection", "#ccb974"), ("tracking_ms", "tracking", "#dd8452"),
          ("prediction_ms", "20 prediction maps", "#c44e52")]


def main(src, dst):
    runs = [b for b in json.load(open(src))["benchmarks"]
            if b.get("aggregate_name") == "median" and b["name"].startswith("BM_FullCycle/")]
    if not runs:
        sys.exit("no BM_FullCycle/N median aggregates in " + src)
    runs.sort(key=lambda b: b["cells"])
    w, h, left, bottom, top = 640, 400, 70, 60, 30
    peak = max(sum(b[k] for k, _, _ in STAGES) for b in runs) * 1.15
    bar = (w - left - 190) / len(runs) * 0.6
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">',
           f'<rect width="{w}" height="{h}" fill="white"/>']
    y = lambda ms: h - bottom - (h - bottom - top) * ms / peak
    step = 0.25 if peak < 1.5 else 0.5
    t = 0.0
    while t <= peak:
        out.append(f'<line x1="{left}" x2="{w - 190}" y1="{y(t):.1f}" y2="{y(t):.1f}" stroke="#ddd"/>')
        out.append(f'<text x="{left - 8}" y="{y(t) + 4:.1f}" text-anchor="end">{t:g}</text>')
        t += step
    for i, b in enumerate(runs):
        x = left + (i + 0.2) * (w - left - 190) / len(runs)
        base = 0.0
        for key, _, colour in STAGES:
            out.append(f'<rect x="{x:.1f}" y="{y(base + b[key]):.1f}" width="{bar:.1f}" '
                       f'height="{y(base) - y(base + b[key]):.1f}" fill="{colour}"/>')
            base += b[key]
        n = int(round(b["cells"] ** 0.5))
        out.append(f'<text x="{x + bar / 2:.1f}" y="{h - bottom + 18}" text-anchor="middle">{n}x{n}</text>')
        out.append(f'<text x="{x + bar / 2:.1f}" y="{y(b["real_time"]) - 6:.1f}" text-anchor="middle">'
                   f'{b["real_time"]:.2f} ms</text>')
    out.append(f'<text x="{left + (w - left - 190) / 2}" y="{h - 15}" text-anchor="middle">map size (cells of 2 cm)</text>')
    out.append(f'<text x="18" y="{top + (h - top - bottom) / 2}" transform="rotate(-90 18 {top + (h - top - bottom) / 2})" '
               'text-anchor="middle">cycle time, ms (median, one core)</text>')
    for i, (_, label, colour) in enumerate(reversed(STAGES)):
        yy = top + 10 + i * 20
        out.append(f'<rect x="{w - 175}" y="{yy - 10}" width="12" height="12" fill="{colour}"/>')
        out.append(f'<text x="{w - 158}" y="{yy}">{label}</text>')
    out.append("</svg>")
    open(dst, "w").write("\n".join(out) + "\n")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
