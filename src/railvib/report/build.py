"""Build and write the report: sections from every feature, one ``index.html``, PNG figures, NetCDF data.

Sections come from :mod:`railvib.report.vehicle` (vehicle, modes, every unit, static deflections) and,
where those modules exist, from ``railvib.report.ride``, ``railvib.report.design`` (vertical vehicles) and
``railvib.report.vehicle3d`` (3D vehicles), each a ``section(spec) -> Section`` function. The directory
is written whole or not at all (:func:`railvib.io.outdir.staged_directory`).
"""

from __future__ import annotations

import datetime as _dt
import html
import importlib
import shutil
from collections.abc import Sequence
from pathlib import Path

from railvib.errors import AnalysisError
from railvib.io.netcdf import save_dataset
from railvib.io.outdir import inside, staged_directory
from railvib.io.results import save_result, split_tables
from railvib.report.section import Section
from railvib.studies import _lazy_dask

_lazy_dask.install()  # the report's Datasets hold numpy arrays: xarray need not import dask to see it

OPTIONAL_VERTICAL = ("ride", "design")
"""Optional section modules for vertical vehicles, in report order."""
OPTIONAL_3D = ("design", "vehicle3d")
"""Those of 3D vehicles (the 3D section has the 3D ride)."""

_STYLE = """body{font-family:sans-serif;max-width:1100px;margin:2em auto;line-height:1.4;color:#222}
table{border-collapse:collapse;margin:0.6em 0;font-size:90%}td,th{border:1px solid #bbb;padding:2px 8px;text-align:left}
th{background:#eee}img{max-width:100%;border:1px solid #ddd;margin:0.4em 0}.warn{color:#a40000}
figure{margin:1em 0}figcaption{font-size:90%;color:#333;max-width:800px}
nav li{display:inline;margin-right:1em}code{background:#f4f4f4;padding:0 3px}"""


def _optional(name: str):
    try:
        return importlib.import_module(f"railvib.report.{name}")
    except ModuleNotFoundError as exc:
        if exc.name != f"railvib.report.{name}":
            raise
        return None


def is_vertical(spec) -> bool:
    from railvib.spec.vehicle import VehicleSpec

    return type(spec) is VehicleSpec


def available_sections(spec, plane: str | None = None) -> tuple[str, ...]:
    """Keys of the optional sections this vehicle can have (those whose module exists) in ``plane``."""
    if is_vertical(spec):
        names = OPTIONAL_VERTICAL
    else:  # the ride section is a vertical file's (its beam variants); a 3D file's ride is in the 3D section
        names = ("design",) if plane == "vertical" else OPTIONAL_3D
    return tuple(n for n in names if _optional(n) is not None)


def build_sections(spec, skip: Sequence[str] = (), plane: str | None = None, settings=None,
                   drawer=None) -> list[Section]:
    """Every section of the report on ``spec`` (optional ones named in ``skip`` left out), on the model the
    file describes or its ``plane``, with ``settings`` (:class:`railvib.report.settings.ReportSettings`;
    railvib's defaults and the file's ``[report]`` when not given): the vehicle runs at ``settings.speed``
    (its ``design_speed`` replaced), the ride on ``settings.track`` against ``settings.speeds``.

    ``drawer`` (:class:`railvib.report.figures.FigureDrawer`): gets every section's figures as the section
    is built, and starts drawing them in a worker beside the numerics; with a drawer the design advisor's
    section is computed in a process of its own from the start (:meth:`~railvib.report.figures.FigureDrawer.compute`),
    beside the other sections. Pass the same drawer to :func:`write_report`."""
    known = tuple(dict.fromkeys(OPTIONAL_VERTICAL + OPTIONAL_3D))
    unknown = [s for s in skip if s not in known]
    if unknown:
        raise AnalysisError(f"--skip {','.join(unknown)}: unknown section; expected any of {', '.join(known)}")
    from railvib.report.settings import resolve
    from railvib.report.vehicle import settings_section, vertical_sections

    if settings is None:
        settings = resolve(spec)
    if settings.speed != spec.design_speed:
        spec = spec.replace(design_speed=settings.speed)
    # every vehicle: its data, modes, every unit, base excitation, statics on the model the file describes;
    # a 3D vehicle adds the 3D section (stability, four-channel ride, units' lateral responses)
    from railvib.progress import Progress

    optional = [name for name in available_sections(spec, plane) if name not in skip]
    bar = Progress(1 + len(optional), "report", "parts")
    extras = {"design": {"plane": plane, "max_static_deflection": settings.max_static_deflection},
              "ride": {"track": settings.track, "speeds": settings.speeds},
              "vehicle3d": {"track": settings.track, "settings": settings}}
    # the advisor (the longest part, and independent of the others) runs in a process of its own from
    # the start, where one can be forked; the figures are then drawn in a worker beside it, and the
    # single-stage units beside a two-stage one are advised here meanwhile
    pending, quick = {}, ()
    if drawer is not None and "design" in optional:
        design = _optional("design")
        quick = design.quick_units(spec)  # advised here, once the figures are handed to a worker
        aside = [eq.name for eq in spec.equipment if eq.name not in quick]
        pending["design"] = drawer.compute(lambda: {n: design.advice(spec, n, **extras["design"]) for n in aside},
                                           "the design advisor")
    # the model's system and modes, computed once: the vehicle's sections and the 3D section share them
    from railvib.analysis.modes import modal_analysis
    from railvib.models.build import system as build_system

    system = build_system(spec, plane=plane)
    modes = modal_analysis(system)
    # the 3D section checks every unit in every direction: the unit sections then leave their warnings to it
    sections: list[Section] = list(vertical_sections(spec, plane, settings, unit_warnings="vehicle3d" not in optional,
                                                     system=system, modes=modes))
    sections.insert(1, settings_section(spec, settings))
    bar.update()
    if drawer is not None:
        for s in sections:
            drawer.add(s.figures)
        if not pending:
            drawer.start()  # these figures are drawn beside the optional sections' numerics
    extras["vehicle3d"]["modes"] = modes
    done: dict[str, Section] = {}

    def queue() -> None:  # figures go to the drawer in report order, as their sections are done
        for name in optional[len(sections) - first:]:
            if name not in done:
                return
            sections.append(done[name])
            if drawer is not None:
                drawer.add(done[name].figures)

    first = len(sections)
    for name in optional:
        if name not in pending:
            done[name] = _optional(name).section(spec, **extras.get(name, {}))
            queue()
            bar.update()
    if pending:
        drawer.preload()  # matplotlib once, for the worker and for the advisor's figures drawn here
        drawer.start()  # the figures so far, drawn while the advisor's process ends
        design = _optional("design")
        advised = {n: design.advice(spec, n, **extras["design"]) for n in quick}
        advised.update(pending.pop("design")())
        done["design"] = design.section(spec, **extras["design"], advised=advised)
        queue()
        bar.update()
    bar.close()
    if not sections:
        raise AnalysisError(f"vehicle {spec.name!r}: no report sections apply to a {type(spec).__name__}")
    return sections


def render_html(title: str, sections: Sequence[Section], figure_files: dict[str, list[str]],
                data_files: dict[str, list[str]]) -> str:
    """The ``index.html`` text: warnings first, then each section with its figures and data files; every
    figure with its caption beneath it, "Figure N. ...", N counted through the whole report (the caption is
    also the image's alt text)."""
    warnings = [w for s in sections for w in s.warnings]
    stamp = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    from railvib import __version__

    head = (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
            f"<style>{_STYLE}</style></head><body><h1>{html.escape(title)}</h1>")
    intro = (f"<p>railvib {html.escape(__version__)}, {stamp}. Every number below is computed by railvib from the "
             "vehicle file; data files are NetCDF (complex values as <code>__real</code>/<code>__imag</code>).</p>")
    parts = [head, intro,
             "<nav><ul>" + "".join(f"<li><a href='#{s.key}'>{html.escape(s.title)}</a></li>" for s in sections)
             + "</ul></nav>"]
    if warnings:
        parts.append("<h2>Warnings</h2><ul>" + "".join(f"<li class='warn'>{html.escape(w)}</li>" for w in warnings)
                     + "</ul>")
    else:
        parts.append("<h2>Warnings</h2><p>None: no unit's rigid-base mode meets a carbody flexible mode, no rotor "
                     "order meets a mode of the vehicle, and no mount exceeds its static deflection limit (the "
                     "thresholds are in the report's settings).</p>")
    number = 0
    for s in sections:
        parts.append(f"<h2 id='{s.key}'>{html.escape(s.title)}</h2>")
        parts.extend(s.paragraphs)
        for f in figure_files.get(s.key, []):
            number += 1
            text = f"Figure {number}. {s.caption(f.removesuffix('.png'))}"
            parts.append(f"<figure><img src='{html.escape(f)}' alt='{html.escape(text, quote=True)}'>"
                         f"<figcaption>{html.escape(text)}</figcaption></figure>")
        if data_files.get(s.key):
            links = ", ".join(f"<a href='{html.escape(f)}'>{html.escape(f)}</a>" for f in data_files[s.key])
            parts.append(f"<p>Data: {links}</p>")
    parts.append("</body></html>")
    return "\n".join(parts)


def write_report(sections: Sequence[Section], directory: str | Path, title: str, figures: bool = True,
                 drawer=None) -> list[Path]:
    """Write ``index.html``, figures (PNG) and datasets (NetCDF, and CSV: one file per table) into ``directory``.

    Whole or not at all. A dataset whose variables form one table is ``NAME.csv``; one of several tables
    (mode frequencies beside mode shapes) is ``NAME.DIMS.csv`` per table
    (:func:`railvib.io.results.split_tables`). Figures are drawn by ``drawer``
    (:class:`railvib.report.figures.FigureDrawer`, the one :func:`build_sections` filled; a new one when
    not given), in worker processes where that pays; a figure that fails is an error and nothing is written.
    """
    from railvib.report.figures import FigureDrawer

    if drawer is None:
        drawer = FigureDrawer(enabled=figures)
        for s in sections:
            drawer.add(s.figures)
    with drawer:
        return _write(sections, Path(directory), title, figures, drawer)


def _write_data(sections: Sequence[Section], folder: Path) -> dict[str, list[str]]:
    """Every section's datasets as NetCDF and CSV into ``folder``; section key → file names."""
    data_files: dict[str, list[str]] = {}
    seen: set[str] = set()
    for s in sections:
        for name, ds in s.datasets.items():
            fname = f"{name}.nc"
            if fname in seen:
                raise AnalysisError(f"report: two sections write {fname!r}")
            seen.add(fname)
            save_dataset(ds, inside(folder, fname))
            data_files.setdefault(s.key, []).append(fname)
            for part, table in split_tables(ds).items():  # every table and curve also as CSV
                cname = f"{name}.{part}.csv" if part else f"{name}.csv"
                save_result(table, inside(folder, cname))
                data_files[s.key].append(cname)
    return data_files


def _write(sections: Sequence[Section], directory: Path, title: str, figures: bool, drawer) -> list[Path]:
    import json

    from railvib.progress import Progress

    fig_files: dict[str, list[str]] = {}
    names = [(s.key, name) for s in sections for name in s.figures] if figures else []
    if [n for _, n in names] != [n for n, _ in drawer.jobs]:
        raise AnalysisError("report: the figure drawer holds other figures than the sections")
    pngs = {f"{name}.png" for _, name in names}
    if len(pngs) < len(names):
        raise AnalysisError("report: two sections draw a figure of the same name")
    bar = Progress(len(names), "figures", "figures")
    with staged_directory(directory) as tmp:
        # the data files are written aside (NetCDF and CSV take as long as several figures) while this
        # process draws the figures left; the manifest says which files each section wrote
        manifest = drawer.scratch("data.json")
        wait = drawer.aside(lambda: manifest.write_text(json.dumps(_write_data(sections, tmp))), "report data files") \
            if names else None
        data_files = None if wait else _write_data(sections, tmp)
        try:
            for (key, name), png in zip(names, drawer.finish(bar)):
                shutil.move(png, inside(tmp, f"{name}.png"))
                fig_files.setdefault(key, []).append(f"{name}.png")
            bar.close()
            if wait:
                wait()
                data_files = json.loads(manifest.read_text())
        except BaseException:
            drawer.close()  # no process may still write into the stage when it is removed
            raise
        (tmp / "index.html").write_text(render_html(title, sections, fig_files, data_files), encoding="utf-8")
        names = sorted(p.name for p in tmp.iterdir())
    return [directory / n for n in names]


def report(spec, directory: str | Path, figures: bool = True, skip: Sequence[str] = (), **settings) -> list[Path]:
    """Build every section for ``spec`` and write the report into ``directory``; ``settings``: the keys of
    :func:`railvib.report.settings.resolve` (``track``, ``speed``, ``speeds=(start, stop, step)``,
    ``near_suspension``, ``near_unbalance``, ``max_static_deflection``), over the file's ``[report]``."""
    from railvib.report.figures import FigureDrawer
    from railvib.report.settings import resolve

    with FigureDrawer(enabled=figures) as drawer:
        sections = build_sections(spec, skip, settings=resolve(spec, **settings), drawer=drawer)
        return write_report(sections, directory, f"railvib report: {spec.name}", figures=figures, drawer=drawer)
