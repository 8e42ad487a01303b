"""Measured-signal analysis: records, spectra, peaks, harmonic families and transfer functions.

Typical use on a field record (accelerometers on an under-floor unit and on the carbody)::

    from railvib.measurement import read_record, amplitude_spectrum, find_peaks, find_harmonic_families

    rec = read_record("cooling_unit.csv")                 # time column, units converted to SI
    spec = amplitude_spectrum(rec, "equipment_z", f_max=100)
    fams = find_harmonic_families(find_peaks(spec))     # e.g. 10 Hz × [1, 2, 3, 4]: rotor unbalance
    tf = transfer_function(rec, "equipment_z", "carbody_z")

Model-side tools (they import the vehicle model): :mod:`railvib.measurement.generator` (the field
test's analogue, ``field_test_record``), :mod:`railvib.measurement.identification` (output-only
mode identification, ``identify_mode``), :mod:`railvib.measurement.updating`
(``update_bending_stiffness``) and :mod:`railvib.measurement.ride` (``ride_indices``).
"""

from railvib.measurement.harmonics import HarmonicAnalysis, HarmonicFamily, find_harmonic_families
from railvib.measurement.peaks import find_peaks
from railvib.measurement.records import Record, check_quality, read_netcdf, read_record, write_record_csv
from railvib.measurement.spectra import amplitude_spectrum, spectrogram, welch_psd
from railvib.measurement.synth import Tone, harmonic_tones, synthetic_record
from railvib.measurement.transfer import transfer_function

__all__ = [
    "HarmonicAnalysis",
    "HarmonicFamily",
    "Record",
    "Tone",
    "amplitude_spectrum",
    "check_quality",
    "find_harmonic_families",
    "find_peaks",
    "harmonic_tones",
    "read_netcdf",
    "read_record",
    "spectrogram",
    "synthetic_record",
    "transfer_function",
    "welch_psd",
    "write_record_csv",
]
