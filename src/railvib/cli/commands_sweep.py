"""``railvib sweep STUDY.toml -o OUT [--workers N | --scheduler tcp://HOST:PORT] [--resume]``."""

from __future__ import annotations


def register(sub) -> None:
    p = sub.add_parser("sweep", help="run a parameter sweep study (TOML) and save the result",
                       description="Evaluate the metrics of a sweep study at every design point; the result "
                       "(one dimension per varied key, one variable per metric) goes to NetCDF (.nc) or Zarr (.zarr).")
    p.add_argument("study", metavar="STUDY", help="study TOML file")
    p.add_argument("-o", "--out", metavar="OUT", help="result file: .nc (NetCDF) or .zarr (required)")
    p.add_argument("--output", dest="deprecated_output", metavar="OUT",
                   help="deprecated alias of -o/--out, kept for one release")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, metavar="N", help="start a local Dask cluster of N worker processes")
    where.add_argument("--scheduler", metavar="ADDRESS", help="connect to a Dask scheduler, e.g. tcp://HOST:8786")
    p.add_argument("--resume", action="store_true", help="finish an interrupted sweep (computes only missing chunks)")
    p.add_argument("--chunk-size", type=int, metavar="POINTS", help="design points per chunk (and per Dask task)")
    p.add_argument("--threads", type=int, metavar="N",
                   help="in this process: chunks evaluated at once (default: one per core; 1: one after the other)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar (it is shown only on a terminal)")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.set_defaults(func=_run)


def _run(args) -> int:
    from pathlib import Path

    from railvib.cli.outputs import out_path
    from railvib.errors import SpecError
    from railvib.sweep import load_study, run_sweep

    out = Path(out_path(args, required=True))
    if out.suffix not in (".nc", ".zarr"):
        raise SpecError(f"-o {str(out)!r}: expected a .nc (NetCDF) or .zarr file name")
    if args.workers is not None and args.workers < 1:
        raise SpecError(f"--workers {args.workers}: expected an integer >= 1")
    if out.suffix == ".zarr":
        import zarr  # noqa: F401  (railvib[dask]; missing, it is said before the run, not after)
    if args.chunk_size is not None and args.chunk_size < 1:
        raise SpecError(f"--chunk-size {args.chunk_size}: expected an integer >= 1")
    if args.threads is not None and args.threads < 1:
        raise SpecError(f"--threads {args.threads}: expected an integer >= 1")
    if args.threads is not None and (args.workers is not None or args.scheduler is not None):
        raise SpecError("--threads: only for a sweep in this process (Dask workers run one thread each)")
    study = load_study(args.study)
    try:
        ds = run_sweep(study, out, workers=args.workers, scheduler=args.scheduler, resume=args.resume,
                       chunk_size=args.chunk_size, threads=args.threads,
                       progress=False if args.no_progress else None)
    except KeyboardInterrupt:
        from railvib.errors import Interrupted

        raise Interrupted(_kept(out, study, args.chunk_size)) from None
    summary = {"output": str(out), "points": int(study.size), "invalid_points": int(ds.attrs["invalid_points"]),
               "dims": {d: int(n) for d, n in ds.sizes.items()}, "metrics": [m.name for m in study.metrics]}
    if args.json:
        from railvib.cli.common import print_json

        print_json(summary)
    else:
        print(f"{summary['points']} design points ({summary['invalid_points']} invalid) -> {out}")
    return 0


def _kept(out, study, chunk_size) -> str:
    """The one line of an interrupted sweep: chunks kept and how to go on."""
    from railvib.sweep.runner import default_chunk_size
    from railvib.sweep.store import _CHUNK, chunk_ranges

    partial = out.with_name(out.name + ".partial")
    total = len(chunk_ranges(study.size, int(chunk_size or default_chunk_size(study))))
    kept = sum(1 for p in partial.iterdir() if _CHUNK.match(p.name)) if partial.is_dir() else 0
    return (f"interrupted: {kept} of {total} chunks kept in {partial}; run the same command with --resume "
            "to go on")
