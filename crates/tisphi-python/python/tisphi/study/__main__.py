"""python -m tisphi.study STUDY.toml [--out DIR] [--jobs N] [--ray auto|HOST:PORT]
[--retry-failed] [--restart] [--quiet]

Runs a study file's cases that have no row yet in its folder; exit status 0 when every case
succeeded, 1 when some failed, 2 for a bad study (nothing run), 130 when stopped by Ctrl-C or
SIGTERM (a batch system's time limit; what finished is kept: run the same command again to go
on)."""

import argparse
import signal
import sys

from . import StudyError, load, run_checked


def main(argv=None) -> int:
    cli = argparse.ArgumentParser(prog="python -m tisphi.study", description=__doc__.split("\n\n")[1])
    cli.add_argument("study", help="the study file (TOML)")
    cli.add_argument("--out", help="the study's folder (default out/<study name>)")
    cli.add_argument("--jobs", type=int, help="cases at a time on this machine (default: one per core)")
    cli.add_argument("--ray", metavar="auto|HOST:PORT", help="run the cases on this Ray cluster")
    cli.add_argument("--retry-failed", action="store_true", help="run the failed cases again")
    cli.add_argument("--restart", action="store_true", help="clear a folder that holds another study")
    cli.add_argument("--quiet", action="store_true", help="no progress bar")
    args = cli.parse_args(argv)
    # Ctrl-C and SIGTERM stop the study cleanly, also where the shell that started it ignores
    # SIGINT (a command started with & in a script).
    for stop in (signal.SIGINT, signal.SIGTERM):
        signal.signal(stop, signal.default_int_handler)
    try:
        study = load(args.study)
        rows = run_checked(study, args.out, jobs=args.jobs, ray=args.ray, retry_failed=args.retry_failed,
                           restart=args.restart, quiet=args.quiet, runtime_env=None, in_process=False)
    except StudyError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        # A second signal while the interpreter shuts down would otherwise end it by SIGINT
        # instead of with the status below.
        for stop in (signal.SIGINT, signal.SIGTERM):
            signal.signal(stop, signal.SIG_IGN)
        print("study stopped: the finished cases are kept; run the same command to go on", file=sys.stderr)
        return 130
    failed = [r for r in rows if r["status"] != "ok"]
    folder = args.out or f"out/{study.name}"
    print(f"{len(rows)} cases finished, {len(failed)} failed: {folder}/results.csv")
    for r in failed:
        print(f"  {r['case']}: {r.get('error')}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
