"""``sph info``: the parameters and provenance of any file the package writes."""

import json

from ..data.netcdf import read_dataset
from . import write_stdout


def register(sub) -> None:
    """Add the info command to the subparsers ``sub``."""
    i = sub.add_parser("info", help="print the parameters and provenance of a file")
    i.add_argument("file", help="state, series or summary file")
    i.add_argument("--json", action="store_true", help="attributes as JSON")
    i.set_defaults(handler=_info)


def _info(args) -> None:
    ds = read_dataset(args.file)
    attrs = {k: (v.item() if hasattr(v, "item") else v) for k, v in ds.attrs.items()}
    if args.json:
        write_stdout(json.dumps(attrs, indent=1, sort_keys=True, default=str) + "\n")
        return
    lines = [f"{args.file}: {attrs.get('sph_kind', 'unknown kind')}",
             *(f"  {key} = {value}" for key, value in attrs.items() if key != "config_json"),
             "variables:",
             *(f"  {name}{tuple(var.dims)} [{var.attrs.get('units', '')}]"
               for name, var in ds.data_vars.items())]
    write_stdout("\n".join(lines) + "\n")
