"""Benchmark: MIMO frequency response against python-control (with and without slycot) and scipy.

Run by hand: ``python benchmarks/bench_frf.py [--vehicle emu-trailer] [--nf 2000] [--rounds 20]
[--before SRC]`` (default: the built-in vehicle emu-trailer, all its inputs, six outputs). The script asks
for one BLAS thread (``OPENBLAS_NUM_THREADS=OMP_NUM_THREADS=1`` unless set) before numpy loads, and
prints the back-ends it found. ``--before SRC`` (a ``src`` folder, e.g. ``git archive COMMIT src | tar
-x -C /tmp/old``) adds that railvib's FRF modules (``analysis.eigen_memo``, ``real_eigen``, ``first_order``, ``modal_sum``,
``modal_check``, those it has, and ``frequency_response``) to the same rounds, on the same system.

Peers, all on the same state-space model (``railvib.analysis.first_order.state_space``), in one
process, timed in alternating rounds (the best wall and CPU time of ``--rounds``, so a busy machine
slows each alike; the ratios are of CPU times):

- python-control ``frequency_response`` with slycot: SLICOT TB05AD (Hessenberg form once, one solve per
  frequency) -- what a user who installs ``control[slycot]`` gets;
- python-control without slycot (its fall-back: one dense solve per frequency), in the same process
  by switching off ``StateSpace.slycot_laub``;
- scipy, two ways: ``scipy.signal.freqresp`` (SISO only, so one call per (output, input) pair; it
  converts to a transfer function inside, which loses digits), and the direct solve a scipy user
  writes, ``C (iωI − A)⁻¹ B + D`` by ``scipy.linalg.solve`` per frequency;
- railvib: :func:`~railvib.analysis.frequency_response.frf_array` (the array fast path) on its first
  call on the system (remembered eigensolutions cleared before each call, outside its timing) and again with them
  remembered, :func:`~railvib.analysis.frequency_response.frequency_response` (the labelled Dataset),
  and the direct solves (the reference of the deviations).

Neither peer has the ``E w'`` feedthrough, so ``iω E`` is added to theirs. Deviations are the largest
``|H - H_direct|`` relative to each (output, input) pair's peak.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import platform
import sys
import time
import warnings
from pathlib import Path

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS"):  # before numpy loads its BLAS
    os.environ.setdefault(_var, "1")

import numpy as np
import scipy.linalg
import scipy.signal

sys.path.insert(0, str(Path(__file__).parent))
from _models import model_from_args

from railvib.analysis import eigen_memo
from railvib.analysis.first_order import state_space
from railvib.analysis.frequency_response import frequency_response, frf_array


def peak_rel(h: np.ndarray, ref: np.ndarray) -> float:
    """Largest |h - ref| relative to each (output, input) pair's peak |ref| (arrays (p, m, nf))."""
    return float(np.max(np.abs(h - ref) / np.abs(ref).max(axis=-1, keepdims=True)))


@contextlib.contextmanager
def without_slycot(control):
    """python-control's own fall-back path: ``slycot_laub`` raises, as where slycot is not installed."""
    cls = control.statesp.StateSpace
    original = cls.slycot_laub

    def unavailable(self, x):
        raise ImportError("slycot switched off for the benchmark")

    cls.slycot_laub = unavailable
    try:
        yield
    finally:
        cls.slycot_laub = original


def peers(ss, omega):
    """name -> zero-argument callable giving H (p, m, nf); and the back-end notes."""
    p, m = ss.d.shape
    out, notes = {}, []

    def scipy_freqresp() -> np.ndarray:
        h = np.empty((p, m, omega.size), complex)
        for i in range(p):
            for j in range(m):
                siso = scipy.signal.StateSpace(ss.a, ss.b[:, j:j + 1], ss.c[i:i + 1], ss.d[i:i + 1, j:j + 1])
                with warnings.catch_warnings():  # its badly conditioned numerators show in the deviation
                    warnings.simplefilter("ignore", scipy.signal.BadCoefficients)
                    h[i, j] = scipy.signal.freqresp(siso, omega)[1] + 1j * omega * ss.e[i, j]
        return h

    def scipy_solve() -> np.ndarray:
        h = np.empty((p, m, omega.size), complex)
        eye = np.eye(ss.a.shape[0])
        for k, w in enumerate(omega):
            x = scipy.linalg.solve(1j * w * eye - ss.a, ss.b, check_finite=False)
            h[:, :, k] = ss.c @ x + ss.d + 1j * w * ss.e
        return h

    out[f"scipy {scipy.__version__} linalg.solve per frequency"] = scipy_solve
    out[f"scipy {scipy.__version__} signal.freqresp (SISO x {p * m})"] = scipy_freqresp
    try:
        import control
    except ImportError:
        notes.append("python-control is not installed: skipped")
        return out, notes

    def control_fr() -> np.ndarray:
        resp = control.frequency_response(control.ss(ss.a, ss.b, ss.c, ss.d), omega)
        return np.asarray(resp.complex).reshape(p, m, -1) + 1j * omega * ss.e[:, :, None]

    def control_plain() -> np.ndarray:
        with without_slycot(control):
            return control_fr()

    try:
        import slycot

        control.ss(ss.a, ss.b, ss.c, ss.d).slycot_laub(1j * omega[:2])  # TB05AD really runs
        out[f"python-control {control.__version__} + slycot {slycot.__version__} (TB05AD)"] = control_fr
    except Exception as exc:  # noqa: BLE001 - any failure means the slycot path is not what runs
        notes.append(f"python-control with slycot: not available ({type(exc).__name__}: {exc})")
    out[f"python-control {control.__version__}, no slycot"] = control_plain
    return out, notes


def backends() -> str:
    """numpy's BLAS, scipy, python-control and slycot as found (versions), and whether railvib's C extension is."""
    try:
        blas = np.show_config(mode="dicts")["Build Dependencies"]["blas"]
        blas = f"{blas.get('name', '?')} {blas.get('version', '')}".strip()
    except Exception:  # noqa: BLE001 - the build information is optional
        blas = "BLAS unknown"
    found = [f"numpy {np.__version__} ({blas})", f"scipy {scipy.__version__}"]
    for mod in ("control", "slycot"):
        try:
            found.append(f"{mod} {__import__(mod).__version__}")
        except ImportError:
            found.append(f"{mod} not installed")
    from railvib.analysis import compiled_operands

    found.append("railvib's compiled operand stage " + ("built" if compiled_operands.kernel else "NOT built (numpy path)"))
    return ", ".join(found)


def before_modules(src: str):
    """``(eigen_memo, frequency_response)`` of the railvib in the folder ``src``, loaded beside this one:
    its FRF modules import each other, everything else is this railvib's (the systems are shared)."""
    import importlib.util

    import railvib.analysis as package

    folder = Path(src) / "railvib" / "analysis"
    names = [n for n in ("eigen_memo", "real_eigen", "first_order", "modal_sum", "modal_check", "compiled_operands",
                         "frequency_response")
             if (folder / f"{n}.py").exists()]  # each after those it imports (the C extension is this install's)
    loaded = {}
    saved = {name: getattr(package, name) for name in names[:-1] if hasattr(package, name)}
    try:
        for name in names:
            spec = importlib.util.spec_from_file_location(f"before_{name}", folder / f"{name}.py")
            module = importlib.util.module_from_spec(spec)
            sys.modules[spec.name] = module  # dataclasses look their module up
            spec.loader.exec_module(module)  # its ``from railvib.analysis import ...`` finds the ones above
            loaded[name] = module
            setattr(package, name, module)
    finally:
        for name, module in saved.items():
            setattr(package, name, module)
    return loaded["eigen_memo"], loaded["frequency_response"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vehicle", default="emu-trailer", help="built-in vehicle ('' for the random chain)")
    ap.add_argument("--dofs", type=int, default=24, help="random chain: DOFs")
    ap.add_argument("--inputs", type=int, default=2, help="random chain: inputs")
    ap.add_argument("--nf", type=int, default=2000)
    ap.add_argument("--rounds", type=int, default=20)
    ap.add_argument("--before", metavar="SRC", help="also time the FRF of the railvib in SRC (a src folder)")
    args = ap.parse_args()

    system, outputs, label, cols = model_from_args(args)
    freq = np.linspace(0.1, 100.0, args.nf)
    omega = 2 * np.pi * freq
    ss = state_space(system, outputs, cols)
    p, m = ss.d.shape
    ins = [system.inputs[j].name for j in cols]
    print(f"model: {label} ({ss.a.shape[0]} states), {m} inputs x {p} outputs x {args.nf} frequencies; "
          f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}, "
          f"OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS')}")
    print(f"back-ends: {backends()}")
    load0 = os.getloadavg()[0]
    ds = frequency_response(system, ins, outputs, freq, "modal")
    assert ds.attrs["method"] == "modal", ds.attrs
    ref = frequency_response(system, ins, outputs, freq, "direct").H.values

    others, notes = peers(ss, omega)
    first = "railvib frf_array (modal), first call on the system"
    again = "railvib frf_array (modal), eigensolution remembered"
    runs = {first: lambda: frf_array(system, ins, outputs, freq),
            again: lambda: frf_array(system, ins, outputs, freq)}
    setups = {first: eigen_memo.clear}  # run before each timed call, outside the timing: a system it has not seen
    if args.before:
        old_memo, old_fr = before_modules(args.before)
        runs[f"{first} [before]"] = lambda: old_fr.frf_array(system, ins, outputs, freq)
        setups[f"{first} [before]"] = old_memo.clear
        runs[f"{again} [before]"] = lambda: old_fr.frf_array(system, ins, outputs, freq)
        print(f"[before]: the FRF modules of {args.before}")
    runs |= {"railvib frequency_response (Dataset)": lambda: frequency_response(system, ins, outputs, freq).H.values,
             "railvib direct solves": lambda: frf_array(system, ins, outputs, freq, "direct"), **others}
    best = {name: np.inf for name in runs}
    cpu = {name: np.inf for name in runs}
    result = {}
    for _ in range(args.rounds):
        for name, fn in runs.items():
            repeat = 10 if name.startswith("railvib frf_array") else 1 if "no slycot" in name or "scipy" in name else 3
            setup = setups.get(name)
            for _ in range(repeat):
                if setup is not None:
                    setup()
                c0, t0 = time.process_time(), time.perf_counter()
                result[name] = fn()
                best[name] = min(best[name], time.perf_counter() - t0)
                cpu[name] = min(cpu[name], time.process_time() - c0)
    print(f"ran: {', '.join(runs)}")
    print(f"{'method':67s} {'wall [ms]':>10s} {'CPU [ms]':>9s} {'x first call':>13s} {'max dev. / peak':>16s}")
    for name in runs:
        print(f"{name:67s} {1e3 * best[name]:10.2f} {1e3 * cpu[name]:9.2f} {cpu[name] / cpu[first]:13.1f} "
              f"{peak_rel(result[name], ref):16.2e}")
    for note in notes:
        print(note)
    print(f"load (1-minute average) {load0:.2f} at the start, {os.getloadavg()[0]:.2f} at the end; best of "
          f"{args.rounds} rounds; 'x first call' is a ratio of CPU times, which a busy machine's waiting "
          "does not enter (short calls find quiet moments for their best wall time more often than long ones)")
    peer = next((n for n in runs if "slycot" in n and "no slycot" not in n), None)
    if peer is not None:
        for what, t in (("wall", best), ("CPU", cpu)):
            print(f"{what} time: railvib frf_array is {t[peer] / t[first]:.1f} x faster than {peer} on its first "
                  f"call on the system, {t[peer] / t[again]:.1f} x with the eigensolution remembered, in this run")
            if args.before:
                print(f"{what} time, [before]: {t[peer] / t[first + ' [before]']:.1f} x on a first call, "
                      f"{t[peer] / t[again + ' [before]']:.1f} x remembered")


if __name__ == "__main__":
    main()
