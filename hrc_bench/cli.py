"""The ``hrc-bench`` command line. Each subcommand is (add_arguments, run); ``run`` returns the exit code."""
from __future__ import annotations

import argparse
import sys


def _list_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--group", choices=["scenarios", "humans", "anchor_providers", "agents"], default=None,
                   help="only this plugin group")


def _list_run(args) -> int:
    from hrc_bench import plugins
    groups = [args.group] if args.group else list(plugins.GROUPS)
    broken = 0
    for g in groups:
        print(f"{plugins.GROUPS[g]}:")
        for inf in plugins.info(g):
            try:
                obj = plugins.load(g, inf.name)
                vid = getattr(obj, "id", None)
                if vid is None and callable(obj) and g != "scenarios":
                    vid = getattr(obj, "id", None)
                status = f"{vid}" if isinstance(vid, str) else "ok"
                print(f"  {inf.name:<16} {status:<20} {inf.target}  [{inf.dist} {inf.dist_version}]")
            except Exception as exc:  # report and carry on: one broken plugin must not hide the rest
                broken += 1
                print(f"  {inf.name:<16} FAILED TO LOAD: {exc.__cause__ or exc}  ({inf.target})")
    if broken:
        print(f"\n{broken} plugin(s) failed to load; the others are usable.")
    return 0


def _egomap_args(p):
    p.add_argument("scenario", help="scenario id, e.g. HRC-S33-v0")
    p.add_argument("--out", default="egomaps")
    p.add_argument("--anchors", default="oracle")
    p.add_argument("--t", type=float, default=0.0, help="simulated time [s] at which to draw")


def _egomap_run(args) -> int:
    from hrc_bench.cognition.cli import egomap_command
    for path in egomap_command(args.scenario, args.out, provider=args.anchors, t=args.t):
        print(path)
    return 0


COMMANDS = {
    "list": (_list_args, _list_run, "list registered scenarios, partners, anchor providers and agents"),
    "egomap": (_egomap_args, _egomap_run, "write each agent's egocentric map with grid and anchors"),
}


def _external_commands() -> dict:
    """Subcommands contributed through the ``hrc_bench.commands`` entry-point group (e.g. ``train``)."""
    import importlib.metadata as md
    out = {}
    for ep in md.entry_points(group="hrc_bench.commands"):
        out[ep.name] = ep
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="hrc-bench", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    table = dict(COMMANDS)
    for name, ep in _external_commands().items():
        if name in table:
            continue
        try:
            add, run = ep.load()
            table[name] = (add, run, f"({ep.value})")
        except Exception as exc:
            def _broken(args, _exc=exc, _name=name):
                print(f"command {_name!r} failed to load: {_exc}", file=sys.stderr)
                return 2
            table[name] = (lambda p: None, _broken, f"unavailable: {exc}")
    for name, (add, run, helptext) in table.items():
        sp = sub.add_parser(name, help=helptext)
        add(sp)
        sp.set_defaults(_run=run)
    args = parser.parse_args(argv)
    return int(args._run(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
