"""Tests for the chainslit command line (chainslit.cli.main) with a fake engine model."""
import json
import math
import re
import subprocess
import sys
import types

import numpy as np
import pytest

import chainslit
from chainslit.chain.geometry import S_INF, validate_chain, validate_model_name
from chainslit.cli import main as cli

FAKE_MODELS = {"free": "no walls (fake)", "slit-fts": "two walls, FTS level (fake)"}

# S/S_INF chosen so that S_xy/S_INF = 0.75, S1/S_INF = 0.3 - 0.1 = 0.2, S2/S_INF = 0.1 + 0.4 = 0.5
S_OVER_SINF = np.array([[0.1, 0.75, 0.02], [0.75, 0.3, -0.05], [0.02, -0.05, -0.4]])


@pytest.fixture
def fake_engine(monkeypatch):
    """Replace chainslit.chain_response and chainslit.models by fakes; record the calls."""
    calls = []

    def chain_response(n, h, x, p, model="slit-fts", **options):
        validate_model_name(model, FAKE_MODELS)
        n, h, x, p = validate_chain(n, h, x, p)
        calls.append({"n": n, "h": h, "x": x, "p": p, "model": model, "options": options})
        return types.SimpleNamespace(
            U=np.array([0.01, x - 0.25, -0.002]),
            Omega=np.array([0.0, 0.003, 0.45]),
            S=S_OVER_SINF * S_INF,
        )

    monkeypatch.setattr(chainslit, "chain_response", chain_response, raising=False)
    monkeypatch.setattr(chainslit, "models", lambda: dict(FAKE_MODELS), raising=False)
    return calls


def _value(out, label):
    """The first number after ``label`` on its line of the text output."""
    line = next(ln for ln in out.splitlines() if ln.startswith(label))
    return float(line[len(label):].split()[0])


def _vector(out, label):
    line = next(ln for ln in out.splitlines() if ln.startswith(label))
    inner = line[line.index("(") + 1:line.index(")")]
    return np.array([float(v) for v in inner.split(",")])


RESPONSE = ["response", "--n", "2", "--h", "4", "--x", "2", "--theta", "90", "--phi", "0"]


def test_help_exits_zero(capsys):
    assert cli.main(["--help"]) == 0
    out = capsys.readouterr().out
    assert "usage: chainslit" in out
    for name in cli.SUBCOMMANDS:
        assert name in out


@pytest.mark.parametrize("name", sorted(cli.SUBCOMMANDS))
def test_every_subcommand_has_help(name, capsys):
    assert cli.main([name, "--help"]) == 0
    assert f"usage: chainslit {name}" in capsys.readouterr().out


def test_version(capsys):
    assert cli.main(["--version"]) == 0
    assert re.match(r"chainslit \S+", capsys.readouterr().out)


def test_no_subcommand_prints_help_and_fails(capsys):
    assert cli.main([]) == 2
    assert "usage: chainslit" in capsys.readouterr().err


def test_registry_shape():
    for name, entry in cli.SUBCOMMANDS.items():
        add_arguments, run = entry
        assert callable(add_arguments) and callable(run), name
        assert cli._first_line(add_arguments), f"{name}: add_arguments needs a docstring"


def test_response_text_output(fake_engine, capsys):
    assert cli.main(RESPONSE) == 0
    out = capsys.readouterr().out

    (call,) = fake_engine
    assert (call["n"], call["h"], call["x"], call["model"], call["options"]) == (
        2, 4.0, 2.0, "slit-fts", {})
    np.testing.assert_allclose(call["p"], [1.0, 0.0, 0.0], atol=1e-15)  # theta=90, phi=0 deg

    np.testing.assert_allclose(_vector(out, "U "), [0.01, 1.75, -0.002])
    np.testing.assert_allclose(_vector(out, "U' = U - x ey"), [0.01, -0.25, -0.002])
    np.testing.assert_allclose(_vector(out, "Omega"), [0.0, 0.003, 0.45])
    assert _value(out, "S_xy/S_INF") == pytest.approx(0.75)
    assert _value(out, "S1/S_INF") == pytest.approx(0.2)
    assert _value(out, "S2/S_INF") == pytest.approx(0.5)
    # S/S_INF matrix rows, 4 significant digits
    rows = [ln for ln in out.splitlines() if ln.strip().startswith("[")]
    matrix = np.array([[float(v) for v in r.strip().strip("[]").split()] for r in rows])
    np.testing.assert_allclose(matrix, S_OVER_SINF)
    # dimer along the wall normal at x = 2 in h = 4: centres at 1.5 and 2.5
    gap_rows = [ln.split() for ln in out.splitlines() if re.match(r"^\s+\d+\s", ln)]
    np.testing.assert_allclose(np.array(gap_rows, dtype=float), [[1, 1.0, 2.0], [2, 2.0, 1.0]])
    assert _value(out, "chain gap") == pytest.approx(1.0)
    assert _value(out, "time") >= 0.0
    assert re.search(r"^model\s+slit-fts; options \(defaults\)$", out, re.M)


def test_response_options_and_model(fake_engine, capsys):
    argv = [*RESPONSE, "--model", "free", "--option", "L=4", "--option", "tol=1e-8",
            "--option", "method=lu", "--option", "refine=true", "--option", "h_cut=inf"]
    assert cli.main(argv) == 0
    (call,) = fake_engine
    assert call["model"] == "free"
    assert call["options"] == {"L": 4, "tol": 1e-8, "method": "lu", "refine": True,
                               "h_cut": math.inf}
    assert type(call["options"]["L"]) is int
    assert "L=4" in capsys.readouterr().out


def test_response_json_output(fake_engine, capsys):
    argv = ["response", "--n", "3", "--h", "inf", "--x", "1.5", "--theta", "90", "--phi", "90",
            "--json"]
    assert cli.main(argv) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["h"] == "inf"
    np.testing.assert_allclose(record["p"], [0.0, 1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(record["U_rel"], [0.01, -0.25, -0.002])
    np.testing.assert_allclose(record["S_over_S_INF"], S_OVER_SINF)
    np.testing.assert_allclose(record["S"], S_OVER_SINF * S_INF)
    assert record["Sxy_over_S_INF"] == pytest.approx(0.75)
    assert record["S1_over_S_INF"] == pytest.approx(0.2)
    assert record["S2_over_S_INF"] == pytest.approx(0.5)
    np.testing.assert_allclose(record["gaps_lower"], [1.0, 1.0, 1.0])
    assert record["gaps_upper"] == ["inf"] * 3
    assert record["chain_gap"] == pytest.approx(1.0)


def test_models_lists_registry(fake_engine, capsys):
    assert cli.main(["models"]) == 0
    out = capsys.readouterr().out
    for name, description in FAKE_MODELS.items():
        assert re.search(rf"^{re.escape(name)}\s+{re.escape(description)}$", out, re.M)
    assert cli.main(["models", "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == FAKE_MODELS


def _assert_one_line_error(capsys, pattern):
    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert len(lines) == 1, captured.err
    assert lines[0].startswith("chainslit: error: ")
    assert re.search(pattern, lines[0]), lines[0]
    assert "Traceback" not in captured.err + captured.out


@pytest.mark.parametrize(
    "argv, pattern",
    [
        (["response", "--n", "0", "--h", "4", "--x", "2", "--theta", "90", "--phi", "0"],
         r"n must be an integer"),
        (["response", "--n", "2", "--h", "0.9", "--x", "2", "--theta", "90", "--phi", "0"],
         r"h must be > 1 \(wall separation in sphere diameters\), got 0\.9"),
        (["response", "--n", "2", "--h", "nan", "--x", "2", "--theta", "90", "--phi", "0"],
         r"h must be > 1"),
        (["response", "--n", "2", "--h", "4", "--x", "0.6", "--theta", "90", "--phi", "0"],
         r"lower wall.*gap must be > 0"),
        (["response", "--n", "2", "--h", "4", "--x", "2", "--theta", "nan", "--phi", "0"],
         r"theta must be a finite number"),
        ([*RESPONSE, "--model", "nope"], r"unknown model 'nope'; available: free, slit-fts"),
        ([*RESPONSE, "--option", "L"], r"--option must be KEY=VALUE"),
        ([*RESPONSE, "--option", "L=2", "--option", "L=3"], r"--option L given more than once"),
        ([*RESPONSE, "--option", "x=3"], r"--option x=\.\.\. is not a model option"),
        (["response", "--n", "two", "--h", "4", "--x", "2", "--theta", "90", "--phi", "0"],
         r"argument --n: invalid int value: 'two'"),
        (["response", "--n", "2"], r"required"),
        (["bogus"], r"invalid choice"),
    ],
)
def test_bad_input_one_line_exit_2(fake_engine, capsys, argv, pattern):
    assert cli.main(argv) == 2
    _assert_one_line_error(capsys, pattern)
    assert not fake_engine


def test_errors_from_the_model_are_one_line(monkeypatch, capsys):
    def raise_file_not_found(*args, **kwargs):
        raise FileNotFoundError("no table for n=2, h=4\navailable: (3, 6)")

    monkeypatch.setattr(chainslit, "chain_response", raise_file_not_found, raising=False)
    assert cli.main(RESPONSE) == 2
    _assert_one_line_error(capsys, r"no table for n=2, h=4 available: \(3, 6\)")


def test_other_exceptions_are_one_line_and_not_swallowed_with_debug(monkeypatch, capsys):
    # docs/contract.md section 9: a bug is one 'internal error' line (exit 2) and --debug
    # re-raises it, traceback and all
    def broken(*args, **kwargs):
        raise RuntimeError("bug")

    monkeypatch.setattr(chainslit, "chain_response", broken, raising=False)
    assert cli.main(RESPONSE) == 2
    _assert_one_line_error(capsys, r"internal error \(RuntimeError: bug\)")
    with pytest.raises(RuntimeError, match="bug"):
        cli.main(["--debug", *RESPONSE])


@pytest.mark.parametrize(
    "text, value",
    [("4", 4), ("-2", -2), ("1e-8", 1e-8), ("0.5", 0.5), ("inf", math.inf), ("True", True),
     ("false", False), ("lu", "lu"), ("", "")],
)
def test_parse_option_value(text, value):
    parsed = cli.parse_option_value(text)
    assert parsed == value and type(parsed) is type(value)


def test_python_dash_m_engine_usage_error():
    proc = subprocess.run(
        [sys.executable, "-m", "chainslit", "response", "--n", "two", "--h", "4", "--x", "2",
         "--theta", "90", "--phi", "0"],
        capture_output=True, text=True, timeout=120,
    )
    assert proc.returncode == 2
    assert proc.stderr.splitlines() == [
        "chainslit: error: argument --n: invalid int value: 'two' "
        "(see 'chainslit response --help')"
    ]
    assert proc.stdout == ""


def test_poiseuille_from_the_command_line(tmp_path, capsys):
    """tabulate --drives shear poiseuille, then orbit and rheology --flow poiseuille from it; a
    table of the shear drive alone is refused in one line naming the missing drive."""
    tabs = tmp_path / "tabs"
    assert cli.main(["tabulate", "--n", "2", "--h", "3", "--resolution", "coarse", "--out",
                     str(tabs), "--drives", "shear", "poiseuille", "--check-samples", "0",
                     "--no-progress"]) == 0
    assert "_pois_s1.zarr" in capsys.readouterr().out
    assert cli.main(["orbit", "--n", "2", "--h", "3", "--x", "1.0", "--theta", "50", "--flow",
                     "poiseuille", "--table-dir", str(tabs), "--out", str(tmp_path / "o")]) == 0
    out = capsys.readouterr().out
    drift = float(re.search(r"drift\s+(\S+)", out).group(1))
    # the chain is carried downstream, slower than the centreline (v_max = wall rate H / 4)
    assert 0.0 < drift < 3.0 / 4.0
    assert cli.main(["rheology", "--n", "2", "--h", "3", "--flow", "poiseuille", "--table-dir",
                     str(tabs), "--trajectories", "512", "--t-max", "20", "--out",
                     str(tmp_path / "r")]) == 0
    out = capsys.readouterr().out
    assert "flow-rate change dQ/Q0 = -" in out and "simple shear only" in out
    assert cli.main(["orbit", "--n", "3", "--h", "4.5", "--x", "2.0", "--theta", "50",
                     "--flow", "poiseuille", "--out", str(tmp_path / "o2")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("chainslit: error: no table holding the Poiseuille drive")
    assert len(err.strip().splitlines()) == 1


def test_contact_from_the_command_line(tmp_path, capsys):
    """orbit and rheology --contact: the orbit reports its contact statistics (the gap held
    at delta), the ensemble keeps every trajectory; a bad model is one line, exit 2."""
    assert cli.main(["orbit", "--n", "3", "--h", "4.5", "--x", "0.8", "--theta", "85", "--phi",
                     "80", "--periods", "1", "--t-end", "100", "--contact",
                     "hardcore:delta=1e-3", "--out", str(tmp_path / "o")]) == 0
    out = capsys.readouterr().out
    line = re.search(r"contact\s+.*HardCore.*smallest gap (\S+) \[d\]", out)
    assert line and abs(float(line.group(1)) - 1e-3) < 1e-8
    assert cli.main(["rheology", "--n", "3", "--h", "4.5", "--trajectories", "256", "--t-max",
                     "20", "--contact", "repulsion:strength=10,debye_length=0.01", "--out",
                     str(tmp_path / "r")]) == 0
    capsys.readouterr()
    for spec, msg in (("sticky", "--contact must be none"),
                      ("hardcore:delta=0.7", "delta must be < 0.5 d")):
        assert cli.main(["orbit", "--n", "3", "--h", "4.5", "--x", "2", "--theta", "50",
                         "--contact", spec, "--out", str(tmp_path / "o3")]) == 2
        err = capsys.readouterr().err
        assert err.startswith("chainslit: error: ") and msg in err
        assert len(err.strip().splitlines()) == 1
