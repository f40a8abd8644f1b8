"""Run fuzz cases in one process under a 4 GiB address-space limit, each under a 30 s alarm, with an
audit hook that notes any file opened under the decoy folder; write one result per case.

    python tests/fuzz/runner.py CASES.json RESULTS.json DECOY_DIR
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import os
import resource
import signal
import sys
import tempfile
import time
from pathlib import Path

ADDRESS_SPACE = 4 << 30
SECONDS = 30


class Timeout(BaseException):
    """The case ran past its alarm (a BaseException: nothing in the code under test catches it)."""


def _hash(path: str) -> str | None:
    p = Path(path)
    if not p.is_file():
        return None
    h = hashlib.sha256()
    with open(p, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
            if f.tell() > 64 << 20:  # a sparse giant: its size and first 64 MiB are enough
                h.update(str(p.stat().st_size).encode())
                break
    return h.hexdigest()


def judge(case: dict, rc, err: str, out_exists: bool, leftovers: list[str], decoy_opened: list[str]) -> str | None:
    """Why the case failed, or None when it passed."""
    lines = [ln for ln in err.splitlines() if ln.strip()]
    if "Traceback" in err:
        return "a traceback on stderr"
    if decoy_opened:
        return f"opened a file outside the asset's folder: {decoy_opened[0]}"
    if rc == "timeout":
        return f"ran past {SECONDS} s"
    stray = [ln for ln in lines if not ln.startswith(("wrinkles", "["))]
    if stray:
        return f"a stray line on stderr (not the tool's own): {stray[0][:200]}"
    if rc not in (0, 2):
        return f"exit code {rc}: {lines[-1] if lines else ''}"
    if case["expect"] == "bad" and rc != 2:
        return "a bad input was accepted (exit 0)"
    if case["expect"] == "ok" and rc != 0:
        return f"a valid input was refused: {lines[-1] if lines else ''}"
    if rc == 2:
        errors = [ln for ln in lines if ": error: " in ln]
        if len(errors) != 1 or not lines[-1].startswith("wrinkles") or ": error: " not in lines[-1]:
            return f"not one error line at the end: {lines[-3:]}"
        if case.get("words") and case["words"].lower() not in lines[-1].lower():
            return f"the error does not name {case['words']!r}: {lines[-1]}"
        if out_exists or leftovers:
            return f"an output was written after an error: {leftovers or case['output']}"
    if rc == 0 and case.get("output") and not out_exists:
        return "exit 0 but no output"
    return None


@contextlib.contextmanager
def fd_stderr(sink: io.StringIO):
    """What C libraries write to file descriptor 2 (libpng through OpenCV, say), appended to ``sink``."""
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile() as tmp:
        os.dup2(tmp.fileno(), 2)
        try:
            yield
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            sink.write(tmp.read().decode("utf-8", "replace"))


def run(cases: list[dict], decoy: str) -> list[dict]:
    """Every case in this process; returns one result dict per case."""
    from wrinkles.cli import main

    opened: list[str] = []

    def hook(event, args):
        if event == "open" and args and isinstance(args[0], (str, bytes, os.PathLike)):
            p = os.fsdecode(args[0])
            if os.path.abspath(p).startswith(decoy):
                opened.append(p)

    sys.addaudithook(hook)

    def on_alarm(signum, frame):
        raise Timeout()

    signal.signal(signal.SIGALRM, on_alarm)
    results = []
    for case in cases:
        before = {p: _hash(p) for p in case["inputs"]}
        out_dir = Path(case["output"]).parent if case.get("output") else None
        if out_dir is not None:
            out_dir.mkdir(parents=True, exist_ok=True)
        existing = set(os.listdir(out_dir)) if out_dir is not None else set()
        opened.clear()
        err, t0 = io.StringIO(), time.perf_counter()
        signal.alarm(SECONDS)
        try:
            with fd_stderr(err), contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
                rc = main(case["argv"])
        except Timeout:
            rc = "timeout"
        except MemoryError:
            rc = "MemoryError"
        except SystemExit as e:
            rc = e.code
        finally:
            signal.alarm(0)
        seconds = time.perf_counter() - t0
        out_exists = bool(case.get("output")) and Path(case["output"]).exists()
        leftovers = sorted(set(os.listdir(out_dir)) - existing) if out_dir is not None else []
        if rc == 0:
            leftovers = [f for f in leftovers if f != Path(case["output"]).name]
        why = judge(case, rc, err.getvalue(), out_exists, leftovers, list(opened))
        if why is None and any(_hash(p) != h for p, h in before.items()):
            why = "an input was changed"
        if out_exists:
            Path(case["output"]).unlink()
        last = [ln for ln in err.getvalue().splitlines() if ln.strip()][-1:] or [""]
        results.append(
            {"name": case["name"], "rc": rc, "seconds": round(seconds, 3), "failure": why, "stderr": last[0][:300]}
        )
    return results


def main() -> None:
    """Read the cases, set the limits, run, write the results."""
    cases_file, results_file, decoy = sys.argv[1:4]
    resource.setrlimit(resource.RLIMIT_AS, (ADDRESS_SPACE, ADDRESS_SPACE))
    cases = json.loads(Path(cases_file).read_text())
    results = run(cases, os.path.abspath(decoy))
    Path(results_file).write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
