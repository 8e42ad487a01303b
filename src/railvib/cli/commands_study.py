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
    p.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                   help="a keyword of the study's run(), e.g. method='craig-bampton' or element_size=0.5 for section4 "
                        "(repeatable; values as in TOML)")
    p.set_defaults(func=cmd_study)


def run_study(name: str, params: dict | None = None):
    """The :class:`~railvib.studies.common.StudyResult` of study ``name`` (as the CLI spells it).

    ``params`` are keywords of the study's ``run()``; an unknown one is an error naming those accepted.
    """
    import inspect

    from railvib.studies import STUDIES

    if name not in STUDIES:
        raise ModelError(f"study {name!r}: unknown; {nearest(name, STUDIES)}")
    run = importlib.import_module(_module_name(name)).run
    params = dict(params or {})
    accepted = [k for k, v in inspect.signature(run).parameters.items()
                if v.kind in (v.KEYWORD_ONLY, v.POSITIONAL_OR_KEYWORD)]
    for key in params:
        if key not in accepted:
            raise ModelError(f"--param {key}: not a parameter of study {name!r}; "
                             f"{nearest(key, accepted) if accepted else 'it takes none'}")
    return run(**params)


def _params(items) -> dict:
    from railvib.cli.common import parse_value

    out = {}
    for item in items:
        if "=" not in item:
            raise ModelError(f"--param {item!r}: expected KEY=VALUE, e.g. method='craig-bampton'")
        key, value = item.split("=", 1)
        value = parse_value(value.strip())
        out[key.strip()] = tuple(value) if isinstance(value, list) else value
    return out


def cmd_study(args) -> int:
    result = run_study(args.name, _params(args.param))
    out = args.out or f"study-{args.name}"
    paths = result.write(out, figures=not args.no_figures)
    print(result.findings_text(), end="")
    print(f"wrote {len(paths)} files to {out}/: " + ", ".join(p.name for p in paths))
    return 0
