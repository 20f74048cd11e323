"""Every paper figure runs (on a tiny configuration) and writes its complete file set."""
import csv
import math
import re

import pytest

from chainslit.cli import main as cli
from chainslit.figures import paper, style


@pytest.fixture(scope="module")
def tiny_all(tmp_path_factory):
    out = tmp_path_factory.mktemp("figures")
    gallery = tmp_path_factory.mktemp("gallery")
    text = paper.run_figure("all", str(out), trajectories=300, tiny=True, gallery=str(gallery))
    return out, gallery, text


@pytest.mark.parametrize("key", sorted(paper.PAPER_FIGURES))
def test_each_figure_writes_png_svg_csv_and_caption(tiny_all, key):
    out, _, _ = tiny_all
    stems = {p.stem for p in out.glob(f"{key}_*.png")}
    assert len(stems) == 1, stems
    stem = stems.pop()
    assert re.fullmatch(rf"{key}_[a-z0-9_]+", stem)
    from PIL import Image

    with Image.open(out / f"{stem}.png") as im:
        dpi = im.info.get("dpi", (0, 0))
    assert min(dpi) >= style.DPI - 1
    assert (out / f"{stem}.svg").read_text().lstrip().startswith("<?xml")
    with open(out / f"{stem}.csv") as fh:
        rows = list(csv.reader(fh))
    assert len(rows) >= 2 and all(len(r) == len(rows[0]) for r in rows)
    cap = (out / f"{stem}.md").read_text()
    number = int(key[3:])
    assert cap.startswith(f"# Fig. {number}:")
    for section in ("**Parameters**", "**Command**", f"chainslit figures {key}", "**Sources**",
                    "**The paper and ours**"):
        assert section in cap


def test_table1_and_gallery(tiny_all):
    out, gallery, text = tiny_all
    assert (out / "table1.csv").is_file()
    md = (out / "table1.md").read_text()
    assert "| H/d |" in md and "slit-multipole at the paper's orders" in md
    index = (gallery / "figures.md").read_text()
    for key in paper.PAPER_FIGURES:
        assert f"](figures/{key}_" in index
    sizes = sum(p.stat().st_size for p in (gallery / "figures").glob("*.png"))
    assert 0 < sizes < 5e6
    assert "wrote into" in text


def test_captions_state_the_comparison_in_numbers(tiny_all):
    out, _, _ = tiny_all
    for key in ("fig05", "fig06", "fig13", "fig18", "fig19"):
        cap = next(out.glob(f"{key}_*.md")).read_text()
        comparison = cap.split("**The paper and ours**", 1)[1]
        assert re.search(r"\d\.\d", comparison), key


def test_every_figure_meets_the_print_rules(tiny_all):
    stems = [k for k in style.LAYOUT if k[:5] in paper.PAPER_FIGURES]
    assert len(stems) >= len(paper.PAPER_FIGURES)
    broken = {k: style.LAYOUT[k] for k in stems if style.LAYOUT[k]}
    assert not broken, broken


def test_legend_colours_keep_their_meaning_across_figures(tiny_all):
    seen = {}
    for stem, entries in style.LEGENDS.items():
        for label, colour in entries:
            m = re.match(r"N = (\d)\b", label)
            if m:
                assert colour == style.colour(int(m.group(1))), (stem, label, colour)
            m = re.fullmatch(r"(\d+(?:\.\d+)?)°", label)
            if m:
                assert colour == style.theta_colour(float(m.group(1))), (stem, label)
            m = re.search(r"Pe = ([\d.]+)", label)
            if m:
                assert colour == style.pe_colour(float(m.group(1))), (stem, label)
            seen.setdefault(label, set()).add(colour)
    assert seen
    assert {k: v for k, v in seen.items() if len(v) > 1} == {}


def test_agreement_page_collects_every_figures_claims(tiny_all):
    _, gallery, text = tiny_all
    page = (gallery / "agreement.md").read_text()
    rows = [r for r in page.splitlines() if re.match(r"\| \d+ \|", r)]
    assert len(rows) >= 40 and "claims in" in text
    figures = set()
    for r in rows:
        cells = [c.strip() for c in r.strip().strip("|").split(" | ")]
        assert len(cells) == 5, r
        assert cells[4].split(":")[0] in style.VERDICTS, r
        figures.add(int(cells[0]))
    # tiny runs draw one system in Figs. 15-16 (their claims compare systems)
    assert set(range(2, 15)) | {17, 18, 19} <= figures
    counted = re.search(r"Verdicts: agrees (\d+), agrees roughly (\d+), differs (\d+)", page)
    assert sum(map(int, counted.groups())) == len(rows)


def test_fixed_colour_per_chain_length():
    assert len(set(style.N_COLOURS.values())) == len(style.N_COLOURS)
    assert style.colour(5) == style.N_COLOURS[5]


def test_cli_names_and_bad_input(tmp_path, capsys):
    assert cli.main(["figures", "fig01", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "fig01_geometry.svg").is_file()
    assert cli.main(["figures", "fig99"]) == 2
    assert "invalid choice" in capsys.readouterr().err
    assert cli.main(["figures", "rheology", "--trajectories", "1"]) == 2
    assert "--trajectories must be >= 2" in capsys.readouterr().err


def test_poiseuille_figure_writes_its_file_set(tmp_path, monkeypatch):
    """``chainslit figures poiseuille`` (tiny): builds the coarse two-drive table it needs into
    the table directory and writes PNG, SVG, CSV and caption; the caption states what is not
    compared (published sphere values)."""
    monkeypatch.setenv("CHAINSLIT_TABLES", str(tmp_path / "tables"))
    out = tmp_path / "figs"
    text = paper.run_figure("poiseuille", str(out), trajectories=256, tiny=True)
    assert "poiseuille_channel.png" in text
    assert any((tmp_path / "tables").glob("*_pois_s1.zarr"))
    with open(out / "poiseuille_channel.csv") as fh:
        rows = list(csv.reader(fh))
    panels = {r[0] for r in rows[1:]}
    assert {"sphere", "orbit", "ensemble", "brownian profile", "brownian"} <= panels
    cap = (out / "poiseuille_channel.md").read_text()
    assert "**Not shown**" in cap and "chainslit figures poiseuille" in cap
    assert "poiseuille_orientation.png" in text
    with open(out / "poiseuille_orientation.csv") as fh:
        rows = list(csv.reader(fh))
    assert {r[0] for r in rows[1:]} == {"brownian", "smoluchowski"}
    assert {r[2] for r in rows[1:]} == {"pxpy", "pxpx"}
    assert "layout" not in text     # the print rules hold (chainslit.figures.layout)
    assert style.LAYOUT["poiseuille_channel"] == style.LAYOUT["poiseuille_orientation"] == []


def test_contact_figure_writes_its_file_set(tmp_path):
    """``chainslit figures contact`` (tiny): the study's rows hold every system and delta, the
    hard core keeps every trajectory, and the caption names what is not shown (H < Nd)."""
    out = tmp_path / "figs"
    text = paper.run_figure("contact", str(out), trajectories=256, tiny=True)
    assert "contact_study.png" in text and (out / "contact_study.svg").is_file()
    assert style.LAYOUT["contact_study"] == []
    with open(out / "contact_study.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert {(r["N"], r["delta"]) for r in rows} == {(n, d) for n in ("2", "3")
                                                     for d in ("0.0001", "0.01")}
    assert all(int(r["kept"]) == 64 for r in rows)
    assert all(math.isfinite(float(r["rel_change_Sxy_long"])) for r in rows)
    cap = (out / "contact_study.md").read_text()
    assert "**Not shown**: H < Nd" in cap and "chainslit figures contact" in cap
