"""Steady speeds of the reduced Fig. 1 runs (make.sh): the mean of |U_p| / U0 over the last fifth
of each run from replay's speed.csv, in boxes L = 8 and 12, the extrapolation to an unbounded
fluid U(L) = U_inf (1 - C a / L), and the O(Re) prediction 1 - 0.15 beta Re (Khair & Chisholm
2014, which the paper cites) beside it.

python3 runs/paper/fig01/steady_speeds.py OUTDIR
"""
import csv
import sys
import tomllib

out = sys.argv[1]
boxes = [8, 12]
print("beta,re,U_box8,U_box12,U_extrapolated,one_minus_0.15_beta_re,change_over_last_fifth")
for beta in (-3, 0, 3):
    speeds = []
    drift = 0.0
    for box in boxes:
        run = f"{out}/box{box}/beta{beta}"
        with open(f"{run}/run.toml", "rb") as f:
            config = tomllib.load(f)
        u0 = 2.0 * config["squirmers"]["b1"] / 3.0
        re = config["fluid"]["re"]
        with open(f"{run}/stats/speed.csv") as f:
            rows = [(float(r["time"]), float(r["speed_0"])) for r in csv.DictReader(f)]
        tail = rows[-max(1, len(rows) // 5):]
        speeds.append(sum(u for _, u in tail) / len(tail) / u0)
        drift = max(drift, abs(tail[-1][1] - tail[0][1]) / u0)
    (l1, u1), (l2, u2) = zip(boxes, speeds)
    extrapolated = (l2 * u2 - l1 * u1) / (l2 - l1)
    print(f"{beta},{re},{u1:.4f},{u2:.4f},{extrapolated:.4f},{1 - 0.15 * beta * re:.4f},{drift:.4f}")
