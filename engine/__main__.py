"""Run the ``chainslit`` command line as ``python -m engine``."""
from chainslit.cli.main import main

raise SystemExit(main())
