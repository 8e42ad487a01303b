"""Mode identification (analytic SDOF) and model updating of the bending stiffness (generated record)."""

import numpy as np
import pytest

from railvib.errors import AnalysisError, SpecError
from railvib.measurement import Record
from railvib.measurement.generator import field_test_record
from railvib.measurement.identification import find_tones, identify_mode, remove_tones, wheelset_filter
from railvib.measurement.updating import (
    fit_damping,
    fit_parameter,
    mode_shape,
    model_mode,
    update_bending_stiffness,
)
from railvib.spec import with_value, with_values


def sdof_record(fn=8.0, zeta=0.03, duration=240.0, fs=200.0, tones=(), seed=0):
    """Acceleration of an SDOF driven by white force (circular FFT filter: exact), plus tones."""
    n = int(duration * fs)
    rng = np.random.default_rng(seed)
    f = np.fft.rfftfreq(n, 1 / fs)
    h = f**2 / (fn**2 - f**2 + 2j * zeta * fn * f)
    x = np.fft.irfft(np.fft.rfft(rng.normal(size=n)) * h, n)
    t = np.arange(n) / fs
    for ft, a in tones:
        x = x + a * x.std() * np.sin(2 * np.pi * ft * t + 0.4)
    return Record.from_arrays({"carbody_a": x, "carbody_b": 0.5 * x + 0.05 * x.std() * rng.normal(size=n)}, fs)


def test_identify_sdof_frequency_and_damping():
    rec = sdof_record()
    ident = identify_mode(rec, ["carbody_a", "carbody_b"], (6.0, 10.0), segment_duration=8.0, tones=())
    assert ident.frequency_hz == pytest.approx(8.0, rel=0.003)
    assert ident.damping_ratio == pytest.approx(0.03, rel=0.15)
    assert ident.fit_rms_db < 1.0


def test_window_kernel_removes_the_resolution_bias_of_damping():
    """0.25 Hz lines across a 0.48 Hz half-power band: the half-power width reads ζ ~35 % high, the fit
    with the Hann kernel is unbiased (mean of three records within 5 %)."""
    fits, half = [], []
    for seed in range(3):
        ident = identify_mode(sdof_record(seed=seed), ["carbody_a"], (6.0, 10.0), segment_duration=4.0, tones=())
        assert ident.frequency_hz == pytest.approx(8.0, rel=0.004)
        fits.append(ident.damping_ratio)
        half.append(ident.half_power_damping)
    assert np.mean(fits) == pytest.approx(0.03, rel=0.05)
    assert np.mean(half) > 1.2 * 0.03


def test_tones_near_the_peak_are_found_and_removed():
    rec = sdof_record(tones=((7.5, 0.5), (16.0, 0.5)))
    tones = find_tones(rec, rec.channels, (3.0, 20.0))
    assert len(tones) == 2 and tones[0] == pytest.approx(7.5, abs=1e-3) and tones[1] == pytest.approx(16.0, abs=1e-3)
    clean = remove_tones(rec, ["carbody_a"], tones)
    assert find_tones(clean, ["carbody_a"], (3.0, 20.0)) == []
    ident = identify_mode(rec, ["carbody_a", "carbody_b"], (6.0, 10.0), segment_duration=8.0)
    assert ident.tones_hz == pytest.approx(tones[:1])  # the search reaches 1.15 x 10 Hz only
    assert ident.frequency_hz == pytest.approx(8.0, rel=0.005)


def test_wheelset_filter_is_the_symmetric_delay_sum():
    f = np.linspace(0.1, 30, 50)
    got = wheelset_filter(f, [0.0, 10.0], 50.0)
    np.testing.assert_allclose(got, np.cos(np.pi * f * 10.0 / 50.0) ** 2, atol=1e-12)
    assert wheelset_filter(np.array([2.5]), [0.0, 10.0], 50.0)[0] == pytest.approx(0.0, abs=1e-20)


def test_fit_parameter_recovers_a_model_target(emu):
    target = with_value(emu, "carbody.bending_stiffness", 1.2 * emu.carbody.bending_stiffness)
    f_target = model_mode(target).frequency_hz
    updated, count = fit_parameter(emu, f_target)
    assert updated.carbody.bending_stiffness == pytest.approx(target.carbody.bending_stiffness, rel=1e-4)
    assert count < 20
    with pytest.raises(AnalysisError, match="cannot reach"):
        fit_parameter(emu, 500.0)


def test_mode_is_followed_by_its_shape_through_a_label_swap():
    """paper-4000kg: a 4 t unit tuned near bending 1. With EI x 1.1 the branch that was 'carbody bending 1'
    (8.8 Hz) is now labelled 'unit bounce' and the label moved to 12.4 Hz; the fit follows the shape."""
    from railvib.spec import load_vehicle

    base = load_vehicle("paper-4000kg")
    stiff = with_value(base, "carbody.bending_stiffness", 1.1 * base.carbody.bending_stiffness)
    tracked = model_mode(stiff, reference=mode_shape(base))
    assert tracked.label == "unit bounce" and model_mode(stiff).frequency_hz > 1.3 * tracked.frequency_hz
    updated, _ = fit_parameter(base, tracked.frequency_hz)
    assert updated.carbody.bending_stiffness == pytest.approx(stiff.carbody.bending_stiffness, rel=1e-5)


def test_update_recovers_a_known_bending_stiffness(emu):
    """A carbody 10 % softer than the file: the generated record's bending mode gives EI within 2 %.

    120 s: over seeds 0-5 the EI error is at most 0.8 % (60 s: 1.6 %, 300 s: 0.9 %), the damping
    ratio within 7 % of the model's 0.037.
    """
    true = with_value(emu, "carbody.bending_stiffness", 0.9 * emu.carbody.bending_stiffness)
    rec = field_test_record(true, duration=120.0, seed=0, carbody_x=(18.0, 12.5))
    result = update_bending_stiffness(rec, emu)
    assert result.before.value == emu.carbody.bending_stiffness
    assert result.after.value == pytest.approx(true.carbody.bending_stiffness, rel=0.02)
    truth = model_mode(true)
    assert result.identified.frequency_hz == pytest.approx(truth.frequency_hz, rel=0.01)
    assert result.identified.damping_ratio == pytest.approx(truth.damping_ratio, rel=0.15)
    assert abs(result.before.frequency_hz / result.identified.frequency_hz - 1) > 0.03
    assert result.after.frequency_hz == pytest.approx(result.identified.frequency_hz, rel=1e-3)
    assert result.identified.tones_hz and min(abs(np.array(result.identified.tones_hz) - 10.0)) < 0.01
    d = result.to_dict()
    assert d["change_percent"] == pytest.approx(100 * result.change)
    assert set(d["before"]) == {"carbody.bending_stiffness", "frequency_hz", "damping_ratio"}
    assert abs(d["frequency_error_after_percent"]) < 0.1


def test_bad_input(emu):
    rec = sdof_record(duration=20.0)
    with pytest.raises(SpecError, match="carbody_a"):
        identify_mode(rec, ["nope"], (6.0, 10.0))
    with pytest.raises(AnalysisError, match="Nyquist"):
        identify_mode(rec, ["carbody_a"], (60.0, 120.0))
    with pytest.raises(AnalysisError, match="speed_kmh and wheelset_x"):
        identify_mode(rec, ["carbody_a"], (6.0, 10.0), speed_kmh=300.0)
    other = Record.from_arrays({"unit": rec.values("carbody_a")}, rec.sample_rate)
    with pytest.raises(SpecError, match="carbody"):
        update_bending_stiffness(other, emu)


def test_mode_near_a_wheelset_filter_zero_warns(emu):
    """At 300 km/h the wheelset filter has a zero at 11.9 Hz: EI × 1.15 puts bending 1 at 11.1 Hz,
    close to it (filter < 0.1, the estimate still within 2 %); EI × 1.2 at 11.3 Hz, where it hides
    and the peak comes from a flank: the estimates with and without the filter disagree."""
    for scale, message in ((1.15, "lies near a zero"), (1.2, "disagree")):
        stiff = with_value(emu, "carbody.bending_stiffness", scale * emu.carbody.bending_stiffness)
        rec = field_test_record(stiff, duration=60.0, seed=0, carbody_x=(18.0, 12.5))
        with pytest.warns(UserWarning, match=message):
            result = update_bending_stiffness(rec, emu)
        if scale == 1.15:
            assert result.identified.filter_at_mode < 0.1
            assert result.after.value == pytest.approx(stiff.carbody.bending_stiffness, rel=0.02)


def test_update_fits_the_modal_damping_too(emu):
    """True carbody: EI × 0.9 and modal damping 0.03 (file: 0.02). Seeds 0-3 give 0.025-0.033."""
    true = with_values(emu, {"carbody.bending_stiffness": 0.9 * emu.carbody.bending_stiffness,
                             "carbody.modal_damping_ratio": 0.03})
    rec = field_test_record(true, duration=120.0, seed=0, carbody_x=(18.0, 12.5))
    result = update_bending_stiffness(rec, emu, damping=True)
    assert result.damping_before == 0.02
    assert result.damping_after == pytest.approx(0.03, rel=0.2)
    assert result.after.damping_ratio == pytest.approx(result.identified.damping_ratio, rel=1e-3)
    assert result.after.value == pytest.approx(true.carbody.bending_stiffness, rel=0.02)
    assert result.to_dict()["after"]["carbody.modal_damping_ratio"] == result.damping_after
    with pytest.raises(AnalysisError, match="outside"):
        fit_damping(emu, 0.001)
