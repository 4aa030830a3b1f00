"""What a campaign cost, from its Snakemake benchmark files (``results/<campaign>/
benchmarks/<rule>/...tsv``, one a job: its wall seconds ``s`` and ``cpu_time``).

Core-seconds by stage (the rule) and, for the runs, by kind (the run at dt or the repeat
at a smaller dt, per Mach number); the wall time spanned by the jobs (from the first
start, a file's time less its seconds, to the last end) and the cores that kept busy
over it; and the CPU that ran them.

Where the runs' series lie beside the benchmarks (``results/<campaign>/shear/``, as the
workflow writes them), also the steps of each kind and what a step cost, everything of
its job included, and the median cost of a step of the runs at dt in each regime (calm:
a Verlet list that lasts; kinetic: the pairs built at every step). The code of a kinetic
step seldom changes, so its cost tells a busy host from a slower campaign.
"""

import csv
import io
import platform
import statistics
from pathlib import Path

import netCDF4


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


def _run_steps(series: Path) -> tuple[int, bool] | None:
    """(steps, kinetic) of the complete run whose series is ``series``, or None (absent,
    unreadable or failed): kinetic if it built its pairs at more than half of its steps."""
    try:
        with netCDF4.Dataset(series) as nc:
            attrs = {name: nc.getncattr(name) for name in ("steps_run", "neighbour_rebuilds")
                     if name in nc.ncattrs()}
    except OSError:  # no such file, or not netCDF
        return None
    if len(attrs) < 2 or int(attrs["steps_run"]) <= 0:
        return None
    return int(attrs["steps_run"]), 2 * int(attrs["neighbour_rebuilds"]) > int(attrs["steps_run"])


def campaign_cost(benchmarks: Path) -> dict:
    """The cost of the jobs whose benchmark files lie under ``benchmarks``: {"kinds":
    {kind: (jobs, core-seconds)}, "steps": {kind of run: (steps, their core-seconds)},
    "step_us": {regime: median µs a step of the runs at dt}, "jobs", "core_seconds",
    "wall_seconds", "cores_busy", "cpu"}; "steps" and "step_us" hold only the runs whose
    complete series were found."""
    benchmarks = Path(benchmarks)
    kinds, steps, step_us, starts, ends = {}, {}, {}, [], []
    for path in sorted(benchmarks.rglob("*.tsv")):
        rows = list(csv.DictReader(io.StringIO(path.read_text()), delimiter="\t"))
        if not rows:
            continue
        seconds = float(rows[-1]["s"])
        relative = path.relative_to(benchmarks)
        rule = relative.parts[0] if len(relative.parts) > 1 else relative.stem
        kind = _kind(rule, relative)
        jobs, total = kinds.get(kind, (0, 0.0))
        kinds[kind] = (jobs + 1, total + seconds)
        ends.append(path.stat().st_mtime)
        starts.append(ends[-1] - seconds)
        run = _run_steps(benchmarks.parent / relative.with_suffix(".nc")) if rule == "shear" \
            else None
        if run is not None:
            counted, counted_seconds = steps.get(kind, (0, 0.0))
            steps[kind] = (counted + run[0], counted_seconds + seconds)
            if relative.name.startswith("dt1_"):
                regime = "kinetic" if run[1] else "calm"
                step_us.setdefault(regime, []).append(1e6 * seconds / run[0])
    core_seconds = sum(total for _, total in kinds.values())
    wall = max(ends) - min(starts) if ends else 0.0
    return {"kinds": dict(sorted(kinds.items(), key=lambda kv: -kv[1][1])), "steps": steps,
            "step_us": {regime: statistics.median(us) for regime, us in sorted(step_us.items())},
            "jobs": sum(jobs for jobs, _ in kinds.values()), "core_seconds": core_seconds,
            "wall_seconds": wall, "cores_busy": core_seconds / wall if wall > 0 else 0.0,
            "cpu": cpu_name()}


def cost_csv(cost: dict) -> str:
    """The cost as CSV: one row a kind of job (for the runs, also the steps of those whose
    series were found and their µs a step), then the totals."""
    lines = ["kind,jobs,core_seconds,steps,us_per_step"]
    for kind, (jobs, seconds) in cost["kinds"].items():
        steps, counted_seconds = cost["steps"].get(kind, (0, 0.0))
        tail = f"{steps},{1e6 * counted_seconds / steps:.0f}" if steps else ","
        lines.append(f'"{kind}",{jobs},{seconds:.0f},{tail}')
    lines.append(f'"all",{cost["jobs"]},{cost["core_seconds"]:.0f},,')
    return "\n".join(lines) + "\n"


def cost_summary(cost: dict) -> str:
    """One sentence: the campaign's cost, for a page's footer."""
    steps = " and ".join(f"{us:.0f} µs a {regime} step" for regime, us in cost["step_us"].items())
    steps = (f"; its runs at dt took {steps} (medians, all of a job's costs included)"
             if steps else "")
    return (f"Cost: {cost['jobs']} jobs, {cost['core_seconds'] / 3600:.2f} core-hours over "
            f"{cost['wall_seconds'] / 60:.1f} minutes of wall time ({cost['cores_busy']:.2f} "
            f"cores busy), on {cost['cpu']}{steps}.")
