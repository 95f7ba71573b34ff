#!/usr/bin/env bash
# `ofbtune sweep` throughput (README "`ofbtune sweep`" > Measured), medians of REPEAT runs:
#  1. points/s of a simulate campaign of the 20 s Table I row-2 scenario (400 points), 1 and 2
#     threads, fsync every 0.2 s (default) and after every row;
#  2. with ofbtune-mpi (if built): 1 -> 2 ranks (one thread each, rank 0 computing too);
#  3. per-point MPI overhead: 2000 near-empty points (1 ms runs) on one thread in-process vs. on
#     rank 1 of 2 with rank 0 only coordinating (--rank0-threads 0), startup subtracted.
# Each row also gives the CPU time per point (user + system of the command and its children, e.g.
# the MPI ranks, median of REPEAT): on a shared machine points/s measures the other jobs too, CPU
# per point does much less; 2 free cores give about 2000 / (CPU ms per point) points/s.
# Usage: bench/sweep_bench.sh [BUILD_DIR] [REPEAT]   (from the repository root)
set -euo pipefail
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
build=${1:-build}
repeat=${2:-5}
bin=$build/bin
work=$(mktemp -d /tmp/ofbtune-sweep-bench-XXXXXX)
trap 'rm -rf "$work"' EXIT
root=$(pwd)
mpirun=(mpirun --oversubscribe)
[ "$(id -u)" -eq 0 ] && mpirun+=(--allow-run-as-root)
export OMPI_MCA_btl=self,vader

campaign() {  # campaign NAME POINTS DURATION_S
  local offsets=$(( $2 / 4 ))
  cat > "$work/$1.toml" <<TOML
[campaign]
scenarios = ["$root/scenarios/paper/table1-row2.toml"]
[[axis]]
name = "offset_ms"
shortcut = "delay_offset_ms"
range = [5, 30]
count = $offsets
[[axis]]
name = "amplitude_ms"
shortcut = "delay_amplitude_ms"
values = [0, 1, 2, 3]
[[axis]]
name = "duration_s"
key = "scenario.duration_s"
values = [$3]
TOML
}

# seconds COMMAND...: "wall cpu" seconds of one run (results folder removed first).
seconds() {
  rm -rf "$work/out"
  /usr/bin/time -f "%e %U %S" -o "$work/time" "$@" -o "$work/out" -q --no-plot > /dev/null
  awk '{ print $1, $2 + $3 }' "$work/time"
}
median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
measure() {  # measure LABEL POINTS COMMAND...
  local label=$1 points=$2; shift 2
  for _ in $(seq "$repeat"); do seconds "$@"; done > "$work/runs"
  local m=$(cut -d' ' -f1 "$work/runs" | median) cpu=$(cut -d' ' -f2 "$work/runs" | median)
  printf "%-52s %8.3f s  %8.1f points/s  %7.2f ms CPU per point\n" "$label" "$m" "$(echo "$points / $m" | bc -l)" \
    "$(echo "$cpu * 1000 / $points" | bc -l)"
  echo "$m" > "$work/last"
}

campaign row2 400 20
measure "simulate, 400 x 20 s row 2, 1 thread" 400 "$bin/ofbtune" sweep "$work/row2.toml" --threads 1
measure "simulate, 400 x 20 s row 2, 2 threads" 400 "$bin/ofbtune" sweep "$work/row2.toml" --threads 2
measure "simulate, 400 x 20 s row 2, 2 threads, fsync per row" 400 "$bin/ofbtune" sweep "$work/row2.toml" --threads 2 --sync-interval-s 0
if [ -x "$bin/ofbtune-mpi" ]; then
  measure "ofbtune-mpi, 1 rank x 1 thread" 400 "${mpirun[@]}" -n 1 "$bin/ofbtune-mpi" sweep "$work/row2.toml" --threads 1
  one=$(cat "$work/last")
  measure "ofbtune-mpi, 2 ranks x 1 thread" 400 "${mpirun[@]}" -n 2 "$bin/ofbtune-mpi" sweep "$work/row2.toml" --threads 1
  two=$(cat "$work/last")
  printf "%-52s %8.2f x\n" "scaling 1 -> 2 ranks" "$(echo "$one / $two" | bc -l)"
  campaign tiny 2000 0.001
  campaign single 4 0.001
  measure "in-process, 2000 x 1 ms runs, 1 thread" 2000 "$bin/ofbtune" sweep "$work/tiny.toml" --threads 1
  local_s=$(cat "$work/last")
  measure "in-process, 4 x 1 ms runs (startup)" 4 "$bin/ofbtune" sweep "$work/single.toml" --threads 1
  local0=$(cat "$work/last")
  measure "ofbtune-mpi 2 ranks, all on rank 1, 2000 x 1 ms" 2000 "${mpirun[@]}" -n 2 "$bin/ofbtune-mpi" sweep "$work/tiny.toml" --threads 1 --rank0-threads 0
  mpi_s=$(cat "$work/last")
  measure "ofbtune-mpi 2 ranks, 4 x 1 ms (startup)" 4 "${mpirun[@]}" -n 2 "$bin/ofbtune-mpi" sweep "$work/single.toml" --threads 1 --rank0-threads 0
  mpi0=$(cat "$work/last")
  printf "%-52s %8.3f ms\n" "MPI overhead per point" "$(echo "(($mpi_s - $mpi0) - ($local_s - $local0)) / 1996 * 1000" | bc -l)"
fi
