"""Row-block parallelism for per-pixel chains on large images."""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor

BLOCK_ROWS = 128  # rows per block: a block's temporaries stay in cache, blocks run on all cores


def for_row_blocks(height: int, fn, block: int = BLOCK_ROWS) -> None:
    """Call ``fn(r0, r1)`` on row blocks covering ``[0, height)``, in parallel threads.

    NumPy and OpenCV release the GIL, so memory-bound per-pixel chains run on every core and in
    cache instead of streaming whole-image temporaries through memory.
    """
    starts = range(0, height, block)
    workers = min(len(starts), os.cpu_count() or 1)
    if workers <= 1:
        for r0 in starts:
            fn(r0, min(r0 + block, height))
        return
    with ThreadPoolExecutor(workers) as pool:
        list(pool.map(lambda r0: fn(r0, min(r0 + block, height)), starts))
