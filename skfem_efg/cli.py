"""Command line: ``skfem-efg run SCENE.toml`` and ``skfem-efg scenes``.

Exit codes: 0 done; 2 bad input (scene errors, an unwritable folder, a
missing optional package, bad arguments); 1 the run failed (e.g. it blew
up); 130 interrupted. User errors print one message, no traceback
(``--traceback`` shows it).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import __version__
from .files import OutputFolderError, check_folder, write_atomically
from .model.resources import ResourceError
from .scenes import builtin, limits
from .scenes.overrides import UserError, apply_override
from .scenes.schema import SceneError, validate
from .scenes.tomlfile import load

USER_ERROR, RUN_ERROR = 2, 1


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="skfem-efg", description="Run skfem_efg scene files (TOML).",
        epilog="Start from a built-in scene: skfem-efg scenes sent -o sent.toml")
    ap.add_argument("--version", action="version", version=f"skfem_efg {__version__}")
    ap.add_argument("--traceback", action="store_true", help="show tracebacks of errors")
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND")
    run = sub.add_parser("run", help="run a scene file",
                         description="Run a scene file; outputs go to [output] folder.")
    run.add_argument("scene", help="scene file (TOML), or the name of a built-in scene")
    run.add_argument("--quick", action="store_true",
                     help="a built-in scene's quick variant (skfem-efg scenes lists them)")
    run.add_argument("-o", "--out", help="output folder (overrides output.folder)")
    run.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                     help="override a key, e.g. --set geometry.nx=40 or "
                          "--set 'loads[0].value=[0, 2e6]' (TOML values); repeatable")
    bar = run.add_mutually_exclusive_group()
    bar.add_argument("--progress", dest="progress", action="store_true", default=None,
                     help="always show the progress bar (default: on a terminal)")
    bar.add_argument("--no-progress", dest="progress", action="store_false")
    run.add_argument("-q", "--quiet", action="store_true", help="no summary")
    run.add_argument("--check", action="store_true", help="validate the scene and stop")
    sc = sub.add_parser("scenes", help="list the built-in scenes or write one as TOML",
                        description="Without NAME: list the built-in scenes. With NAME: "
                                    "print it as TOML, or write it with -o.")
    sc.add_argument("name", nargs="?", help="a built-in scene")
    sc.add_argument("-o", "--output", help="write the TOML to this file")
    sc.add_argument("--quick", action="store_true", help="the scene's quick variant")
    sc.add_argument("-f", "--force", action="store_true", help="overwrite an existing file")
    return ap


def _scene_data(args: argparse.Namespace) -> dict:
    """The scene of ``skfem-efg run``: a file, or a built-in scene by name
    when no such file exists."""
    path = Path(args.scene)
    if not path.exists() and args.scene in builtin.names():
        if args.quick and not builtin.has_quick(args.scene):
            raise UserError(f"built-in scene {args.scene!r} has no quick variant")
        return builtin.scene(args.scene, args.quick)
    if args.quick:
        raise UserError(f"--quick picks a built-in scene's quick variant; {args.scene} is a "
                        f"file (write the variant with skfem-efg scenes NAME --quick -o FILE)")
    return load(args.scene)


def _run(args: argparse.Namespace) -> int:
    # scenes.run loads the solvers and fracture code (numba): listing and --check do without
    from .scenes.run import run_scene

    data = _scene_data(args)
    for text in args.set:
        apply_override(data, text)  # UserError: reported as it is
    scene = validate(data, args.scene)
    if args.check:
        lim = limits.check(scene, args.scene)
        print(f"{args.scene}: valid scene {scene['scene']['name']!r} "
              f"({scene['solver']['type']})")
        for line in lim.lines():
            print(f"  {line}")
        return 0
    run_scene(scene, args.scene, folder=args.out, progress=args.progress,
              echo=None if args.quiet else print)
    return 0


def _scenes(args: argparse.Namespace) -> int:
    if args.name is None:
        if args.output:
            raise UserError("give a scene NAME to write (skfem-efg scenes NAME -o FILE)")
        width = max(len(n) for n in builtin.names())
        for n in builtin.names():
            print(f"{n:{width}}  {builtin.description(n)}"
                  + ("  (--quick)" if builtin.has_quick(n) else ""))
        return 0
    if args.name not in builtin.names():
        raise UserError(f"no built-in scene {args.name!r}; there are {builtin.names()}")
    if args.quick and not builtin.has_quick(args.name):
        raise UserError(f"built-in scene {args.name!r} has no quick variant")
    text = builtin.toml(args.name, args.quick)
    if not args.output:
        sys.stdout.write(text)
        return 0
    path = Path(args.output)
    if path.exists() and not args.force:
        raise UserError(f"{path} exists; pass --force to overwrite it")
    check_folder(path.parent if str(path.parent) else Path("."))
    write_atomically(path, lambda tmp: Path(tmp).write_text(text))
    print(f"wrote {path}; run it with: skfem-efg run {path}")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code."""
    ap = _parser()
    args = ap.parse_args(argv)
    try:
        return _run(args) if args.command == "run" else _scenes(args)
    except KeyboardInterrupt:
        print("skfem-efg: interrupted (files written so far are complete)", file=sys.stderr)
        return 130
    except (SceneError, OutputFolderError, UserError, ImportError, ResourceError) as err:
        if args.traceback:
            raise
        print(f"skfem-efg: error: {err}", file=sys.stderr)
        return USER_ERROR
    except ValueError as err:  # the library's bad-input errors
        if args.traceback:
            raise
        print(f"skfem-efg: error: {err}", file=sys.stderr)
        return USER_ERROR
    except (RuntimeError, OSError) as err:  # e.g. BlowUpError, a full disk
        if args.traceback:
            raise
        print(f"skfem-efg: the run failed: {err}", file=sys.stderr)
        return RUN_ERROR


def console() -> None:
    """The ``skfem-efg`` console script."""
    sys.exit(main())


if __name__ == "__main__":
    console()
