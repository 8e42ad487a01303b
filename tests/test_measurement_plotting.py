"""Measurement figures build on Agg and return a Figure."""

from __future__ import annotations

import pytest

pytest.importorskip("matplotlib")

from railvib.measurement import (
    Record,
    Tone,
    amplitude_spectrum,
    find_harmonic_families,
    find_peaks,
    harmonic_tones,
    synthetic_record,
    transfer_function,
    welch_psd,
)
from railvib.plotting.measurement import plot_spectrum, plot_transfer


def test_spectrum_figure_marks_families(tmp_path):
    rec = synthetic_record(
        {"eq": harmonic_tones(10.0, [1.0, 0.5, 0.3]) + [Tone(23.7, 0.4)]},
        duration=10.0,
        sample_rate=500.0,
        noise=0.01,
    )
    spec = amplitude_spectrum(rec, "eq", f_max=60.0)
    result = find_harmonic_families(find_peaks(spec))
    fig = result.plot(spec, db=True)
    ax = fig.axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("10 Hz × [1, 2, 3]" in lab for lab in labels) and "peak" in labels
    assert [t.get_text() for t in ax.texts] == ["1×", "2×", "3×"]
    fig.savefig(tmp_path / "spectrum.png")
    assert (tmp_path / "spectrum.png").stat().st_size > 0
    fig2 = plot_spectrum(welch_psd(rec, "eq", segment_duration=2.0), peaks=find_peaks(spec))
    assert fig2.axes[0].get_yscale() == "log"


def test_transfer_figure_has_magnitude_and_coherence(tmp_path):
    import numpy as np

    rng = np.random.default_rng(0)
    x = rng.normal(size=4000)
    y = np.convolve(x, [0.5, 0.3, 0.2], mode="same")
    tf = transfer_function(Record.from_arrays({"x": x, "y": y}, 200.0), "x", "y", segment_duration=2.0)
    fig = plot_transfer(tf, estimator="both")
    assert len(fig.axes) == 2 and fig.axes[1].get_ylabel() == "coherence"
    fig.savefig(tmp_path / "tf.png")
