"""Estimated against measured wall time of the dashboard's coarse table builds.

For a few unshipped (N, H) this starts the app's build (chainslit.app.builds: a niced child
process, 32 x 40 nodes for chains, 200 check samples) into a temporary table directory, one
at a time, and prints the estimate the app shows next to the time the build took.

    python scripts/dashboard_build_times.py [--systems 1:3.37,2:4.37,3:5.37,5:7.37]
"""
import argparse
import os
import tempfile
import time


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--systems", default="1:3.37,2:4.37,3:5.37,5:7.37",
                        help="comma-separated N:H pairs (default %(default)s)")
    args = parser.parse_args(argv)
    pairs = []
    for item in args.systems.split(","):
        n, h = item.split(":")
        pairs.append((int(n), float(h)))
    with tempfile.TemporaryDirectory() as tmp:
        os.environ["CHAINSLIT_TABLES"] = tmp
        from chainslit.app import builds

        print("| N | H/d | estimate (s) | measured (s) |\n|---|---|---|---|")
        for n, h in pairs:
            estimate = builds.estimate_seconds(n, h, "coarse")
            build = builds.start(n, h, "coarse")
            while build.state == "running":
                time.sleep(0.2)
            if build.state != "done":
                raise SystemExit(build.describe())
            print(f"| {n} | {h:g} | {estimate:.1f} | {build.seconds():.1f} |", flush=True)


if __name__ == "__main__":
    main()
