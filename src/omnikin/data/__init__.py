"""Files shipped with omnikin: the example robots, scenarios, recorded paths, studies and real
robots' logs (a few OptiOdom runs, MIT, with their LICENSE).

They install with the package (``pip install omnikin`` from anywhere has them), and a source
checkout sees the same files as ``examples/`` at its top.  ``omnikin examples --out DIR`` copies
them out for editing.

>>> from omnikin.data import example_path
>>> example_path("robots").name
'robots'
>>> (example_path("robots") / "four_mecanum.yaml").is_file()
True
"""

from __future__ import annotations
from .._checks import show

from pathlib import Path

__all__ = ["EXAMPLE_KINDS", "example_path"]

#: The folders of examples, by kind.
EXAMPLE_KINDS = ("robots", "scenarios", "paths", "studies", "logs")


def example_path(kind: str | None = None) -> Path:
    """The folder of shipped examples of one kind, or of all of them.

    Parameters
    ----------
    kind : {"robots", "scenarios", "paths", "studies", "logs"} or None
        Which examples; ``None`` for the folder that holds every kind.

    Returns
    -------
    pathlib.Path
        An existing folder inside the installed package.

    Raises
    ------
    ValueError
        ``kind`` is not one of :data:`EXAMPLE_KINDS`.

    Examples
    --------
    >>> sorted(p.name for p in example_path("paths").glob("*.csv"))
    ['recorded_lap.csv']
    """
    root = Path(__file__).resolve().parent / "examples"
    if kind is None:
        return root
    if kind not in EXAMPLE_KINDS:
        raise ValueError(f"kind = {show(kind)}: expected one of {', '.join(EXAMPLE_KINDS)}")
    return root / kind
