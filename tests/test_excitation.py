"""Excitation signals."""

import numpy as np
import pytest

from railvib.errors import ModelError, SpecError
from railvib.excitation import (
    HalfSinePulses,
    RunUpUnbalance,
    Unbalance,
    input_matrix,
    parse_excitation,
    read_series_csv,
)


def test_unbalance_force_grows_with_square_of_speed():
    a = Unbalance("force:u", 0.02, 10.0)
    b = Unbalance("force:u", 0.02, 20.0)
    assert b.amplitude() / a.amplitude() == pytest.approx(4.0)
    assert a.amplitude() == pytest.approx(0.02 * (2 * np.pi * 10) ** 2)


@pytest.mark.parametrize("law", ["linear", "log"])
def test_run_up_force_is_minus_U_times_second_derivative_of_sin_angle(law):
    # vertical force of the unbalance mass = −U d²/dt² sin φ(t)
    ex = RunUpUnbalance("force:u", 0.02, 1.0, 40.0, 10.0, law)
    t = np.linspace(0.5, 9.5, 2001)
    h = 1e-4
    y = lambda s: np.sin(ex._angle(s)[0])
    expected = -0.02 * (y(t + h) - 2 * y(t) + y(t - h)) / h**2
    np.testing.assert_allclose(ex.values(t), expected, atol=1e-4 * 0.02 * (2 * np.pi * 40) ** 2)
    np.testing.assert_allclose(ex.frequency(np.array([0.0, 10.0, 20.0])), [1.0, 40.0, 40.0])


def test_half_sine_train_matches_paper_pulses():
    ex = HalfSinePulses("force:u", 10e3, 0.1, 1.5)
    t = np.array([0.0, 0.05, 0.1, 0.5, 1.5, 1.55, 3.05])
    np.testing.assert_allclose(ex.values(t), [0, 10e3, 0, 0, 0, 10e3, 10e3], atol=1e-9)
    tt = np.linspace(0, 1.5, 150001)
    impulse = np.trapezoid(ex.values(tt), tt)
    assert impulse == pytest.approx(2 * 10e3 * 0.1 / np.pi, rel=1e-6)


def test_input_matrix_superposes():
    t = np.linspace(0, 1, 11)
    exs = [Unbalance("force:a", 0.01, 5.0), Unbalance("force:a", 0.01, 5.0), parse_excitation("sine:airspring:amplitude=1e-3,f=2")]
    w, wd = input_matrix(exs, ["force:a", "airspring"], t)
    np.testing.assert_allclose(w[:, 0], 2 * exs[0].values(t))
    np.testing.assert_allclose(wd[:, 1], 1e-3 * 2 * np.pi * 2 * np.cos(2 * np.pi * 2 * t))
    with pytest.raises(ModelError, match="no such input"):
        input_matrix([Unbalance("force:b", 0.01, 5.0)], ["force:a"], t)


def test_csv_series(tmp_path):
    p = tmp_path / "f.csv"
    t = np.arange(0, 1, 0.01)
    np.savetxt(p, np.c_[t, np.sin(t)], delimiter=",", header="time,value", comments="")
    s = read_series_csv(p, "force:u")
    assert s.sample_rate == pytest.approx(100.0)
    np.testing.assert_allclose(s.values(np.array([0.005])), np.sin(0.0) / 2 + np.sin(0.01) / 2, rtol=1e-9)
    uneven = tmp_path / "u.csv"
    tu = t.copy()
    tu[50:] += 0.004
    np.savetxt(uneven, np.c_[tu, t], delimiter=",")
    with pytest.raises(SpecError, match="uneven sample rate, step 0.014 s at t=0.49 s"):
        read_series_csv(uneven, "force:u")
    back = tmp_path / "b.csv"
    np.savetxt(back, np.c_[t[::-1], t], delimiter=",")
    with pytest.raises(SpecError, match="not increasing"):
        read_series_csv(back, "force:u")
    empty = tmp_path / "e.csv"
    empty.write_text("time,value\n")
    with pytest.raises(SpecError, match="at least two rows"):
        read_series_csv(empty, "force:u")


@pytest.mark.parametrize("text, message", [
    ("shake:u:f=1", "kind 'shake' unknown"),
    ("unbalance:u:U=0.02", "parameter 'f0' is required"),
    ("unbalance:u:U=-1,f=2", "U=-1.0 kg m: must be a finite number > 0"),
    ("impact:u:amplitude=1,duration=2,period=1", "must not exceed period"),
    ("sine:airspring:amplitude=1,g=2", "parameter 'g' unknown"),
])
def test_parse_errors(text, message):
    with pytest.raises(SpecError, match=message):
        parse_excitation(text)
