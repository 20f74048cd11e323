"""``chainslit serve``: the Panel dashboard (:mod:`chainslit.app`) on a local port, offline.

The dashboard is imported only when the server starts, so the rest of the command
line works without the ``dashboard`` extra.
"""
DEFAULT_PORT = 5006
DEFAULT_ADDRESS = "127.0.0.1"


def add_serve_arguments(parser):
    """Serve the interactive dashboard over the shipped tables (needs no internet)."""
    parser.add_argument("--port", type=int, default=DEFAULT_PORT,
                        help="TCP port (default %(default)s; 0 picks a free one)")
    parser.add_argument("--address", default=DEFAULT_ADDRESS,
                        help="address to listen on (default %(default)s)")
    parser.add_argument("--allow-websocket-origin", action="append", default=[],
                        metavar="HOST[:PORT]",
                        help="extra allowed browser origin, repeatable (e.g. for a tunnel)")
    parser.add_argument("--show", action="store_true", help="open a browser tab")
    parser.add_argument("--tolerance", default=None, metavar="TOL",
                        help="initial value of the dashboard's tolerance control ('off' or a "
                             "number > 0): the orbit explorer picks the cheapest measured "
                             "integrator rtol, the ensemble views the smallest ensemble, whose "
                             "error (engine/measure/data/speed_accuracy.csv) is <= TOL (default off)")


def run_serve(args):
    """Run the dashboard server (see :func:`add_serve_arguments`); returns 0 when stopped."""
    if not 0 <= args.port <= 65535:
        raise ValueError(f"--port must be in 0..65535, got {args.port}")
    from chainslit.measure.lookup import check_tolerance

    text = args.tolerance
    tolerance = (None if text is None or text.strip().lower() == "off"
                 else check_tolerance(text))
    try:
        import holoviews  # noqa: F401
        import panel  # noqa: F401
    except ImportError as exc:
        raise ValueError(f"the dashboard needs the 'dashboard' extra ({exc}); install it with "
                         "pip install -e '.[dashboard]'") from None
    check_port_free(args.address, args.port)
    from chainslit.app.main import serve

    serve(args.port, args.address, args.allow_websocket_origin, args.show, tolerance)
    return 0


def check_port_free(address, port):
    """ValueError naming --port when ``address:port`` cannot be listened on (another server
    holds it), before the dashboard starts its worker processes."""
    import socket

    if port == 0:
        return
    with socket.socket(socket.AF_INET6 if ":" in address else socket.AF_INET) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            s.bind((address, port))
        except OSError as exc:
            raise ValueError(f"--port {port}: cannot listen on {address}:{port} ({exc.strerror}; "
                             "another server may hold it: choose another port, e.g. "
                             "make serve PORT=5007)") from None

