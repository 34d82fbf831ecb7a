#!/usr/bin/env python3
"""The Pareto curve of the distortion bound: mean charts and mean cut length against mean angle
and area discrepancy over a folder of meshes, one diskify-bench CSV per bound.

Usage: scripts/pareto.py OUT.svg LABEL=RUN.csv [LABEL=RUN.csv ...]
  e.g. scripts/pareto.py docs/pareto.svg none=p_none.csv 2=p_2.csv 1=p_1.csv 0.5=p_0.5.csv

Each CSV comes from `diskify-bench MESHES --param slim --max-distortion LABEL --csv RUN.csv`.
Also prints the table of means (Markdown). Only the standard library: the SVG is written by hand.
"""
import csv
import sys


def means(path):
    rows = [r for r in csv.DictReader(open(path)) if r["status"] == "ok"]
    keys = ["charts", "cut_length", "area_discrepancy", "angle_discrepancy", "overlap", "total"]
    return {k: sum(float(r[k]) for r in rows) / len(rows) for k in keys}, len(rows)


def panel(x0, y0, w, h, points, xlabel, ylabel, color):
    """One scatter-and-line panel; points = [(x, y, label)] in order of the bound."""
    xs = [p[0] for p in points]
    ys = [p[1] for p in points]
    xmin, xmax = 0.0, max(xs) * 1.1
    ymin, ymax = 0.0, max(ys) * 1.15

    def sx(x):
        return x0 + (x - xmin) / (xmax - xmin) * w

    def sy(y):
        return y0 + h - (y - ymin) / (ymax - ymin) * h

    out = [f'<rect x="{x0}" y="{y0}" width="{w}" height="{h}" fill="none" stroke="#888"/>']
    for i in range(6):
        gx = xmin + (xmax - xmin) * i / 5
        gy = ymin + (ymax - ymin) * i / 5
        out.append(f'<text x="{sx(gx):.1f}" y="{y0 + h + 16}" font-size="11" '
                   f'text-anchor="middle">{gx:.2f}</text>')
        out.append(f'<text x="{x0 - 6}" y="{sy(gy) + 4:.1f}" font-size="11" '
                   f'text-anchor="end">{gy:.1f}</text>')
    out.append(f'<text x="{x0 + w / 2}" y="{y0 + h + 34}" font-size="13" '
               f'text-anchor="middle">{xlabel}</text>')
    out.append(f'<text x="{x0 - 40}" y="{y0 + h / 2}" font-size="13" text-anchor="middle" '
               f'transform="rotate(-90 {x0 - 40} {y0 + h / 2})">{ylabel}</text>')
    path = " ".join(f"{'M' if i == 0 else 'L'}{sx(x):.1f},{sy(y):.1f}"
                    for i, (x, y, _) in enumerate(points))
    out.append(f'<path d="{path}" fill="none" stroke="{color}" stroke-width="2"/>')
    for x, y, label in points:
        out.append(f'<circle cx="{sx(x):.1f}" cy="{sy(y):.1f}" r="4" fill="{color}"/>')
        out.append(f'<text x="{sx(x) + 6:.1f}" y="{sy(y) - 6:.1f}" font-size="11">D={label}</text>')
    return out


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    out_path = sys.argv[1]
    runs = []
    for arg in sys.argv[2:]:
        label, path = arg.split("=", 1)
        m, n = means(path)
        runs.append((label, m, n))
    print("| --max-distortion | meshes | charts | cut length | area disc. | angle disc. | overlap | seconds |")
    print("|---|---|---|---|---|---|---|---|")
    for label, m, n in runs:
        print(f"| {label} | {n} | {m['charts']:.1f} | {m['cut_length']:.2f} | "
              f"{m['area_discrepancy']:.3f} | {m['angle_discrepancy']:.3f} | {m['overlap']:.4f} | "
              f"{m['total']:.2f} |")
    w, h, gap = 330, 220, 90
    svg = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{2 * w + gap + 120}" '
           f'height="{2 * h + 170}" font-family="sans-serif">',
           '<rect width="100%" height="100%" fill="white"/>',
           f'<text x="{w + 60}" y="24" font-size="15" text-anchor="middle">'
           'diskify-segment --param slim: mean over the shared meshes, one point per '
           '--max-distortion D</text>']
    for col, (key, name) in enumerate([("angle_discrepancy", "angle discrepancy"),
                                       ("area_discrepancy", "area discrepancy")]):
        x0 = 70 + col * (w + gap)
        svg += panel(x0, 50, w, h, [(m[key], m["charts"], l) for l, m, _ in runs],
                     name, "charts", "#c0392b")
        svg += panel(x0, 50 + h + 60, w, h, [(m[key], m["cut_length"], l) for l, m, _ in runs],
                     name, "cut length", "#2471a3")
    svg.append("</svg>")
    with open(out_path, "w") as f:
        f.write("\n".join(svg) + "\n")


if __name__ == "__main__":
    main()
