# Sourced by the make.sh of Figs. 11-13 (`. .../prelude.sh`, with their arguments): sets O (the
# suite's folder, default out/paper/obstacles) and B (the binary), and runs the obstacle suite
# (suite.sh) unless it is complete, passing the remaining arguments to every `squirm run`.
set -e
O=${1:-out/paper/obstacles}
[ $# -gt 0 ] && shift
B=${SQUIRM:-target/release/squirm}
sh "$(dirname "$0")/../obstacles/suite.sh" $O "$@"
