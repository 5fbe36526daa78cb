"""``python -m feeder_opt``: the same command line as ``feeder-opt``."""

from .cli import run

if __name__ == "__main__":
    run()
