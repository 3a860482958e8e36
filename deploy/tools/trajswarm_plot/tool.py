"""What every plot tool does at the end of main(): print what it wrote, or its input error."""

import sys

from .inputs import PlotInputError


def print_outputs(tool, write_outputs, describe=str):
    """Runs write_outputs() and prints describe(path) for each path it returns, one a line; exit
    status 0. A PlotInputError is printed as "TOOL: error: ..." on stderr: exit status 2."""
    try:
        for path in write_outputs():
            print(describe(path))
    except PlotInputError as error:
        print(f"{tool}: error: {error}", file=sys.stderr)
        return 2
    return 0
