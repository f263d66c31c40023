"""``omnikin examples --out DIR``: copy the shipped example files out for editing."""

from __future__ import annotations

import shutil

import click

from ..data import EXAMPLE_KINDS, example_path
from ..errors import ConfigError
from ._common import check_output_dir, echo, printable


@click.command("examples")
@click.option(
    "--out",
    "out_dir",
    required=True,
    type=click.Path(file_okay=False),
    help="Folder to copy the examples into (created; must not hold them already).",
)
@click.option(
    "--kind",
    type=click.Choice(EXAMPLE_KINDS),
    multiple=True,
    help="Copy only these kinds (repeatable); default all.",
)
def examples(out_dir: str, kind: tuple[str, ...]) -> None:
    """Copy the example robots, scenarios, paths and studies into OUT.

    The scenarios name their robots and recorded paths relative to themselves
    (``../robots/…``), so the copied tree runs as it is:
    ``omnikin simulate OUT/scenarios/fig07_three_omni_static_model.yaml``.
    """
    out = check_output_dir(out_dir)
    kinds = kind or EXAMPLE_KINDS
    sources = [(k, example_path(k)) for k in kinds if example_path(k).is_dir()]
    clashes = [
        out / k / f.name
        for k, src in sources
        for f in sorted(src.iterdir())
        if f.is_file() and (out / k / f.name).exists()
    ]
    if clashes:
        raise ConfigError(
            f"--out {printable(out)}: {printable(clashes[0])} exists "
            f"({len(clashes)} of the example files do); choose another folder"
        )
    count = 0
    for k, src in sources:
        (out / k).mkdir(parents=True, exist_ok=True)
        for f in sorted(src.iterdir()):
            if f.is_file() and not f.name.startswith((".", "__")):
                shutil.copyfile(f, out / k / f.name)
                count += 1
    echo(f"copied {count} example files into {printable(out)} ({', '.join(k for k, _ in sources)})")
