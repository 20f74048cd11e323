"""Run the ``chainslit`` command line as ``python -m chainslit`` (chainslit.cli.main)."""
from chainslit.cli.main import main

raise SystemExit(main())
