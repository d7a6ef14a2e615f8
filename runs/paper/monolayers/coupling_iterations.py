"""Per finished run (its `.complete` marker) of the monolayer suite: the implicit coupling's fluid responses per step
(`coupling_iterations` of /diagnostics: mean and max over the logged steps), the largest CFL
number and the most contacts at once, read from the run's log segments with the reference MCAP
reader (the `mcap` package of tests/python_env/requirements.txt).

python3 runs/paper/monolayers/coupling_iterations.py OUTDIR
"""
import glob
import json
import sys

from mcap.reader import make_reader

out = sys.argv[1]
print("| run | logged steps | coupling iterations per step (mean, max) | largest CFL | most contacts |")
print("|---|---|---|---|---|")
for marker in sorted(glob.glob(f"{out}/re*/beta*/phi*/.complete")):
    run = marker[: -len("/.complete")]
    diagnostics = []
    for segment in sorted(glob.glob(f"{run}/log/segment-*.mcap")):
        with open(segment, "rb") as f:
            for _, _, message in make_reader(f).iter_messages(topics=["/diagnostics"]):
                diagnostics.append(json.loads(message.data))
    if not diagnostics:
        continue
    iterations = [d.get("coupling_iterations", 0) for d in diagnostics]
    name = run[len(out):].strip("/")
    print(
        f"| {name} | {diagnostics[-1]['step']} | {sum(iterations) / len(iterations):.2f}, {max(iterations)} | "
        f"{max(d['cfl'] for d in diagnostics):.3f} | {max(d['contacts'] for d in diagnostics)} |"
    )
