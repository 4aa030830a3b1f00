"""How busy the cores were during a Snakemake run: ``python workflow/scripts/core_use.py LOG [--cores 2]``.

Reads the jobs' start and finish times from a Snakemake log (the console output, or
``.snakemake/log/*.snakemake.log``) and prints the wall time, the mean number of jobs
running over it against the cores, and the time spent with fewer jobs running than
cores (idle cores: a warm-up that runs alone, a serial tail). Times have the log's
one-second resolution; each job is taken to use one core.
"""

import argparse
import re
import sys
from datetime import datetime

STAMP = re.compile(r"^\[(\w{3} \w{3} +\d+ \d\d:\d\d:\d\d \d{4})\]$")
START = re.compile(r"^(?:local)?rule (\w+):$")
JOBID = re.compile(r"^\s+jobid: (\d+)$")
FINISH = re.compile(r"^Finished jobid: (\d+)")


def job_intervals(lines):
    """{jobid: (rule, start, finish)} from the lines of a Snakemake log (datetimes)."""
    jobs, started, stamp, rule = {}, {}, None, None
    for line in lines:
        line = line.rstrip("\n")
        if match := STAMP.match(line):
            stamp = datetime.strptime(match.group(1), "%a %b %d %H:%M:%S %Y")
        elif match := START.match(line):
            rule = match.group(1)
        elif (match := JOBID.match(line)) and rule is not None:
            started[match.group(1)] = (rule, stamp)
            rule = None
        elif (match := FINISH.match(line)) and match.group(1) in started:
            name, begin = started.pop(match.group(1))
            jobs[match.group(1)] = (name, begin, stamp)
    return jobs


def core_use(jobs, cores):
    """(wall [s], mean jobs running, seconds with fewer than ``cores`` running)."""
    events = sorted([(b, 1) for _, b, _ in jobs.values()] + [(e, -1) for _, _, e in jobs.values()])
    begin, end = events[0][0], events[-1][0]
    running, busy, short, last = 0, 0.0, 0.0, begin
    for when, change in events:
        span = (when - last).total_seconds()
        busy += min(running, cores) * span
        short += span if running < cores else 0.0
        running, last = running + change, when
    wall = (end - begin).total_seconds()
    return wall, busy / wall if wall else 0.0, short


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("log", help="a Snakemake log")
    parser.add_argument("--cores", type=int, default=2, help="cores the run had (default 2)")
    args = parser.parse_args(argv)
    try:
        with open(args.log) as f:
            jobs = job_intervals(f)
    except OSError as err:
        print(f"core_use: error: {args.log}: {err.strerror}", file=sys.stderr)
        return 2
    if not jobs:
        print(f"core_use: error: {args.log}: no finished jobs in it", file=sys.stderr)
        return 2
    wall, mean, short = core_use(jobs, args.cores)
    print(f"{len(jobs)} jobs in {wall / 60:.1f} min; on average {mean:.2f} of {args.cores} "
          f"cores busy ({100 * mean / args.cores:.0f}%); {short / 60:.1f} min with an idle core")
    return 0


if __name__ == "__main__":
    sys.exit(main())
