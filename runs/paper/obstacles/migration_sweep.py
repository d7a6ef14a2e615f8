"""The numbers docs/paper.md quotes for Fig. 11 and the inset of its panel b, from the replay
tables of several obstacle runs (`squirm replay RUN --stats trajectory,msd,migration`, which
writes trajectory.csv, msd.csv and migration.csv into RUN/stats) and from points documented
elsewhere whose run folders are not at hand:

- per run, in the order given: the shape (gamma in degrees for the wedge, from run.toml), the
  time the obstacle's rows of trajectory.csv cover, its mean |U| / U0 (migration.csv; U0 =
  2 b1 / 3 from run.toml), its net displacement / a between its first and last rows (the table
  is unwrapped; a from run.toml), net / path with path = mean |U| x that time, the range of the
  MSD's local slopes over every lag of msd.csv and the local slope at the lags nearest a quarter,
  half, three quarters and the whole of the longest, and the fitted slope (migration.csv);
- the inset: the wedges' mean |U| / U0 and fitted slope against gamma, the runs' and the
  documented points' together in order of gamma, the change of mean |U| / U0 between
  neighbours, and whether it falls at every step from acute to obtuse (the paper's inset).

A documented point is a row of a CSV with the columns opening_angle, mean_speed (in U0),
msd_slope and source (where the number is written down), passed with --documented; the inset
marks it apart from the runs'. --png FILE draws the inset's two panels (needs matplotlib).

python3 runs/paper/obstacles/migration_sweep.py RUN... [--documented CSV] [--png FILE]
"""
import argparse
import csv
import math
import tomllib

parser = argparse.ArgumentParser()
parser.add_argument("runs", nargs="+")
parser.add_argument("--documented")
parser.add_argument("--png")
arguments = parser.parse_args()


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def run_row(run):
    with open(f"{run}/run.toml", "rb") as f:
        config = tomllib.load(f)
    squirmers = config["squirmers"]
    speed_unit = 2 * squirmers.get("b1", 1.5) / 3
    radius = squirmers.get("radius", 1.0)
    obstacle = config["obstacles"][0]
    gamma = obstacle["opening_angle"] if obstacle["shape"] == "wedge" else None
    (migration,) = rows(f"{run}/stats/migration.csv")
    path = [r for r in rows(f"{run}/stats/trajectory.csv") if r["body"] == "obstacle" and r["id"] == "0"]
    first, last = path[0], path[-1]
    span = float(last["time"]) - float(first["time"])
    net = math.dist(*[[float(r[axis]) for axis in "xyz"] for r in (first, last)]) / radius
    speed = float(migration["mean_speed"]) / speed_unit
    msd = [r for r in rows(f"{run}/stats/msd.csv") if r["obstacle"] == "0"]
    lags = [float(r["lag_time"]) for r in msd]
    slopes = [float(r["local_slope"]) for r in msd]
    finite = [s for s in slopes if not math.isnan(s)]

    def nearest(fraction):
        k = min(range(len(lags)), key=lambda k: abs(lags[k] - fraction * lags[-1]))
        return f"{slopes[k]:.2f} at {lags[k]:.2f}"

    local = f"{min(finite):.2f} to {max(finite):.2f} ({', '.join(nearest(q) for q in (0.25, 0.5, 0.75, 1.0))})"
    shape = f"wedge, gamma = {gamma:g} degrees" if gamma is not None else obstacle["shape"]
    print(
        f"| {shape} | {float(first['time']):.2f} to {float(last['time']):.2f} | {speed:.3f} | {net:.2f} |"
        f" {net / (speed * speed_unit * span / radius):.2f} | {local} | {float(migration['msd_slope']):.2f} |"
    )
    return gamma, speed, float(migration["msd_slope"]), run


print("| run | t covered | mean \\|U\\| / U0 | net displacement / a | net / path | MSD local slopes: range (at the lags nearest 1/4, 1/2, 3/4, 1 of the longest) | fitted slope |")
print("|---|---|---|---|---|---|---|")
measured = [point for point in map(run_row, arguments.runs) if point[0] is not None]
documented = []
if arguments.documented:
    documented = [
        (float(r["opening_angle"]), float(r["mean_speed"]), float(r["msd_slope"]), r["source"])
        for r in rows(arguments.documented)
    ]
points = sorted([(*p, "run") for p in measured] + [(*p, "documented") for p in documented])

print()
print("| gamma (degrees) | mean \\|U\\| / U0 | change from the previous gamma | fitted MSD slope | from |")
print("|---|---|---|---|---|")
for k, (gamma, speed, slope, where, kind) in enumerate(points):
    change = f"{speed - points[k - 1][1]:+.3f}" if k else ""
    print(f"| {gamma:g} | {speed:.3f} | {change} | {slope:.2f} | {kind}: {where} |")
if len(points) >= 2:
    falls = all(b[1] < a[1] for a, b in zip(points, points[1:]))
    print()
    print(f"mean |U| falls at every step from acute to obtuse: {'yes' if falls else 'no'} ({len(points)} angles)")

if arguments.png:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, panels = plt.subplots(1, 2, figsize=(7, 2.8), layout="constrained")
    for panel, column, label in [(panels[0], 1, "<|U_cyl|> / U0"), (panels[1], 2, "fitted MSD slope")]:
        panel.plot([p[0] for p in points], [p[column] for p in points], color="0.6", zorder=1)
        for kind, marker in [("run", "o"), ("documented", "s")]:
            chosen = [p for p in points if p[4] == kind]
            if not chosen:
                continue
            panel.scatter([p[0] for p in chosen], [p[column] for p in chosen], marker=marker, label=kind, zorder=2)
        panel.set_xlabel("opening angle gamma (degrees)")
        panel.set_ylabel(label)
    panels[0].legend()
    figure.suptitle("The wedge: mean speed and MSD slope against gamma (Fig. 11b inset)")
    figure.savefig(arguments.png, dpi=100)
