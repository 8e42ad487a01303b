"""Transfer-function estimates between two measured channels: H1, H2 and coherence.

With ``x`` the input (reference) channel and ``y`` the output, and Welch averages of the one-sided
auto- and cross-spectra ``Gxx``, ``Gyy`` and ``Gxy = E[X* Y]`` (:func:`scipy.signal.csd`)::

    H1 = Gxy / Gxx        (unbiased by noise on the output; the usual choice)
    H2 = Gyy / Gyx        (unbiased by noise on the input; Gyx = conj(Gxy))
    γ² = |Gxy|² / (Gxx Gyy) = H1 / H2,   0 <= γ² <= 1

A coherence well below 1 means the output holds content not linearly explained by the input (noise,
other sources, non-linearity) or too coarse lines for a sharp resonance.
"""

from __future__ import annotations

import numpy as np
import scipy.signal as sig
import xarray as xr

from railvib.errors import AnalysisError
from railvib.measurement.records import Record
from railvib.measurement.spectra import Window, _overlap_samples, _segment_length, _window_name, power_unit


def transfer_function(
    record: Record,
    input: str,
    output: str,
    *,
    segment_duration: float = 4.0,
    window: Window = "hann",
    overlap: float = 0.5,
    f_max: float | None = None,
    detrend: str | None = "constant",
) -> xr.Dataset:
    """H1, H2 and coherence from channel ``input`` to channel ``output``.

    Parameters
    ----------
    record
        The record holding both channels.
    input, output
        Channel names: the reference (excitation, or the equipment's acceleration) and the response.
    segment_duration
        s; sets the line spacing ``1 / segment_duration``. Use lines several times finer than the
        half-power bandwidth of the sharpest resonance, or H1 is biased low there.
    window, overlap, detrend
        As for :func:`scipy.signal.csd`.
    f_max
        Hz; keep lines up to it (AnalysisError above the Nyquist frequency).

    Returns
    -------
    xarray.Dataset
        Over ``frequency`` (Hz): ``H1`` and ``H2`` (complex, ``output unit / input unit``),
        ``coherence`` (1), ``input_psd``, ``output_psd`` and ``cross_psd`` (Gxy).
    """
    record.require_channels([input, output])
    if input == output:
        raise AnalysisError(f"transfer_function: input=output='{input}'; expected two different channels")
    fs = record.sample_rate
    nperseg = _segment_length(record, segment_duration, "segment_duration")
    noverlap = _overlap_samples(nperseg, overlap)
    x, y = record.values(input), record.values(output)
    det = False if detrend is None else detrend
    kw = {
        "fs": fs,
        "window": window,
        "nperseg": nperseg,
        "noverlap": noverlap,
        "detrend": det,
        "scaling": "density",
    }
    f, gxx = sig.welch(x, **kw)
    _, gyy = sig.welch(y, **kw)
    _, gxy = sig.csd(x, y, **kw)
    with np.errstate(divide="ignore", invalid="ignore"):
        h1 = np.where(gxx > 0, gxy / gxx, np.nan)
        h2 = np.where(np.abs(gxy) > 0, gyy / np.conj(gxy), np.nan)
        coh = np.where((gxx > 0) & (gyy > 0), np.abs(gxy) ** 2 / (gxx * gyy), np.nan)
    keep = slice(None)
    if f_max is not None:
        record.require_band(f_max)
        keep = slice(0, int(np.searchsorted(f, f_max, side="right")))
    ux, uy = record.unit(input), record.unit(output)
    ratio = f"({uy})/({ux})" if ux != uy else "1"
    return xr.Dataset(
        {
            "H1": ("frequency", h1[keep], {"units": ratio, "long_name": f"H1 {input} -> {output}"}),
            "H2": ("frequency", h2[keep], {"units": ratio, "long_name": f"H2 {input} -> {output}"}),
            "coherence": ("frequency", np.clip(coh[keep], 0.0, 1.0), {"units": "1"}),
            "input_psd": ("frequency", gxx[keep], {"units": power_unit(ux)}),
            "output_psd": ("frequency", gyy[keep], {"units": power_unit(uy)}),
            "cross_psd": ("frequency", gxy[keep], {"units": f"({ux})({uy})/Hz"}),
        },
        coords={"frequency": ("frequency", f[keep], {"units": "Hz"})},
        attrs={
            "kind": "transfer_function",
            "input": input,
            "output": output,
            "window": _window_name(window),
            "line_spacing": fs / nperseg,
            "n_fft": nperseg,
            "sample_rate": fs,
        },
    )
