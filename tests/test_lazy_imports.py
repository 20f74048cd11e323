"""What an import loads at run time, in a fresh interpreter (the runtime side of test_layers.py).

Importing ``chainslit.a.b`` runs ``chainslit/__init__.py`` first, so the facade is lazy (PEP 562):
a low layer must load nothing above it, and ``import chainslit`` alone loads no subpackage.
These check which modules are loaded, not how long it takes.
"""
import importlib.util
import json
import subprocess
import sys

import pytest

LAYERS = ("hydro", "chain", "tables", "dynamics", "measure", "figures", "cli", "app")
"""chainslit's subpackages, bottom to top (the facade, layer 4, sits between dynamics and measure)."""


def loaded(statement):
    """The modules in ``sys.modules`` after ``statement`` in a fresh interpreter: chainslit's,
    and the others (top-level names)."""
    code = f"{statement}\nimport json, sys\nprint(json.dumps(sorted(sys.modules)))"
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    modules = json.loads(run.stdout.splitlines()[-1])
    ours = [m for m in modules if m.partition(".")[0] == "chainslit"]
    return ours, {m.partition(".")[0] for m in modules} - {"chainslit"}


def in_layers(modules, layers):
    return sorted(m for m in modules if m.count(".") and m.split(".")[1] in layers)


@pytest.mark.parametrize("module, above", [
    ("chainslit.hydro.fts", LAYERS[1:]),
    ("chainslit.chain.geometry", LAYERS[2:]),
], ids=["hydro.fts", "chain.geometry"])
def test_a_low_layer_loads_nothing_above_it(module, above):
    modules, _ = loaded(f"import {module}")
    assert module in modules
    assert not in_layers(modules, above), f"import {module} loaded {in_layers(modules, above)}"


def test_import_chainslit_loads_no_subpackage():
    modules, others = loaded("import chainslit")
    assert modules == ["chainslit"]
    assert "numpy" not in others


def test_cli_help_loads_no_compiled_engine():
    # `chainslit --help` builds every subcommand's parser (figures lists the paper's figures)
    modules, others = loaded("import sys\nfrom chainslit.cli.main import main\n"
                             "try:\n    main(['--help'])\nexcept SystemExit:\n    pass")
    assert "chainslit.cli.main" in modules
    assert not in_layers(modules, ("hydro", "tables", "dynamics", "measure", "app"))
    assert not {"numba", "scipy", "matplotlib", "zarr", "dask"} & others


def test_public_names_load_on_first_use():
    import chainslit

    names = [n for n in chainslit.__all__
             if n != "flows" or importlib.util.find_spec("chainslit.flows") is not None]
    for name in names:
        assert getattr(chainslit, name) is not None, name
    assert set(chainslit.__all__) | {"__version__"} <= set(dir(chainslit))
    assert isinstance(chainslit.__version__, str) and chainslit.__version__
    from chainslit import Direct, open_table, replay

    assert callable(replay) and callable(open_table) and callable(Direct)
    with pytest.raises(AttributeError, match="no attribute 'no_such_name'"):
        chainslit.no_such_name  # noqa: B018 (the attribute access is what is tested)


def test_from_chainslit_import_replay_in_a_fresh_interpreter():
    modules, _ = loaded("from chainslit import replay, open_table\nassert callable(replay)")
    assert "chainslit.dynamics.orbit_replay" in modules
