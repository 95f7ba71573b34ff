#!/usr/bin/env python3
"""Cost of the Python binding of simulate(): a 20 s run of Table I row 2, median of 21, through
ofbtune.simulate against the same run through the C++ API (the whole Simulate() call, result
freed: build/bin/simulation-bench --calls-only), with the time series recorded (NumPy arrays in
Python) and without. This VM's speed drifts with the host, so the two alternate in rounds and the
cost is the median of the per-round ratios.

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


def python_median_ms(scenario, repeats, series):
    """Median of the whole Python call, the result freed (as the C++ side frees its summary)."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        r = ofbtune.simulate(scenario, series=series)
        del r
        times.append(time.perf_counter() - start)
    return statistics.median(times) * 1e3


def cxx_median_ms(bench, repeats):
    """(without series, with series) medians of the C++ API call, ms."""
    out = subprocess.run([str(bench), "--calls-only", "--repeats", str(repeats), "--scenario", str(ROW2)],
                         capture_output=True, text=True, check=True).stdout.split()
    return float(out[0]), float(out[1])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=21, help="runs per median (default 21)")
    parser.add_argument("--rounds", type=int, default=5, help="alternating Python / C++ rounds (default 5)")
    parser.add_argument("--bench", default=str(ROOT / "build" / "bin" / "simulation-bench"))
    args = parser.parse_args()
    scenario = ofbtune.load_scenario(ROW2)
    ofbtune.simulate(scenario)  # warm-up (NumPy import, first allocations)
    rows = {True: [], False: []}
    for _ in range(args.rounds):
        cxx_plain, cxx_series = cxx_median_ms(args.bench, args.repeats)
        rows[True].append((python_median_ms(scenario, args.repeats, True), cxx_series))
        rows[False].append((python_median_ms(scenario, args.repeats, False), cxx_plain))
    print(f"Table I row 2, {scenario.duration_s:g} s at {scenario.sample_rate_hz:g} Hz (RK4, default step), "
          f"median of {args.repeats} per round, {args.rounds} rounds")
    for series in (True, False):
        py_ms = [p for p, _ in rows[series]]
        cxx_ms = [c for _, c in rows[series]]
        cost = statistics.median(p / c - 1 for p, c in rows[series])
        print(f"  series={series!s:5}: Python {statistics.median(py_ms):7.3f} ms (best round {min(py_ms):7.3f}), "
              f"C++ API {statistics.median(cxx_ms):7.3f} ms (best round {min(cxx_ms):7.3f}), "
              f"Python costs {100 * cost:+5.1f} % (median of the per-round ratios)")


if __name__ == "__main__":
    main()
