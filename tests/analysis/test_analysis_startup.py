"""Start-up: light commands do not import python-control or matplotlib.

Reference: ``python -X importtime`` (the issue's check) and ``sys.modules`` of a
fresh interpreter after each command.
"""

import subprocess
import sys

import pytest


def _modules_after(code: str) -> set[str]:
    out = subprocess.run([sys.executable, "-c", code + "\nimport sys\nprint(' '.join(sys.modules))"],
                         capture_output=True, text=True, check=True)
    return set(out.stdout.split())


@pytest.mark.slow
def test_import_fullcar_vehicle_shows_no_control_and_no_matplotlib_in_importtime():
    out = subprocess.run([sys.executable, "-X", "importtime", "-c", "import fullcar.vehicle"],
                         capture_output=True, text=True, check=True)
    imported = {line.rsplit("|", 1)[-1].strip() for line in out.stderr.splitlines() if "|" in line}
    assert "fullcar.vehicle" in imported
    assert not {m for m in imported if m.split(".")[0] in ("control", "matplotlib")}


@pytest.mark.slow
@pytest.mark.parametrize("argv", [
    ["modes", "quarter2"],
    ["road", "--speed", "20", "--length", "20", "--model", "quarter2"],
])
def test_light_commands_load_neither_control_nor_matplotlib(argv, tmp_path):
    argv = argv + (["-o", str(tmp_path / "road.csv")] if argv[0] == "road" else [])
    loaded = _modules_after(f"from fullcar.cli import main\nimport contextlib, io\n"
                            f"with contextlib.redirect_stdout(io.StringIO()):\n    main({argv!r})")
    assert "control" not in loaded and "matplotlib" not in loaded
    assert "fullcar.vehicle" in loaded or argv[0] == "road"
