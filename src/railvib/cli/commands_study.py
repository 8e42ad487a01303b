"""``railvib study NAME [-o DIR]``: the seed paper's studies, each writing figures, NetCDF and findings."""

from __future__ import annotations

import importlib

from railvib.errors import ModelError, nearest


def _module_name(study: str) -> str:
    return "railvib.studies." + study.replace("-", "_")


def register(sub) -> None:
    from railvib.studies import STUDIES

    p = sub.add_parser("study", help="run one of the seed paper's studies: " + ", ".join(STUDIES))
    p.add_argument("name", metavar="NAME", help="study name: " + ", ".join(STUDIES))
    p.add_argument("-o", "--out", metavar="DIR", help="output directory (default: study-NAME)")
    p.add_argument("--no-figures", action="store_true", help="write data and findings only")
    p.set_defaults(func=cmd_study)


def run_study(name: str):
    """The :class:`~railvib.studies.common.StudyResult` of study ``name`` (as the CLI spells it)."""
    from railvib.studies import STUDIES

    if name not in STUDIES:
        raise ModelError(f"study {name!r}: unknown; {nearest(name, STUDIES)}")
    return importlib.import_module(_module_name(name)).run()


def cmd_study(args) -> int:
    result = run_study(args.name)
    out = args.out or f"study-{args.name}"
    paths = result.write(out, figures=not args.no_figures)
    print(result.findings_text(), end="")
    print(f"wrote {len(paths)} files to {out}/: " + ", ".join(p.name for p in paths))
    return 0
