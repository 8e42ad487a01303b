"""The explorer's page (Panel): the vehicle and its sliders on the left, the live results on the right.

One :class:`Explorer` per browser session. A slider or a typed value changes the :class:`~railvib.app.design.
Design` on the event loop (a bad value shows the CLI's one-line message and changes nothing); the page says
"computing" at once and a :class:`~railvib.app.worker.Latest` computes the responses off the loop; a
second one computes the checks once the slider rests. Each is shown as soon as it is ready, so the page
never freezes and a drag skips to its newest position. The checks have their own thread, and a served
page computes them in a process of its own (:mod:`railvib.app.checker`), so the curves of a new position
never wait for the checks of the last one, nor for Python's lock while they run (checks of a design
already left give up between their parts and are not shown).

Each display is one batched document change (``hold``): the figures' sources get their new columns in
place and only the texts that changed are sent, so an update moves data and a few strings, and nothing
of the page is laid out again (a change of a CSS class, as a spinner's, made the browser lay out and
paint every figure: 150 ms of the 0.45-1.4 s a slider took). Slider moves reach the server's handler at
once (:class:`~railvib.app.widgets.KeyRow`).
"""

from __future__ import annotations

import html
import math
import threading
from functools import partial
from pathlib import Path

import panel as pn
from panel.io import hold
from panel.io.state import set_curdoc

from railvib.app import checker
from railvib.app.compute import FRF_FREQ, RUNNING_FREQ, Checks, Responses, checks, responses
from railvib.app.controls import unit_controls
from railvib.app.design import load_design, vehicle_choices
from railvib.app.outputs import write_design, write_report
from railvib.app.plots import AmplitudePlot, CurvePlot, MountPlot, pin_colour
from railvib.app.widgets import BUSY, KeyRow, Text, fmt, message, table
from railvib.app.worker import Latest
from railvib.errors import RailvibError
from railvib.models.build import is_3d
from railvib.track.spectra import spectrum_names

__all__ = ["Explorer"]

SIDEBAR = 420
SAY_COMPUTING_S = 0.12
"""A request not answered by then says "computing" on its own (a faster one says it with its curves)."""
CHECKS_AFTER_S = 0.15
"""The checks of a design start when no newer one came this long after its curves were sent."""


class Explorer:
    """The page of one session.

    Parameters
    ----------
    vehicle
        Preset name or vehicle file under ``root``.
    root
        The folder the explorer was started in: the only folder it reads vehicle files from and writes to.
    changes
        Key path → value applied to the vehicle first (the CLI's ``--set``).
    """

    def __init__(self, vehicle: str, root: Path, changes: dict | None = None) -> None:
        self.root = Path(root).resolve()
        self.design = load_design(vehicle, self.root)
        for path, value in (changes or {}).items():
            self.design.set(path, value)
        self.doc = None
        self._syncing = False
        self._generation = 0
        self._asked = threading.Condition()  # notified with each new request (the checks wait for rest on it)
        self._shown = 0  # the latest request whose fields and status the page shows
        self._rows: dict[str, KeyRow] = {}
        self._shown_changes: set[str] = set()
        self._pin_cache: dict[tuple[int, str | None], Responses] = {}
        self._plot_kind: tuple | None = None
        self._phases: tuple = (None, None, (), None)  # (request, responses, pins, pins key) of the phase figures
        self.worker = Latest(self._work, self._done)
        self.checker = Latest(self._check, self._checked)
        self._checks_proc: checker.CheckProcess | None = None
        self.exporter = Latest(self._export, self._exported)
        self._build_widgets()
        self._load_controls()

    # ---- widgets ----------------------------------------------------------------------------------
    def _build_widgets(self) -> None:
        choices = vehicle_choices(self.root)
        if self.design.source not in choices:
            choices.append(self.design.source)
        self.vehicle = pn.widgets.Select(label="vehicle", options=choices, value=self.design.source, width=SIDEBAR - 30,
                                         css_classes=["rv-vehicle"])
        self.vehicle.param.watch(self._on_vehicle, "value")
        self.unit = pn.widgets.Select(label="unit (its force drives the responses)", width=SIDEBAR - 30)
        self.unit.param.watch(lambda e: None if self._syncing else self.request(), "value")
        self.status = Text("rv-status", SIDEBAR - 30)
        self.error = Text("rv-error", SIDEBAR - 30, {"color": "#a40000", "font-weight": "bold"})
        self.undo = pn.widgets.Button(label="undo", width=80, css_classes=["rv-undo"])
        self.undo.on_click(self._on_undo)
        self.pin = pn.widgets.Button(label="pin design", width=100, css_classes=["rv-pin"])
        self.pin.on_click(self._on_pin)
        self.unpin = pn.widgets.Button(label="clear pins", width=100, css_classes=["rv-unpin"])
        self.unpin.on_click(self._on_unpin)
        self.save_toml = pn.widgets.Button(label="export TOML", width=120, css_classes=["rv-export-toml"])
        self.save_toml.on_click(lambda e: self.exporter.submit(("toml", self.design.spec)))
        self.save_report = pn.widgets.Button(label="export report", width=120, css_classes=["rv-export-report"])
        self.save_report.on_click(lambda e: self.exporter.submit(("report", self.design.spec)))
        self.exported = Text("rv-exported", SIDEBAR - 30)
        self.pins_view = Text("rv-pins", SIDEBAR - 30)
        self.changed_view = Text("rv-changed", SIDEBAR - 30)
        self.key_path = pn.widgets.TextInput(label="any numeric key (key path)", placeholder="carbody.bending_stiffness",
                                             width=220, css_classes=["rv-key-path"])
        self.key_value = pn.widgets.TextInput(label="value", width=110, css_classes=["rv-key-value"])
        self.key_set = pn.widgets.Button(label="set", width=50, css_classes=["rv-key-set"])
        self.key_set.on_click(self._on_key)
        self.speed = pn.widgets.FloatSlider(label="ride: speed (km/h)", start=50.0, end=450.0, step=10.0,
                                            value=float(self.design.spec.design_speed), width=SIDEBAR - 30)
        self.speed.param.watch(lambda e: self.request(), "value_throttled")
        self.track = pn.widgets.Select(label="ride: track", options=list(spectrum_names()), value="german-low",
                                       width=SIDEBAR - 30)
        self.track.param.watch(lambda e: self.request(), "value")
        self.controls = pn.Column(width=SIDEBAR)
        self.modes_view = Text("rv-modes", 560)
        self.warnings_view = Text("rv-warnings", 560)
        self.ride_view = Text("rv-ride", 560)
        self.mounts = MountPlot()
        self.plots = pn.Column()

    def _load_controls(self) -> None:
        """Sliders for the current vehicle's units; the unit menu."""
        spec = self.design.spec
        self._rows = {}
        self._shown_changes = set(self.design.changes)
        cards = []
        for eq in spec.equipment:
            rows = []
            for c in unit_controls(spec, eq):
                row = KeyRow(c, self.design.value(c.path), self._on_slide, self._on_type)
                self._rows[c.path] = row
                rows.append(row.view)
            cards.append(pn.Card(*rows, title=f"{eq.name}{' (two-stage)' if eq.frame else ''}", width=SIDEBAR - 10,
                                 collapsed=len(cards) > 0))
        if not cards:
            cards.append(pn.pane.HTML("<i>No under-floor units: the responses are the floor's to the track.</i>"))
        self.controls.objects = cards
        names = [eq.name for eq in spec.equipment]
        self._syncing = True  # the caller asks for the new results once
        try:
            self.unit.options = names
            self.unit.value = names[0] if names else None
        finally:
            self._syncing = False
        self.unit.disabled = not names

    def view(self) -> pn.viewable.Viewable:
        """The whole page."""
        self.doc = pn.state.curdoc
        side = pn.Column(
            pn.pane.HTML("<h2 style='margin:4px 0'>railvib explore</h2>"), self.vehicle, self.unit,
            self.status.view, self.error.view, pn.Row(self.undo, self.pin, self.unpin),
            pn.Row(self.save_toml, self.save_report), self.exported.view, self.pins_view.view, self.controls,
            pn.Row(self.key_path, self.key_value, self.key_set), self.speed, self.track, self.changed_view.view,
            width=SIDEBAR, styles={"overflow-y": "auto", "max-height": "100vh"})
        main = pn.Column(self.plots, pn.Row(self.modes_view.view,
                                            pn.Column(self.warnings_view.view, self.ride_view.view)))
        if self.doc is not None:  # served: compute once the browser is connected (figures made before it got lost)
            self.status.object = BUSY + "computing&hellip;"
            self._checks_proc = checker.start()
            if self._checks_proc is not None:
                pn.state.on_session_destroyed(lambda _ctx: self.close())
            pn.state.onload(self.request)
        else:
            self.request()
        return pn.Row(side, main)

    # ---- events (event loop) ------------------------------------------------------------------------
    def _show_error(self, exc: BaseException | None) -> None:
        self.error.object = "" if exc is None else html.escape(message(exc))

    def _apply(self, path: str, value) -> bool:
        with hold(self.doc):
            return self._apply_held(path, value)

    def _apply_held(self, path: str, value) -> bool:
        try:
            self.design.set(path, value)
        except RailvibError as exc:
            self._show_error(exc)
            return False
        self._show_error(None)
        self.request()
        return True

    def _on_slide(self, row: KeyRow, position: float) -> None:
        if not self._syncing:
            self._apply(row.control.path, row.value_of(position))

    def _on_type(self, row: KeyRow, text: str) -> None:
        if self._syncing:
            return
        from railvib.cli.common import parse_value

        if not self._apply(row.control.path, parse_value(text.strip())):
            row.shown = None  # the field keeps the bad text until the design changes again

    def _on_key(self, _event) -> None:
        from railvib.cli.common import parse_value

        self._apply(self.key_path.value.strip(), parse_value(self.key_value.value.strip()))

    def _on_undo(self, _event) -> None:
        if self.design.undo():
            self._show_error(None)
            self.request()

    def _on_pin(self, _event) -> None:
        self.design.pin()
        self.request()

    def _on_unpin(self, _event) -> None:
        self.design.clear_pins()
        self._pin_cache.clear()
        self.request()

    def _on_vehicle(self, event) -> None:
        if self._syncing:
            return
        try:
            design = load_design(event.new, self.root)
        except RailvibError as exc:
            self._show_error(exc)
            self._syncing = True
            self.vehicle.value = event.old
            self._syncing = False
            return
        self._show_error(None)
        self.design = design
        self._pin_cache.clear()
        self.speed.value = float(design.spec.design_speed)
        self._load_controls()
        self.request()

    def _sync(self) -> None:
        """Sliders and fields show the design's values; the undo button follows (the changed keys and the
        modes: :meth:`_show_tables`)."""
        changed = set(self.design.changes)
        stale = [p for p in self._rows if p in changed or p in self._shown_changes or self._rows[p].shown is None]
        self._shown_changes = changed  # keys at the file's value show it since they were made
        self._syncing = True
        try:
            for path in stale:
                self._rows[path].show(self.design.value(path))
        finally:
            self._syncing = False
        self.undo.disabled = not self.design.can_undo

    def _show_tables(self, resp: Responses | None) -> None:
        """The modes table of ``resp`` and the changed keys: shown with the checks, once the slider rests (a
        table put in the page makes the browser recompute the styles its figures read on each redraw)."""
        if resp is not None:
            rows = [[i + 1, lab, f, z] for i, (lab, f, z) in enumerate(resp.mode_rows())]
            self.modes_view.object = ("<b>Modes up to 100 Hz</b>" +
                                      table(["#", "mode", "frequency (Hz)", "damping ratio"], rows, "rv-modes-table"))
        rows = [[p, fmt(old), fmt(new)] for p, (old, new) in self.design.changed().items()]
        self.changed_view.object = (table(["changed key", "file", "now"], rows, "rv-changed-table") if rows
                                    else "<i>No key changed from the file.</i>")

    def request(self) -> None:
        """Ask for the results of the current design; the page says it is computing.

        The worker starts at once. What the page shows of the request itself (the fields, the changed
        keys, "computing") goes out with the new curves, in one document change, or after
        :data:`SAY_COMPUTING_S` if they are not there by then: a fast update is one message to the
        browser, and the event loop leaves the worker alone while it computes."""
        with self._asked:
            self._generation += 1
            self._asked.notify_all()
        if self._checks_proc is not None:
            self._checks_proc.newest(self._generation)
        self.worker.submit((self._generation, self.design.spec, self.unit.value, self.track.value,
                            float(self.speed.value), tuple(self.design.pins)))
        if self.doc is None:
            self._computing(self._generation)
        else:
            self.doc.add_timeout_callback(partial(self._later_computing, self._generation), SAY_COMPUTING_S * 1e3)

    def _later_computing(self, generation: int) -> None:
        with hold(self.doc):
            self._computing(generation)

    def _computing(self, generation: int) -> None:
        """The page's side of request ``generation``, unless its curves have already said it."""
        if self._shown < generation:
            self._shown = generation
            self.status.object = BUSY + "computing&hellip;"
            self._sync()

    # ---- worker thread ------------------------------------------------------------------------------
    def _later(self, fn) -> None:
        """Run ``fn`` on the event loop with the document's lock (from the worker thread)."""
        if self.doc is None:
            fn()
            return

        def run():
            with set_curdoc(self.doc), hold(self.doc):  # one message per display (no freeze: new figures)
                fn()

        self.doc.add_next_tick_callback(run)

    def wait(self, timeout: float | None = None) -> bool:
        """Block until the latest request's responses and checks have run (and been shown when served
        nowhere); False on timeout."""
        return self.worker.wait(timeout) and self.checker.wait(timeout) and self.worker.wait(timeout)

    def _rested(self, generation: int, seconds: float) -> bool:
        """From the checks' thread: True when no request newer than ``generation`` came within ``seconds``."""
        with self._asked:
            return not self._asked.wait_for(lambda: self._generation != generation, timeout=seconds)

    def _work(self, req):
        _, spec, unit, _, _, pins = req
        resp = responses(spec, unit)
        pinned = []
        for pin in pins:
            key = (id(pin), resp.source)
            if key not in self._pin_cache:
                self._pin_cache[key] = responses(pin.spec, resp.source)
            pinned.append((pin.label, self._pin_cache[key]))
        key = (resp.source, tuple(id(p) for p in pins))  # the pins' curves are sent when this changes only
        self._later(partial(self._show_responses, req[0], spec, resp, pinned, key))
        return resp

    def _done(self, req, resp: Responses | None, error: BaseException | None) -> None:
        if error is not None:
            self._later(partial(self._show_checks, req[0], None, None, error))
        else:
            self.checker.submit((req, resp))

    def _check(self, job) -> Checks | None:
        # the checks start once the slider rests (a drag goes on: those of its newest position follow), and
        # give up between their parts when a newer design was asked for
        (generation, spec, _, track, speed, _), resp = job
        if not self._rested(generation, CHECKS_AFTER_S if self.doc is not None else 0.0):
            return None
        if self._checks_proc is not None:
            try:
                return self._checks_proc.run(generation, spec, track, speed, resp.source)
            except (EOFError, OSError):  # the process has gone: this thread computes from now on
                self._checks_proc = None
        return checks(spec, resp.modes, track, speed, resp.source, stop=lambda: self._generation != generation)

    def _checked(self, job, result: Checks | None, error: BaseException | None) -> None:
        req, resp = job
        self._later(partial(self._show_checks, req[0], resp, result, error))

    # ---- display (event loop) -----------------------------------------------------------------------
    def _plots_for(self, spec, resp: Responses) -> None:
        kind = (is_3d(spec), resp.source is None, tuple(resp.frf), tuple(resp.transmissibility), tuple(resp.unbalance))
        if kind == self._plot_kind:
            return
        self._plot_kind = kind
        self.frf_plot = CurvePlot("frf", "accelerance", f"|a/F| ({resp.frf_unit})", list(resp.frf), FRF_FREQ)
        figs = [*self.frf_plot.figures]
        self.tr_plot = self.unb_plot = None
        if resp.transmissibility:
            self.tr_plot = CurvePlot("transmissibility", "transmissibility", "|T|", list(resp.transmissibility),
                                     FRF_FREQ)
            figs += self.tr_plot.figures
        if resp.unbalance:
            self.unb_plot = AmplitudePlot("unbalance", "unbalance response", "amplitude (m/s^2)", list(resp.unbalance),
                                          RUNNING_FREQ)
        panes = [pn.pane.Bokeh(f) for f in figs]
        grid = [pn.Column(*panes[:2]), pn.Column(*panes[2:])] if self.tr_plot else [pn.Column(*panes)]
        lower = [pn.pane.Bokeh(self.unb_plot.figures[0])] if self.unb_plot else []
        self.plots.objects = [pn.Row(*grid), pn.Row(*lower, pn.pane.Bokeh(self.mounts.fig))]

    def _show_responses(self, generation: int, spec, resp: Responses, pinned, pins_key) -> None:
        self._computing(generation)  # the fields and "computing" (the checks follow) with the curves
        self._plots_for(spec, resp)
        bending = [f for _, f in resp.carbody_modes]
        who = resp.source or "track input"
        self.frf_plot.magnitude.fig.title.text = (f"{spec.name}: accelerance to a force on {who}" if resp.source
                                                  else f"{spec.name}: floor response to the front wheelset")
        self.frf_plot.set(FRF_FREQ, resp.frf, bending, [(lab, r.frf) for lab, r in pinned], pins_key, phase=False)
        if self.tr_plot:
            self.tr_plot.magnitude.fig.title.text = f"{who}: transmissibility to the carbody"
            self.tr_plot.set(FRF_FREQ, resp.transmissibility, bending, [(lab, r.transmissibility) for lab, r in pinned],
                             pins_key, phase=False)
        self._phases = (generation, resp, pinned, pins_key)  # drawn with the checks, once the slider rests
        if self.unb_plot:
            u = resp.unbalance_kgm
            self.unb_plot.curves.fig.title.text = (f"{who}: steady unbalance response, U = {u:g} kg m" if math.isfinite(u) else
                                                   f"{who}: no unbalance key in the file (none is invented)")
            self.unb_plot.set(RUNNING_FREQ, resp.unbalance, list(resp.running_orders) + bending,
                              [(lab, r.unbalance) for lab, r in pinned], pins_key)
        self.pins_view.object = "".join(
            f"<div style='color:{c}'>&#9472;&#9472; {html.escape(lab)}: "
            f"{html.escape(', '.join(f'{p}={fmt(v)}' for p, v in pin.changes.items()) or 'the file')}</div>"
            for i, (lab, pin) in enumerate((p.label, p) for p in self.design.pins) for c in [pin_colour(i)])
        # the status keeps saying "computing" until the checks are shown (one text less to send per move)

    def _show_phases(self, generation: int) -> None:
        """The phase figures of request ``generation``: drawn when the slider rests, so a drag redraws two
        figures (the magnitudes) instead of four."""
        shown, resp, pinned, pins_key = self._phases
        if shown != generation:
            return
        bending = [f for _, f in resp.carbody_modes]
        self.frf_plot.set_phase(FRF_FREQ, resp.frf, bending, [(lab, r.frf) for lab, r in pinned], pins_key)
        if self.tr_plot:
            self.tr_plot.set_phase(FRF_FREQ, resp.transmissibility, bending,
                                   [(lab, r.transmissibility) for lab, r in pinned], pins_key)

    def _show_checks(self, generation: int, resp: Responses | None, result: Checks | None,
                     error: BaseException | None) -> None:
        busy = generation != self._generation  # a newer design was asked for: its results will follow
        self._computing(generation)
        if not busy:
            self._show_phases(generation)
            self._show_tables(resp)
        if error is not None:
            self._show_error(error)
            self.status.object = BUSY + "computing&hellip;" if busy else "stopped: see the message"
            return
        if result is None or busy:  # given up or overtaken: the newer design's checks follow
            return
        warn = "".join(f"<li>{html.escape(w)}</li>" for w in result.warnings)
        self.warnings_view.object = ("<b>Warnings of the report</b>" +
                                     (f"<ul style='color:#a40000;font-size:85%'>{warn}</ul>" if warn
                                      else "<p><i>None.</i></p>"))
        self.mounts.set([m.element for m in result.mounts], [m.deflection * 1e3 for m in result.mounts],
                        (result.mounts[0].limit if result.mounts else 0.01) * 1e3)
        self.ride_view.object = (f"<b>Ride</b> <span style='font-size:85%'>({html.escape(result.ride_note)})</span>" +
                                 table(["position", "index", "value", "rating"], [list(r) for r in result.ride],
                                        "rv-ride-table"))
        took = resp.seconds + result.seconds
        self.status.object = (BUSY + "computing&hellip;" if busy else
                              f"ready: {took * 1e3:.0f} ms (responses {resp.seconds * 1e3:.0f} ms)")

    def close(self) -> None:
        """End the page's checks process (its session has gone)."""
        proc, self._checks_proc = self._checks_proc, None
        if proc is not None:
            proc.close()

    # ---- exports ------------------------------------------------------------------------------------
    def _export(self, req):
        kind, spec = req
        self._later(partial(setattr, self.exported, "object", f"writing the {kind}&hellip;"))
        if kind == "toml":
            return write_design(self.design, self.root)
        return write_report(spec, self.root)

    def _exported(self, req, path: Path | None, error: BaseException | None) -> None:
        text = (html.escape(message(error)) if error is not None else
                f"wrote <code>{html.escape(str(path.relative_to(self.root)))}</code>")
        self._later(partial(setattr, self.exported, "object", text))

