#!/usr/bin/env python3
"""Table I row 2 from Python: simulate the baseline gains, tune certified gains robust over the
paper's Table II mismatch set, certify them with Ipopt, and plot the tracking error before and
after (matplotlib). The same workflow as the README's CLI quick start.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/row2_tune_certify.py [--out out]
"""
import argparse
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
try:
    import ofbtune
except ImportError:  # not on PYTHONPATH: the build tree's module
    sys.path.insert(0, str(ROOT / "build" / "python"))
    import ofbtune

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out", help="output folder (default out)")
    parser.add_argument("--evaluations", type=int, default=200, help="tuning budget (default 200)")
    parser.add_argument("--threads", type=int, default=0, help="threads (default 0 = all cores)")
    args = parser.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    scenario = ofbtune.load_scenario(ROOT / "scenarios" / "paper" / "table1-row2.toml")
    before = ofbtune.simulate(scenario)
    print(f"baseline gains: RMS tracking {before.rms_tracking_deg.round(4)} deg")

    def progress(e):
        if e["index"] % 50 == 0 or e["index"] == e["budget"]:
            print(f"  tune: {e['index']}/{e['budget']} ({e['stage']}), best cost {e['best_cost']:.4g}", file=sys.stderr)

    result = ofbtune.tune(scenario, mismatch=0.3, certify=True, evaluations=args.evaluations, threads=args.threads,
                          progress=progress)
    print(result.report(), end="")
    if not result.exportable:
        print(f"no certified gains: {result.message}", file=sys.stderr)
        return 1
    result.save(out / "row2-python.json")

    certificate = ofbtune.certify(result.gains, scenario=scenario)
    print(f"certificate: {certificate['status']}, margin {certificate['margin']:.4g}, "
          f"binding {certificate['binding_term']} ({certificate['delay_set']['description']})")

    after = ofbtune.simulate(scenario, gains=result.gains)
    print(f"tuned gains: RMS tracking {after.rms_tracking_deg.round(4)} deg")

    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(9, 6))
    for j, ax in enumerate(axes):
        for run, label in ((before, "baseline (alpha 10, k 50; not certified)"), (after, "tuned, certified")):
            ax.plot(run.t, np.degrees(run.q[:, j] - run.x_d[:, j]), label=label, lw=0.8)
        ax.set_ylabel(f"q{j + 1} - x_d{j + 1} (deg)")
        ax.grid(True)
    axes[0].legend(loc="upper right")
    axes[0].set_title("Table I row 2: tracking error before and after tuning")
    axes[-1].set_xlabel("t (s)")
    fig.tight_layout()
    fig.savefig(out / "row2-python.png", dpi=120)
    print(f"figure: {out / 'row2-python.png'}, gains: {out / 'row2-python.json'}")
    return 0 if certificate["certified"] else 1


if __name__ == "__main__":
    sys.exit(main())
