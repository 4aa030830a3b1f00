"""What a campaign cost, from its Snakemake benchmark files (``results/<campaign>/
benchmarks/<rule>/...tsv``, one a job: its wall seconds ``s`` and ``cpu_time``).

Core-seconds by stage (the rule) and, for the runs, by kind (the run at dt or the repeat
at a smaller dt, per Mach number); the wall time spanned by the jobs (from the first
start, a file's time less its seconds, to the last end) and the cores that kept busy
over it; and the CPU that ran them.
"""

import csv
import io
import platform
from pathlib import Path


def cpu_name() -> str:
    """The CPU's model name (from /proc/cpuinfo where there is one)."""
    info = Path("/proc/cpuinfo")
    if info.is_file():
        for line in info.read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    return platform.processor() or platform.machine()


def _kind(rule: str, relative: Path) -> str:
    """A job's kind: its rule, and for a run its Mach number and dt factor."""
    if rule != "shear":  # the runs at dt and the repeats share their benchmark folder
        return rule
    mach = next((p[2:] for p in relative.parts if p.startswith("ma")), "?")
    repeat = not relative.name.startswith("dt1_")
    return f"shear, Ma {mach}, " + ("repeat at a smaller dt" if repeat else "at dt")


def campaign_cost(benchmarks: Path) -> dict:
    """The cost of the jobs whose benchmark files lie under ``benchmarks``: {"kinds":
    {kind: (jobs, core-seconds)}, "jobs", "core_seconds", "wall_seconds", "cores_busy",
    "cpu"}."""
    kinds, starts, ends = {}, [], []
    for path in sorted(Path(benchmarks).rglob("*.tsv")):
        rows = list(csv.DictReader(io.StringIO(path.read_text()), delimiter="\t"))
        if not rows:
            continue
        seconds = float(rows[-1]["s"])
        relative = path.relative_to(benchmarks)
        rule = relative.parts[0] if len(relative.parts) > 1 else relative.stem
        jobs, total = kinds.get(_kind(rule, relative), (0, 0.0))
        kinds[_kind(rule, relative)] = (jobs + 1, total + seconds)
        ends.append(path.stat().st_mtime)
        starts.append(ends[-1] - seconds)
    core_seconds = sum(total for _, total in kinds.values())
    wall = max(ends) - min(starts) if ends else 0.0
    return {"kinds": dict(sorted(kinds.items(), key=lambda kv: -kv[1][1])),
            "jobs": sum(jobs for jobs, _ in kinds.values()), "core_seconds": core_seconds,
            "wall_seconds": wall, "cores_busy": core_seconds / wall if wall > 0 else 0.0,
            "cpu": cpu_name()}


def cost_csv(cost: dict) -> str:
    """The cost as CSV: one row a kind of job, then the totals."""
    lines = ["kind,jobs,core_seconds"]
    lines += [f'"{kind}",{jobs},{seconds:.0f}' for kind, (jobs, seconds) in cost["kinds"].items()]
    lines.append(f'"all",{cost["jobs"]},{cost["core_seconds"]:.0f}')
    return "\n".join(lines) + "\n"


def cost_summary(cost: dict) -> str:
    """One sentence: the campaign's cost, for a page's footer."""
    return (f"Cost: {cost['jobs']} jobs, {cost['core_seconds'] / 3600:.2f} core-hours over "
            f"{cost['wall_seconds'] / 60:.1f} minutes of wall time ({cost['cores_busy']:.2f} "
            f"cores busy), on {cost['cpu']}.")
