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
