"""Track irregularity: spectra (PSDs), unit conversions and profile synthesis.

Conventions: spatial frequency in cycles/m, one-sided PSDs in m²/(cycle/m), profiles in m along
``position`` in m. See :mod:`railvib.track.units` for conversions to rad/m and to time at a speed.
"""

from railvib.track.china import ChinaSpectrum, china_spectrum
from railvib.track.fra import FraSpectrum, fra_spectrum
from railvib.track.german import GermanSpectrum, german_spectrum
from railvib.track.spectra import (
    CHANNELS,
    SpectrumInfo,
    TabulatedSpectrum,
    TrackSpectrum,
    list_spectra,
    load_spectrum_csv,
    spectrum,
    spectrum_names,
)
from railvib.track.synthesis import TrackProfile, load_profile_csv, profile_from_samples, synthesize_profile
from railvib.track.units import (
    angular_to_cycles,
    cycles_to_angular,
    psd_angular_to_cycles,
    psd_cycles_to_angular,
    spatial_frequency,
    spatial_psd,
    temporal_frequency,
    temporal_psd,
    wavelength_to_cycles,
)

__all__ = [
    "CHANNELS",
    "ChinaSpectrum",
    "FraSpectrum",
    "GermanSpectrum",
    "SpectrumInfo",
    "TabulatedSpectrum",
    "TrackProfile",
    "TrackSpectrum",
    "angular_to_cycles",
    "china_spectrum",
    "cycles_to_angular",
    "fra_spectrum",
    "german_spectrum",
    "list_spectra",
    "load_profile_csv",
    "load_spectrum_csv",
    "profile_from_samples",
    "psd_angular_to_cycles",
    "psd_cycles_to_angular",
    "spatial_frequency",
    "spatial_psd",
    "spectrum",
    "spectrum_names",
    "synthesize_profile",
    "temporal_frequency",
    "temporal_psd",
    "wavelength_to_cycles",
]
