"""The numbers docs/paper.md quotes for Figs. 5-10, read from the panels replay.sh writes
(OUTDIR/panels/<stat>_re<Re>_beta<beta>/<stat>.csv, one `case` per run folder), one Markdown
table per figure:

- Fig. 5 (pdf_u): the peak of sigma' x PDF (a standard Gaussian peaks at 0.399) and the excess
  kurtosis of the histogram, sum x^4 p dx - 3 (0 for a Gaussian, > 0 for a sharper peak with
  heavier tails), and its skewness sum x^3 p dx (0 when symmetric).
- Fig. 6 (c_uu): C_uu at r = 1, 2, 4, 6, 9, the first r where it falls below 1/e (a correlation
  length) and its minimum over r.
- Fig. 7 (i_p) and Fig. 8 (g_r): the peak within r <= 3 (contact is r = 2) and where it is, and
  the means over the rings
  r = 3.5-4.5, 5.5-6.5, 7.5-8.5 (the paper's lattice peaks at 4, 6, 8).
- Fig. 9 (pdf_speed): mean, standard deviation and mode of the speed histogram.
- Fig. 10 (mean_speeds): <mean |u|> and <mean |U_p|>.

python3 runs/paper/monolayers/table.py OUTDIR
"""
import csv
import json
import math
import os
import re
import sys
from collections import defaultdict

out = sys.argv[1]


def cases(stat, reynolds, beta):
    """{area fraction: [(x, y...)]} of one panel, None when the panel is not there."""
    path = f"{out}/panels/{stat}_re{reynolds}_beta{beta}/{stat}.csv"
    if not os.path.exists(path):
        return None
    rows = defaultdict(list)
    with open(path) as f:
        for row in csv.DictReader(f):
            if "case" in row:
                phi = re.search(r"phi([0-9.]+?)/?$", row["case"]).group(1)
            else:
                # A panel of one run (no --compare) has no case column: its summary names the
                # area fraction placed, which rounds to the nominal one.
                with open(os.path.dirname(path) + "/summary.json") as summary:
                    phi = f"{json.load(summary)['concentration']:.2f}"
            rows[phi].append(row)
    return rows


def number(text):
    return float(text) if text not in ("", "nan", "NaN") else math.nan


def ring_mean(points, low, high):
    values = [y for x, y in points if low <= x <= high and not math.isnan(y)]
    return sum(values) / len(values) if values else math.nan


def peak(points):
    return max((p for p in points if not math.isnan(p[1])), key=lambda p: p[1])


def pdf_u(rows):
    points = [(number(r["u_over_sigma"]), number(r["sigma_times_pdf"])) for r in rows]
    width = points[1][0] - points[0][0]
    moment = lambda k: sum(x**k * p for x, p in points) * width
    return [f"{peak(points)[1]:.3f}", f"{moment(4) - 3:.2f}", f"{moment(3):+.3f}"]


def c_uu(rows):
    points = [(number(r["r"]), number(r["c_uu"])) for r in rows]
    at = lambda target: min(points, key=lambda p: abs(p[0] - target))[1]
    length = next((x for x, y in points if y < 1 / math.e), math.nan)
    lowest = min(points, key=lambda p: p[1])
    return [f"{at(r):.3f}" for r in (1, 2, 4, 6, 9)] + [f"{length:.1f}", f"{lowest[1]:.3f} at {lowest[0]:.1f}"]


def rings(name):
    def summary(rows):
        points = [(number(r["r"]), number(r[name])) for r in rows]
        top = peak([p for p in points if p[0] <= 3.0])
        return [f"{top[1]:.2f} at {top[0]:.2f}"] + [f"{ring_mean(points, c - 0.5, c + 0.5):.2f}" for c in (4, 6, 8)]

    return summary


def pdf_speed(rows):
    points = [(number(r["speed"]), number(r["probability_density"])) for r in rows]
    total = sum(p for _, p in points)
    mean = sum(s * p for s, p in points) / total
    deviation = math.sqrt(sum((s - mean) ** 2 * p for s, p in points) / total)
    return [f"{mean:.3f}", f"{deviation:.3f}", f"{peak(points)[0]:.2f}"]


def mean_speeds(rows):
    row = rows[0]
    return [f"{number(row['mean_fluid_speed']):.3f}", f"{number(row['mean_particle_speed']):.3f}"]


figures = [
    ("Fig. 5", "pdf_u", ["peak of sigma' x PDF", "excess kurtosis", "skewness"], pdf_u),
    ("Fig. 6", "c_uu", ["C(1)", "C(2)", "C(4)", "C(6)", "C(9)", "C < 1/e from r", "minimum"], c_uu),
    ("Fig. 7", "i_p", ["peak (r <= 3)", "r 3.5-4.5", "r 5.5-6.5", "r 7.5-8.5"], rings("i_p")),
    ("Fig. 8", "g_r", ["peak (r <= 3)", "r 3.5-4.5", "r 5.5-6.5", "r 7.5-8.5"], rings("g")),
    ("Fig. 9", "pdf_speed", ["mean", "standard deviation", "mode"], pdf_speed),
    ("Fig. 10", "mean_speeds", ["<mean \\|u\\|>", "<mean \\|U_p\\|>"], mean_speeds),
]
for title, stat, columns, summarize in figures:
    print(f"\n{title} ({stat})\n")
    print("| Re | beta | phi | " + " | ".join(columns) + " |")
    print("|---" * (len(columns) + 3) + "|")
    for reynolds in ("0.01", "1.0"):
        for beta in ("-3", "3"):
            panel = cases(stat, reynolds, beta)
            for phi, rows in sorted((panel or {}).items(), key=lambda item: float(item[0])):
                print(f"| {reynolds} | {beta} | {float(phi):.0%} | " + " | ".join(summarize(rows)) + " |")
