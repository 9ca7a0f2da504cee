"""The speed benchmark runs in its tiny CPU form (so the GPU script does not rot)."""

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))


def test_plan_speed_quick(tmp_path, capsys):
    import plan_speed

    out = tmp_path / "ps.json"
    assert plan_speed.main(["--device", "cpu", "--quick", "--no-torch", "--no-record", "--hands", "barrett",
                            "--out", str(out)]) == 0
    table = capsys.readouterr().out.strip().splitlines()
    assert table[-2].split()[0] == "card" and "barrett" in table[-1]
    runs = json.loads(out.read_text())["runs"]
    assert runs[0]["warp"]["seconds"] > 0 and runs[0]["starts"] == 8


def test_startup_quick(tmp_path, capsys):
    """bench/startup.py on one hand and 4 starts: every column is filled and the cached load is the fast one."""
    import startup

    out = tmp_path / "startup.json"
    assert startup.main(["--hands", "barrett", "--starts", "4", "--out", str(out)]) == 0
    table = capsys.readouterr().out.strip().splitlines()
    assert table[0].split()[:2] == ["hand", "import"] and table[-1].split()[0] == "barrett"
    row = json.loads(out.read_text())["rows"][0]
    assert row["load_cached"] < row["load_cold"] and 0 < row["planning"] < row["plan_wall"]
