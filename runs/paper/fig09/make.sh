#!/bin/sh
# Paper Fig. 9, reduced: the PDF of |U_p| for pusher and puller
# monolayers at area fractions 0.06 0.12 0.24 0.48 and Re = 0.01 and 1 (`pdf_speed`), from the monolayer
# suite of runs/paper/monolayers (full.toml at the paper's size, reduced.toml, suite.sh).
# Usage: sh runs/paper/fig09/make.sh [OUTDIR] [ARGS...]   (from the repository root, after
# `cargo build --release`; ARGS go to every `squirm run`, e.g. --steps 4 for a smoke test)
exec sh "$(dirname "$0")/../monolayers/figure.sh" pdf_speed "0.06 0.12 0.24 0.48" "$@"
