"""The ``granshock`` console script and ``python -m granshock_cli``.

``--version`` is answered before typer or the pipeline is imported; everything
else goes to the command line of :mod:`granshock_cli.cli`.
"""

import sys


def main() -> None:
    if sys.argv[1:] == ["--version"]:
        from granshock_cli import __version__

        print(f"granshock {__version__}")
        return
    from granshock_cli.cli import main as cli_main

    cli_main()


if __name__ == "__main__":
    main()
