"""The print-rule checker (chainslit.figures.layout) and the colour maps of the style."""
import math

import numpy as np
import pytest

from chainslit.figures import layout, style


@pytest.fixture
def draw():
    figs = []

    def make(width="double", height=2.5, ncols=1, **kw):
        with style.style_context():
            fig, ax = style.subplots(1, ncols, width, height, **kw)
        figs.append(fig)
        return fig, ax

    yield make
    for f in figs:
        style.plt().close(f)


def _labelled(ax):
    ax.set_xlabel("$t$")
    ax.set_ylabel("$S$")


def test_a_clean_figure_passes(draw):
    fig, ax = draw("single")
    x = np.linspace(0, 1, 50)
    ax.plot(x, x ** 2, label="curve")
    _labelled(ax)
    style.legend_below(fig, ax, ncol=1)
    assert layout.problems(fig) == []


def test_legend_over_a_line_is_found(draw):
    fig, ax = draw()
    x = np.linspace(0, 1, 3)     # three vertices: the segment through the legend counts
    ax.plot(x, np.full_like(x, 0.5), label="a long label that sits on the line")
    ax.set_ylim(0.45, 0.55)
    _labelled(ax)
    ax.legend(loc="center")
    found = layout.problems(fig)
    assert any("legend of panel 0 covers" in p for p in found), found


def test_note_over_markers_is_found(draw):
    fig, ax = draw()
    ax.plot([0.2, 0.5, 0.8], [0.5, 0.5, 0.5], "o")
    _labelled(ax)
    ax.text(0.5, 0.5, "a note", ha="center", va="center")
    assert any("note 'a note'" in p for p in layout.problems(fig))


def test_small_text_wrong_width_and_missing_labels_are_found(draw):
    fig, ax = draw(ncols=2)
    fig.set_size_inches(8.5, 3.0)
    for a in ax:
        a.plot([0, 1], [0, 1])
    ax[0].set_xlabel("x")
    ax[0].set_ylabel("y")
    ax[1].set_title("six points", fontsize=6)
    found = layout.problems(fig)
    assert any(p.startswith("width 8.50 in") for p in found)
    assert any("at 6.0 pt" in p for p in found)
    assert any("panel 1" in p and "no x label" in p for p in found)
    assert any("panel 1" in p and "no y label" in p for p in found)


def test_a_shared_axis_label_counts_and_reference_lines_are_not_data(draw):
    fig, ax = draw(ncols=2, sharey=True)
    for a in ax:
        a.plot([0, 1], [0, 1])
        a.set_xlabel("x")
        a.axhline(0.5, color="0.6")
    ax[0].set_ylabel("y")
    ax[1].legend(handles=ax[1].get_lines()[:1], labels=["a"], loc="center left")
    found = layout.problems(fig)
    assert not any("label" in p for p in found), found
    assert not any("covers" in p for p in found), found   # only the reference line is there


def test_colour_maps_are_keyed_by_value():
    thetas = [style.theta_colour(t) for t in style.THETA_NODES]
    assert len(set(thetas)) == len(thetas)              # 85, 89, 90 stay apart
    assert style.theta_colour(30.0) == style.theta_colour(30)
    xs = [style.x_colour(x) for x in style.X_NODES]
    assert len(set(xs)) == len(xs)
    ratios = [style.confinement_colour(q) for q in (0.75, 1.2, 1.5, 2.0, 3.0, 4.0, math.inf)]
    assert len(set(ratios)) == len(ratios)
    pes = [style.pe_colour(p) for p in (0.1, 1.0, 10.0, 100.0, 1000.0)]
    assert len(set(pes)) == len(pes)
    assert style.pe_colour(0.0) == "#8c8c8c"
    families = [set(thetas), set(xs), set(ratios), set(pes), set(style.N_COLOURS.values())]
    for i, a in enumerate(families):                    # no colour means two things
        for b in families[i + 1:]:
            assert not a & b
    with pytest.raises(ValueError, match="width"):
        style.subplots(1, 1, "wide")


def test_claim_verdicts_follow_the_numbers():
    from chainslit.figures import claims

    with pytest.raises(ValueError, match="verdict"):
        style.claim("a", "b", "c", "fine")
    line = claims.fig05({2: 16.0, 3: 21.0, 4: 26.0, 5: 31.0}, dict.fromkeys((2, 3, 4, 5), 1.5),
                        {2: 0.3, 3: 0.4, 4: 0.5, 5: 0.6})
    assert [c[3].split(":")[0] for c in line] == ["agrees"] * 3
    bent = claims.fig05({2: 16.0, 3: 30.0, 4: 31.0, 5: 60.0}, dict.fromkeys((2, 3, 4, 5), 0.9),
                        {2: 0.6, 3: 0.5, 4: 0.4, 5: 0.3})
    assert [c[3].split(":")[0] for c in bent] == ["differs"] * 3
    lower = {5: [(1.2, 2.0), (2.0, 1.0)]}
    either = {5: [(1.2, 4.0), (2.0, 2.0)]}
    rows = claims.fig11(lower, either)
    assert rows[0][3] == "agrees" and rows[1][3] == "differs" and rows[2][3] == "agrees"
    assert "\\|" in style.claim("max |x|", "p", "o", "agrees")[0]
