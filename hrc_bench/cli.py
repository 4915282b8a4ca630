"""The ``hrc-bench`` command line: thin argparse adapters over the library.

Each subcommand is one entry of ``COMMANDS``: ``name: (add_arguments(parser), run(args) -> exit code, help)``.
Adding a subcommand is one line there. Heavy imports happen inside ``run`` so that ``--help`` stays fast.
Exit codes: 0 success; 1 the command ran but found problems (episode errors, failed checks, bad records);
2 a usage error (unknown name, bad option).
"""
from __future__ import annotations

import argparse
import os
import sys
from typing import Callable

from hrc_bench.errors import HRCError


# ----------------------------------------------------------------------------------------------- evaluate
def _evaluate_args(p: argparse.ArgumentParser) -> None:
    from hrc_bench.evaluation.manifest import DEFAULT_BASE_SEED, DEFAULT_EPISODES_PER_SCENARIO, PROTOCOLS

    p.add_argument("--agent", required=True, help="registered agent name (group hrc_bench.agents) or module:factory")
    p.add_argument("--checkpoint", default=None, help="checkpoint passed to the agent factory")
    p.add_argument("--scenarios", default="all", help="'all' or a comma list: S11,S12,... (default: all)")
    splits = sorted({s for v in PROTOCOLS.values() for s in v})
    p.add_argument("--split", "--partners", dest="split", default="test", choices=splits,
                   help="partner split: protocol v1 'test' (default) or 'train'; protocol v2 'test-id', 'test-ood' "
                        "(with --protocol v2: 'train'); --partners is the old name")
    p.add_argument("--protocol", default=None, choices=sorted(PROTOCOLS),
                   help="protocol version (default: the split's; 'train' is v1 unless --protocol v2)")
    p.add_argument("--episodes", type=int, default=None,
                   help=f"episodes per scenario (default: the protocol's, v1 {DEFAULT_EPISODES_PER_SCENARIO}, "
                        "v2 63 = whole blocks of one episode per partner model)")
    p.add_argument("--seed", type=int, default=DEFAULT_BASE_SEED, help="manifest base seed (default: the protocol's)")
    p.add_argument("--workers", type=int, default=1, help="worker processes / Ray actors; 0 = in this process")
    p.add_argument("--backend", default="local", choices=("local", "ray"))
    p.add_argument("--ray-address", default=None, help="ray.init(address=...); default: a local Ray")
    p.add_argument("--anchors", default="oracle", help="anchor provider (oracle, straight, vision, vlm)")
    p.add_argument("--out", default=None, help="output folder (default: runs/eval/<agent>-<anchors>)")
    p.add_argument("--record", type=int, default=0, metavar="N", help="write MP4 videos of the first N episodes")
    p.add_argument("--replays", action="store_true",
                   help="keep a replay of every episode in <out>/replays/ (re-simulate with `hrc-bench replay FILE`)")
    p.add_argument("--act-timeout", type=float, default=10.0, help="watchdog per act() call [s] (default 10)")
    p.add_argument("--episode-timeout", type=float, default=600.0, help="hard limit per episode [s] (default 600)")
    p.add_argument("--retry-errors", action="store_true", help="on resume, rerun episodes logged as errors")
    p.add_argument("--amend", action="store_true",
                   help="resume into a folder whose manifest changed (recalibrated partners): keep the episodes "
                        "it did not change, play the others")
    p.add_argument("--from-record", default=None, metavar="RECORD",
                   help="seed an empty --out from a committed record of the same agent (with --amend: play only "
                        "the episodes a recalibrated manifest changed)")
    p.add_argument("--train-seed", type=int, default=None, help="the checkpoint's training seed (leaderboard IQM)")
    p.add_argument("--track", default=None, metavar="NAME",
                   help="score the committed checkpoint trained on this track (100k, 1M; docs/TRAINING.md) with "
                        "--train-seed (default 0); with --checkpoint, check it was trained on it")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--profile", default="eval", help="fidelity profile: eval (default, the board's) or a faster one "
                   "(PROFILES in hrc_bench/env/config.py; speeds and gaps in docs/BENCHMARKS.md)")
    p.add_argument("--submit", action="store_true",
                   help="when the run is complete, place its record on the board (hrc-bench submit)")


def _evaluate(a: argparse.Namespace) -> int:
    from hrc_bench.evaluation.runner import EvalConfig, evaluate, summary

    split_tag = "" if a.split == "test" and a.protocol in (None, "v1") else f"-{a.split}"
    split_tag += "" if a.profile == "eval" else f"-{a.profile}"
    split_tag += f"-{a.track}" if a.track else ""
    out = a.out or f"runs/eval/{a.agent.replace(':', '_').replace('/', '_')}-{a.anchors}{split_tag}"
    cfg = EvalConfig(agent=a.agent, checkpoint=a.checkpoint, scenarios=a.scenarios, split=a.split,
                     protocol=a.protocol, episodes=a.episodes, base_seed=a.seed, anchors=a.anchors, workers=a.workers,
                     backend=a.backend, ray_address=a.ray_address, out=out, record=a.record, replays=a.replays,
                     act_timeout_s=a.act_timeout, episode_timeout_s=a.episode_timeout,
                     retry_errors=a.retry_errors, train_seed=a.train_seed, profile=a.profile,
                     amend=a.amend, from_record=a.from_record, track=a.track)
    result = evaluate(cfg, progress=not a.no_progress)
    print(summary(result))
    if a.submit:
        from hrc_bench.evaluation.submit import submit
        dest, what = submit(result.path)
        print(f"submitted → {dest} ({what}); run `hrc-bench leaderboard` to regenerate the board")
    return result.exit_code


# ------------------------------------------------------------------------------------------------ replay
def _replay_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", help="a replay (<run>/replays/<episode>.json.gz of `evaluate --replays`)")
    p.add_argument("--video", default=None, metavar="OUT.mp4", help="also render the episode to this MP4")


def _replay(a: argparse.Namespace) -> int:
    from hrc_bench.evaluation.replay import ReplayMismatch, replay

    try:
        report = replay(a.file, video=a.video)
    except ReplayMismatch as exc:   # it ran, and played another episode: exit 1; unusable input raises (exit 2)
        print(exc.report.verdict())
        return exc.exit_code
    print(report.verdict())
    return 0


# ------------------------------------------------------------------------------------------------ submit
def _submit_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("run", help="a run folder of hrc-bench evaluate (or its result.json)")
    p.add_argument("--dir", default="leaderboard/results", help="the board's records (default: leaderboard/results)")
    p.add_argument("--allow-dirty", action="store_true", help="accept a record made from a dirty checkout")


def _submit(a: argparse.Namespace) -> int:
    from hrc_bench.evaluation.submit import submit
    dest, what = submit(a.run, a.dir, allow_dirty=a.allow_dirty)
    print(f"{dest}: {what}; run `hrc-bench leaderboard` to regenerate the board")
    return 0


# -------------------------------------------------------------------------------------------- leaderboard
def _leaderboard_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--dir", default="leaderboard", help="folder of result records (default: leaderboard)")
    p.add_argument("--strict", action="store_true", help="exit 1 when any record is invalid")
    p.add_argument("--replays", default="docs/replays", metavar="DIR",
                   help="folder of typical-failure replays to link, <scenario>-failure.json.gz (default: docs/replays)")


def _leaderboard(a: argparse.Namespace) -> int:
    from hrc_bench.evaluation.leaderboard import board_warnings, render

    rep = render(a.dir, replays=a.replays)
    print(f"{len(rep.records)} record(s) rendered → {rep.readme} and {rep.html}")
    for w in board_warnings(rep.shown, rep.behaviour_digest):
        for line in w.lines:
            print(f"warning: {w.title}: {line}", file=sys.stderr)
    for path, reason in rep.bad:
        print(f"invalid record {path}: {reason}", file=sys.stderr)
    return 1 if (rep.bad and a.strict) else 0


# ------------------------------------------------------------------------------------------------ compare
def _compare_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("a", help="record A: a run folder of hrc-bench evaluate or a record file; several records of one "
                             "agent joined by commas (its training seeds) are pooled, as the board pools seeds")
    p.add_argument("b", nargs="+", help="records to pair A with, episode by episode (same manifest)")
    p.add_argument("--no-scenarios", action="store_true", help="no per-scenario counts")
    p.add_argument("--json", action="store_true", help="print the comparisons as JSON")


def _compare(a: argparse.Namespace) -> int:
    import json

    from hrc_bench.evaluation.compare import compare, format_comparisons
    comps = compare(a.a, a.b, by_scenario=not a.no_scenarios)
    print(json.dumps([c.to_dict() for c in comps], indent=2) if a.json else format_comparisons(comps))
    return 0


# -------------------------------------------------------------------------------------------- check-agent
def _check_agent_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("name", help="registered agent name or module:factory")
    p.add_argument("--checkpoint", default=None)
    p.add_argument("--scenario", default="HRC-S11-v0")
    p.add_argument("--steps", type=int, default=8)
    p.add_argument("--seed", type=int, default=0)


def _check_agent(a: argparse.Namespace) -> int:
    from hrc_bench.evaluation.check_agent import check_agent

    rep = check_agent(a.name, a.scenario, checkpoint=a.checkpoint, steps=a.steps, seed=a.seed)
    print(rep)
    return 0 if rep.ok else 1


# ------------------------------------------------------------------------------------------- list / egomap
def _list_args(p: argparse.ArgumentParser) -> None:
    from hrc_bench import plugins
    p.add_argument("--group", choices=list(plugins.GROUPS), default=None,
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


def _bench_args(p: argparse.ArgumentParser) -> None:
    from hrc_bench.bench import add_arguments
    add_arguments(p)


def _bench(a: argparse.Namespace) -> int:
    from hrc_bench.bench import run_cli
    return run_cli(a)


# ------------------------------------------------------------------------------------------------ digest
def _digest_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--no-cache", action="store_true", help="rerun the canonical rollouts even if cached")
    p.add_argument("--trace", default=None, metavar="FILE",
                   help="also write the canonical rollouts (what is hashed) as JSON, to diff two machines")
    p.add_argument("--write-reference", action="store_true",
                   help="make this machine's canonical rollouts the committed reference (after a change of "
                        "behaviour, with the re-evaluated records); keeps its list of equivalent digests")
    p.add_argument("--add-equivalent", nargs=2, metavar=("DIGEST", "EVIDENCE"), default=None,
                   help="list DIGEST (this engine's exact digest on another machine) as the reference's "
                        "equivalent, with EVIDENCE (how it was shown to behave the same)")


def _digest(a: argparse.Namespace) -> int:
    import json

    from hrc_bench.evaluation import behaviour, records
    from hrc_bench.evaluation.log import atomic_write_text

    if a.add_equivalent:
        behaviour.add_equivalent(*a.add_equivalent)
        print(f"{a.add_equivalent[0][:12]} is now listed as equivalent to the reference")
        return 0
    rollouts = behaviour.canonical_rollouts() if (a.trace or a.write_reference or a.no_cache) else None
    if a.trace:
        atomic_write_text(a.trace, json.dumps(rollouts, indent=1, sort_keys=True))
    if a.write_reference:
        old = behaviour.reference()
        keep = (old or {}).get("equivalent", {}) if old and behaviour.deviation(rollouts, old["rollouts"])[0] else {}
        digest = behaviour.write_reference(rollouts, keep)
        print(f"reference written: {behaviour.REFERENCE} (digest {digest[:12]}, {len(keep)} equivalent digest(s) kept)")
    if rollouts is not None:
        digest, how = behaviour.identify(rollouts)
    else:
        digest, how = behaviour.behaviour_digest(), "read from the cache when there (`--no-cache` also says how it matched the reference)"
    print(f"behaviour digest {digest}  (protocol {behaviour.PROTOCOL_VERSION}, "
          f"{len(behaviour.canonical_cases())} canonical rollouts × {behaviour.STEPS} steps)")
    print(f"                 {how}")
    print(f"engine files     {records.installed_engine_digest()}")
    return 0


# -------------------------------------------------------------------------------------------------- play
def _play_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", help="scenario id or short code (HRC-S33-v0, S33)")
    p.add_argument("--agent", default="robot-script", help="the G1's agent (default robot-script)")
    p.add_argument("--checkpoint", default=None, help="checkpoint passed to the agent factory")
    p.add_argument("--anchors", default="oracle", help="anchor provider (default oracle)")
    p.add_argument("--seed", type=int, default=None, help="manifest base seed (default: the protocol's)")
    p.add_argument("--input", default="keyboard",
                   help="'keyboard' (default) or a key-timeline JSON-lines file (humans/person.py)")
    p.add_argument("--no-gui", action="store_true", help="headless (with --input FILE only)")
    p.add_argument("--no-realtime", action="store_true", help="run the physics as fast as it goes")
    p.add_argument("--out", default=None, help="run folder (default runs/play/<scenario>-<agent>-<time>)")


def _play(a: argparse.Namespace) -> int:
    from hrc_bench.evaluation.play import PlayConfig, play
    from hrc_bench.evaluation.runner import summary

    if a.input == "keyboard":
        from hrc_bench.humans.person import KEYMAP
        print("keys: arrows walk/turn, a/d side-step, r/f hands up/down, c crouch, space let go, g grip "
              f"({len(KEYMAP) + 2} keys, humans/person.py); close the window or Ctrl-C to stop", file=sys.stderr)
    result = play(PlayConfig(scenario=a.scenario, agent=a.agent, checkpoint=a.checkpoint, anchors=a.anchors,
                             seed=a.seed, input=a.input, gui=not a.no_gui, realtime=not a.no_realtime, out=a.out))
    print(summary(result))
    return result.exit_code


COMMANDS: dict[str, tuple[Callable, Callable, str]] = {
    "list": (_list_args, _list_run, "list registered scenarios, partners, anchor providers and agents"),
    "egomap": (_egomap_args, _egomap_run, "write each agent's egocentric map with grid and anchors"),
    "evaluate": (_evaluate_args, _evaluate, "evaluate an agent on the fixed protocol"),
    "replay": (_replay_args, _replay, "re-simulate a replay, check it reproduces bit for bit, render it (--video)"),
    "submit": (_submit_args, _submit, "validate a run's record and place it on the board under its name"),
    "leaderboard": (_leaderboard_args, _leaderboard, "validate records and render leaderboard/README.md and index.html"),
    "compare": (_compare_args, _compare, "pair one record with others: b/c, ΔSR with its interval, McNemar, Holm"),
    "check-agent": (_check_agent_args, _check_agent, "check an agent plugin before submitting it"),
    "bench": (_bench_args, _bench, "speed benchmark: physics floor, env step, QP, evaluation, training, memory"),
    "play": (_play_args, _play, "drive the human partner from the keyboard while an agent drives the G1 (GUI)"),
    "digest": (_digest_args, _digest, "the engine's behaviour digest (what records compare) and its file digest"),
}


def _external_commands() -> dict:
    """Subcommands contributed through the ``hrc_bench.commands`` entry-point group (e.g. ``train``)."""
    import importlib.metadata as md
    out = {}
    for ep in md.entry_points(group="hrc_bench.commands"):
        out[ep.name] = ep
    return out


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="hrc-bench", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    table = dict(COMMANDS)
    for name, ep in _external_commands().items():
        if name in table:
            continue
        try:
            add, run = ep.load()
            table[name] = (add, run, f"({ep.value})")
        except Exception as exc:  # a broken command plugin is reported, the rest work
            def _broken(args, _exc=exc, _name=name):
                print(f"command {_name!r} failed to load: {_exc}", file=sys.stderr)
                return 2
            table[name] = (lambda p: None, _broken, f"unavailable: {exc}")
    for name, (add_arguments, run, help_) in table.items():
        p = sub.add_parser(name, help=help_, description=help_)
        add_arguments(p)
        p.set_defaults(_run=run)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args._run(args))
    except (HRCError, ValueError) as exc:
        print(f"hrc-bench {args.command}: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # `hrc-bench list | head`: the reader left; not an error of ours
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())   # so the interpreter's final flush does not raise again
        return 0


if __name__ == "__main__":
    sys.exit(main())
