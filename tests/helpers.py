import numpy as np


def similarity_residual(a: np.ndarray, b: np.ndarray) -> float:
    """Largest distance left after the best similarity transform of ``a`` onto ``b``, relative to b's size."""
    a0, b0 = a - a.mean(0), b - b.mean(0)
    u, sv, vt = np.linalg.svd(a0.T @ b0)
    d = 1.0 if np.linalg.det(u @ vt) > 0 else -1.0
    dm = np.diag([1.0, 1.0, d])
    rot = (u @ dm @ vt).T
    scale = float((sv * np.diag(dm)).sum() / (a0**2).sum())
    return float(np.abs(scale * a0 @ rot.T - b0).max() / np.ptp(b, axis=0).max())


def one_line_error(capsys, argv, words: str) -> str:
    """Run the CLI in-process: exit code 2, one line on stderr naming the problem, no traceback."""
    from wrinkles.cli import main

    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert words.lower() in err.lower(), err
    return err
