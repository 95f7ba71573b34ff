#!/usr/bin/env python3
"""Cost of the Python binding of simulate(): a 20 s run of Table I row 2 (RK4, default step),
median of 21, through ofbtune.simulate against the same run through the C++ API (the whole
Simulate() call, result freed: build/bin/simulation-bench --calls-only), with the time series
recorded (NumPy arrays in Python) and without.

Two figures, because this VM's speed drifts with the host and other jobs:
- whole calls, Python and C++ alternating in rounds (median of the per-round ratios);
- the part of each call outside the simulator's own timed work (SimulationSummary::wall_time_s,
  measured run by run, so drift between runs cancels): Python's minus C++'s is what the binding
  adds (the series copy, the arrays, the conversion), as a share of the C++ call.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_bench.py [--repeats 21] [--rounds 5]
"""
import argparse
import pathlib
import statistics
import subprocess
import time

import ofbtune

ROOT = pathlib.Path(__file__).resolve().parents[1]
ROW2 = ROOT / "scenarios" / "paper" / "table1-row2.toml"


def python_medians_ms(scenario, repeats, series):
    """Medians of the whole Python call (result freed, as the C++ side frees its summary) and of
    its part outside the simulator's wall_time_s."""
    calls, outside = [], []
    for _ in range(repeats):
        start = time.perf_counter()
        r = ofbtune.simulate(scenario, series=series)
        inside = r.wall_time_s
        del r
        calls.append(time.perf_counter() - start)
        outside.append(calls[-1] - inside)
    return statistics.median(calls) * 1e3, statistics.median(outside) * 1e3


def cxx_medians_ms(bench, repeats):
    """{series: (call, outside)} of the C++ API call, ms."""
    v = subprocess.run([str(bench), "--calls-only", "--repeats", str(repeats), "--scenario", str(ROW2)],
                       capture_output=True, text=True, check=True).stdout.split()
    v = [float(x) for x in v]
    return {False: (v[0], v[1]), True: (v[2], v[3])}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=21, help="runs per median (default 21)")
    parser.add_argument("--rounds", type=int, default=5, help="alternating Python / C++ rounds (default 5)")
    parser.add_argument("--bench", default=str(ROOT / "build" / "bin" / "simulation-bench"))
    args = parser.parse_args()
    scenario = ofbtune.load_scenario(ROW2)
    ofbtune.simulate(scenario)  # warm-up (NumPy import, first allocations)
    rounds = {True: [], False: []}
    for _ in range(args.rounds):
        cxx = cxx_medians_ms(args.bench, args.repeats)
        for series in (True, False):
            rounds[series].append((python_medians_ms(scenario, args.repeats, series), cxx[series]))
    print(f"Table I row 2, {scenario.duration_s:g} s at {scenario.sample_rate_hz:g} Hz (RK4, default step), "
          f"median of {args.repeats} per round, {args.rounds} rounds")
    for series in (True, False):
        rs = rounds[series]
        py_call = statistics.median(p[0] for p, _ in rs)
        cxx_call = statistics.median(c[0] for _, c in rs)
        whole = statistics.median(p[0] / c[0] - 1 for p, c in rs)
        added = statistics.median((p[1] - c[1]) / c[0] for p, c in rs)
        print(f"  series={series!s:5}: Python {py_call:7.3f} ms, C++ API {cxx_call:7.3f} ms; Python costs "
              f"{100 * whole:+6.1f} % (whole calls), the binding adds {100 * added:+5.1f} % (outside the simulator)")


if __name__ == "__main__":
    main()
