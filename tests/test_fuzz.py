"""The fuzz suite (tests/fuzz): hostile and broken inputs through every command that reads them.

A quick subset runs here; ``make fuzz`` runs the full set (``WRINKLES_FUZZ=full``). Each case runs
in a child process under a 4 GiB address-space limit and a 30 s alarm (tests/fuzz/runner.py).
"""

import json
import os
import subprocess
import sys
from dataclasses import asdict
from pathlib import Path

import pytest

from conftest import shared_data

HERE = Path(__file__).resolve().parent
FULL = os.environ.get("WRINKLES_FUZZ", "") == "full"

pytestmark = [pytest.mark.landmarks, pytest.mark.gl]


def _run(tmp_path, full: bool):
    from fuzz.cases import build

    shared_data("frl_london_neutral_smiling", "136_03.jpg")
    shared_data("rocketbox_face_rig", "Female_Adult_01.glb")
    cases = build(tmp_path, full)
    (tmp_path / "cases.json").write_text(json.dumps([asdict(c) for c in cases]))
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(HERE), str(HERE.parent / "src")]))
    proc = subprocess.run(
        [sys.executable, str(HERE / "fuzz" / "runner.py"), str(tmp_path / "cases.json"), str(tmp_path / "results.json"),
         str(tmp_path / "decoy")],
        env=env, capture_output=True, text=True, timeout=1800,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-3000:]
    results = json.loads((tmp_path / "results.json").read_text())
    assert len(results) == len(cases)
    failures = [f"{r['name']}: {r['failure']} (exit {r['rc']}; {r['stderr']})" for r in results if r["failure"]]
    counts = {k: sum(1 for c in cases if c.expect == k) for k in ("bad", "any", "ok")}
    print(f"\n{len(cases)} fuzz cases ({counts}), {len(failures)} failed, slowest "
          f"{max(r['seconds'] for r in results):.1f} s")  # fmt: skip
    assert not failures, "\n".join(failures[:40])
    return cases, results


def test_the_quick_fuzz_subset(tmp_path):
    cases, _ = _run(tmp_path, full=False)
    assert len(cases) >= 60


@pytest.mark.slow
@pytest.mark.skipif(not FULL, reason="the full fuzz set runs with `make fuzz` (WRINKLES_FUZZ=full)")
def test_the_full_fuzz_set(tmp_path):
    cases, _ = _run(tmp_path, full=True)
    assert len(cases) >= 500
