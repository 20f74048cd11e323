"""The certificates of the converged tables in a directory, as a markdown table.

    python scripts/certificates.py [--path tables] [--out docs/certificates.md]

One row per converged store of the manifest: N, H, the correction order L, the
reference order L_ref, the certified total errors of U' (gammadot d), Omega
(gammadot) and S (of max |S_xy|), the reference's own change from L_ref - 1
(largest of the three), whether the targets are met, and the grid's part of the
error: the store's interpolation error against its own model (slit-multipole at
the table's L; largest normalised component, gap >= 1e-3 and 1e-8 <= gap < 1e-3,
chainslit.tables.check), where it was measured.
"""
import argparse
import json
from pathlib import Path

from chainslit.tables import store as tablestore


def rows(directory):
    man = tablestore.read_manifest(directory)
    out = []
    for e in man.get("tables", []):
        cert = e.get("certificate")
        if not cert:
            continue
        out.append((e["n"], float(e["h"]), e["options"].get("L"), cert["reference_L"],
                    cert["errors"], max(cert["reference_change"].values()), cert["met"],
                    e.get("max_error") or {}))
    return sorted(out, key=lambda r: (r[0], r[1]))


def markdown(table_rows):
    lines = ["| N | H/d | L | L_ref | U' (γ̇d) | Ω (γ̇) | S (of max S_xy) | reference change "
             "L_ref−1 → L_ref | met | interpolation, gap ≥ 1e-3 | interpolation, 1e-8 ≤ gap < 1e-3 |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]

    def fmt(v):
        return "—" if v is None else f"{v:.1e}"

    for n, h, L, lref, err, change, met, interp in table_rows:
        u = err["U'"]
        lines.append(f"| {n} | {h:g} | {L} | {lref} | {u:.1e} | "
                     f"{err['Omega']:.1e} | {err['S']:.1e} | {change:.1e} | "
                     f"{'yes' if met else '**no**'} | {fmt(interp.get('gap >= 1e-3'))} | "
                     f"{fmt(interp.get('1e-8 <= gap < 1e-3'))} |")
    return "\n".join(lines) + "\n"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--path", default=str(tablestore.shipped_dir()))
    parser.add_argument("--out", default=None)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    found = rows(Path(args.path))
    if args.json:
        print(json.dumps(found, indent=1))
        return 0
    text = markdown(found)
    met = sum(r[6] for r in found)
    text += f"\n{met} of {len(found)} converged tables meet the targets.\n"
    if args.out:
        Path(args.out).write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
