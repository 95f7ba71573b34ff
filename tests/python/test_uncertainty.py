"""Plant uncertainty from Python: simulate_uncertainty gives the CLI's figures as (samples, joints)
arrays; tune takes the plant samples into its set and aggregates them by CVaR."""
import math

import numpy as np
import pytest

import ofbtune
from conftest import ROW2, cli_json

UNCERTAIN = ROW2.read_text().replace('name = "table1-row2"', 'name = "row2-uncertain"').replace(
    "duration_s = 20.0", "duration_s = 2.0") + """
[uncertainty]
scale = [0.8, 1.3]
friction_scale = [[0.5, 1.5], [0.5, 1.5]]
samples = 4
"""


@pytest.fixture
def uncertain(tmp_path):
    path = tmp_path / "uncertain.toml"
    path.write_text(UNCERTAIN)
    return path


def test_simulate_uncertainty_matches_the_cli(uncertain):
    assert "duration_s = 2.0" in UNCERTAIN
    r = ofbtune.simulate_uncertainty(str(uncertain), threads=2)
    assert r["rms_tracking_deg"].shape == (4, 2) and r["diverged"].shape == (4,)
    cli = cli_json("ofbtune", "simulate", uncertain, "--uncertainty", "--json")
    for k, run in enumerate(cli["uncertainty"]["runs"]):
        assert list(r["rms_tracking_deg"][k]) == run["rms_tracking_deg"]
        assert r["perturbations"][k] == run["perturbation"]
    assert r["spread"] == {key: cli["uncertainty"][key] for key in r["spread"]}
    assert list(r["nominal"].rms_tracking_deg) == cli["nominal"]["rms_tracking_deg"]
    # an override of the table
    more = ofbtune.simulate_uncertainty(str(uncertain), samples=8, sampling="random", seed=3)
    assert more["rms_torque_Nm"].shape == (8, 2) and not np.isnan(more["rms_torque_Nm"]).any()
    with pytest.raises(ValueError, match="sampling = 'halton' is unknown"):
        ofbtune.simulate_uncertainty(str(uncertain), sampling="halton")


def test_tune_with_plant_samples_and_cvar(uncertain):
    r = ofbtune.tune(str(uncertain), plant_uncertainty=True, aggregation="cvar", cvar_level=0.5, evaluations=3,
                     threads=2, long_run_factor=0)
    meta = r.to_dict()["gains_file"]["metadata"]
    assert r.found and meta["cvar_level"] == 0.5 and meta["plant_uncertainty"]["runs"] == 4
    names = [s["name"] for s in meta["scenarios"]]
    assert names == [f"row2-uncertain#{k}" for k in range(4)]
    costs = sorted((s["cost"] for s in meta["scenarios"]), reverse=True)
    assert math.isclose(meta["cost"], (costs[0] + costs[1]) / 2, rel_tol=1e-12)  # the worst half of 4
    with pytest.raises(ValueError, match="cvar_level"):
        ofbtune.tune(str(uncertain), aggregation="cvar", cvar_level=1.0, evaluations=2)
