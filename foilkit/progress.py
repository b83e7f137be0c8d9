"""Progress bars on long work: tqdm's, shown only at a terminal and only when asked.

    >>> bar = progress_bar(False, 10, "items")
    >>> bar.update(3); bar.close()
"""

from __future__ import annotations

import sys


class _NoBar:
    def update(self, n: int) -> None:
        pass

    def close(self) -> None:
        pass


def progress_bar(enabled: bool, total: int, desc: str, unit: str = "it"):
    """A tqdm bar of `total` steps when `enabled` and stderr is a terminal, else one
    that shows nothing (also without tqdm, which is not a core dependency)."""
    if not (enabled and sys.stderr.isatty()):
        return _NoBar()
    try:
        from tqdm import tqdm
    except ImportError:
        return _NoBar()
    return tqdm(total=total, desc=desc, unit=unit, leave=False)
