"""``python -m omnikin …`` is the ``omnikin`` command."""

from .cli import run

if __name__ == "__main__":
    run()
