"""The README's Python example runs as written, from any directory."""

import re
import subprocess
import sys
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_example_runs_from_another_directory(tmp_path):
    block = re.search(r"```python\n(.*?)```", README.read_text(), re.S).group(1)
    script = block + "\nprint('impact', round(result.metrics.impact_peak_bw, 3), len(many))\n"
    proc = subprocess.run(
        [sys.executable, "-c", script], cwd=tmp_path, capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0, proc.stderr
    # the shipped 5-DOF file is the default preset: its impact peak is the README's 2.16 BW
    assert "impact 2.164 3" in proc.stdout
    assert list(tmp_path.iterdir()) == []
