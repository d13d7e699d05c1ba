"""``python -m synth``: the same as the ``synth`` console command."""

from synth.cli import main

if __name__ == "__main__":
    main()
