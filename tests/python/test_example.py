"""examples/python/row2_tune_certify.py runs end to end (short budget) and writes its figure and
a gains file that `ofbverify check` certifies."""
import subprocess
import sys

from conftest import ROOT, ROW2, run_cli


def test_example_tunes_certifies_and_plots(tmp_path):
    script = ROOT / "examples" / "python" / "row2_tune_certify.py"
    p = subprocess.run([sys.executable, str(script), "--out", str(tmp_path), "--evaluations", "40", "--threads", "2"],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "certificate: certified" in p.stdout
    png = tmp_path / "row2-python.png"
    assert png.stat().st_size > 10000 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    status, out, _ = run_cli("ofbverify", "check", tmp_path / "row2-python.json", "--scenario", ROW2)
    assert status == 0 and "CERTIFIED" in out
