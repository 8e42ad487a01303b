"""The report's design section: the suspension advisor's recommendation for every unit."""

from __future__ import annotations

import html

from railvib.report.section import Section, html_table
from railvib.spec.vehicle import VehicleSpec

OBJECTIVE = "carbody"


def _limit(max_static_deflection: float | None) -> float:
    from railvib.design.advisor import DEFAULT_MAX_STATIC_DEFLECTION

    return DEFAULT_MAX_STATIC_DEFLECTION if max_static_deflection is None else max_static_deflection


def advice(spec: VehicleSpec, unit: str, max_static_deflection: float | None = None, plane: str | None = None):
    """The advisor's :class:`~railvib.design.recommendation.Recommendation` for ``unit`` (objective
    ``carbody``, the unit's rotor orders 1-4 avoided), or the one-line reason it cannot treat the unit."""
    from railvib.design.advisor import advise
    from railvib.errors import RailvibError

    eq = spec.unit(unit)
    # a unit's own rotor orders are excitation frequencies its suspension must stay clear of
    avoid = [n * eq.running_frequency for n in (1, 2, 3, 4)] if eq.running_frequency else []
    try:
        return advise(spec, unit, objective=OBJECTIVE, max_static_deflection=_limit(max_static_deflection),
                      avoid_hz=avoid, plane=plane)
    except RailvibError as exc:
        return exc.message


def quick_units(spec: VehicleSpec) -> tuple[str, ...]:
    """The single-stage units of a vehicle that also has a two-stage one: their search (two variables)
    takes a fraction of a two-stage unit's (four), so the report advises them beside it, in its own
    process (:func:`railvib.report.build.build_sections`)."""
    if all(eq.frame is None for eq in spec.equipment):
        return ()
    return tuple(eq.name for eq in spec.equipment if eq.frame is None)


def section(spec: VehicleSpec, max_static_deflection: float | None = None, plane: str | None = None,
            advised: dict | None = None) -> Section:
    """Recommended mount stiffness and damping per unit and stage (objective ``carbody``), with the charts.

    A unit the advisor cannot treat (no bending modes, no feasible design) is listed with the reason
    in the section's warnings; the others are still given. ``advised``: unit name → what :func:`advice`
    returned for it, for units advised elsewhere (the others are advised here).
    """
    limit = _limit(max_static_deflection)
    rows, figures, warnings, notes, datasets, captions = [], {}, [], [], {}, {}
    for eq in spec.equipment:
        got = advised[eq.name] if advised and eq.name in advised else advice(spec, eq.name, limit, plane)
        if isinstance(got, str):
            warnings.append(f"design advisor, unit {eq.name}: {got}")
            continue
        rec = got
        for s, c in zip(rec.stages, rec.current):
            rows.append([eq.name, s.stage, c.stiffness, s.stiffness, c.damping, s.damping, s.damping_ratio,
                         c.frequency_hz, s.frequency_hz, rec.static_deflection * 1e3, rec.objective_value])
        figures[f"design-{eq.name}"] = rec.plot
        captions[f"design-{eq.name}"] = (f"{eq.name}: the advisor's objective against each stage's static stiffness "
                                         "per mount, the other variables at the recommendation; grey: a constraint "
                                         "fails; dotted: the stage frequency meets a carbody bending mode.")
        notes.append(f"<p><b>{html.escape(eq.name)}</b>: " + "; ".join(html.escape(r) for r in rec.reasons) + ".</p>")
        for st, ds in rec.chart.items():
            datasets[f"design-{eq.name}-stage{st}"] = ds
    intro = (f"<p>Mount stiffness (static, per mount) and damping recommended by the advisor: start from "
             f"Den Hartog's tuning with the effective mass of the first bending mode at the mounts and from the "
             f"paper's rule (suspension frequency a little above the first bending frequency), then a numerical "
             f"search with the unit's static deflection at most {limit * 1e3:.3g} mm and its suspension frequencies clear "
             f"of the unit's rotor orders 1-4 (where its running_frequency is given) by the advisor's margin, a "
             f"two-stage unit's upper suspension mode clear of the bending modes, and damping no more than the "
             f"rubber gives (zeta <= loss_factor/2, or 0.15 without one). A line names every result on a bound "
             f"or a limit. Objective "
             f"{OBJECTIVE!r}: the carbody acceleration at the unit under the unit's own force and under the "
             f"track, relative to the vehicle as given (1 = no change; below 1 is better).</p>")
    header = ["unit", "stage", "k now (N/m)", "k recommended (N/m)", "c now (N s/m)", "c recommended (N s/m)",
              "zeta", "f now (Hz)", "f recommended (Hz)", "static deflection (mm)", "objective"]
    paragraphs = (intro, html_table(header, rows), *notes) if rows else (intro, "<p>No unit could be treated.</p>")
    return Section("design", "Suspension design advisor", tuple(paragraphs), figures, datasets, tuple(warnings),
                   captions)
