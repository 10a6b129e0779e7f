"""``python -m sequences SUBCOMMAND ...`` in a checkout (``python -m esec_drake.cli`` when
installed): the same dispatcher as the ``esec`` command."""
import sys

from esec_drake.cli.main import main

if __name__ == "__main__":
    sys.exit(main(command=f"python -m {__spec__.parent}"))
