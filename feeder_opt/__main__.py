"""``python -m feeder_opt``: the same command line as ``feeder-opt``."""

from .cli import main

if __name__ == "__main__":
    main(prog_name="feeder-opt")
