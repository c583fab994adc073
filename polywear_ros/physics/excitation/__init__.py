"""Track excitation: irregularity spectra and samples, harmonic, sleeper passing, white noise.

Pure numpy/scipy (no ROS). Spectra (reference/track_spectra.md) are in
:mod:`~polywear_ros.physics.excitation.spectra` (native units: :func:`psd`; SI one-sided
m^2/(cycle/m):
:func:`psd_si`), one-channel samples in :mod:`~polywear_ros.physics.excitation.samples`, the
four-rail
track in :mod:`~polywear_ros.physics.excitation.track`, measured CSV in
:mod:`~polywear_ros.physics.excitation.measured`, short-wave rail roughness (ISO 3095 limit +
offset or measured, 0.4 m down to 0.01 m, contact filter) in
:mod:`~polywear_ros.physics.excitation.roughness`.
"""

from polywear_ros.physics.excitation.measured import MeasuredIrregularity, load_irregularity_csv
from polywear_ros.physics.excitation.roughness import (
    RailRoughness,
    RoughnessSpectrum,
    add_rail_roughness,
    contact_filter_transfer,
    iso3095_spectrum,
    rail_roughness,
    roughness_spectrum,
)
from polywear_ros.physics.excitation.samples import (
    DEFAULT_SLEEPER_SPACING_M,
    DEFAULT_WAVELENGTH_BAND_M,
    DEFAULT_WHITE_NOISE_BAND_M,
    HarmonicProfile,
    IrregularitySample,
    Profile,
    SleeperPassing,
    WhiteNoiseSample,
    derive_seed,
    equal_energy_white_noise,
    harmonic,
    irregularity,
    iteration_seed,
    sample_psd,
    sleeper_passing,
    sleeper_passing_frequency_hz,
    sleeper_stiffness_factor,
)
from polywear_ros.physics.excitation.spectra import (
    CHANNELS,
    EQUAL_ENERGY_LEVEL_SEED,
    GERMAN_HALF_CONTACT_DISTANCE_M,
    SPECTRA,
    SpectrumUnits,
    channels_of,
    equal_energy_psd_si,
    native_units,
    psd,
    psd_si,
    psd_si_radpm,
)
from polywear_ros.physics.excitation.track import (
    TRACK_CHANNELS,
    TrackIrregularity,
    track_from_profiles,
    track_irregularity,
)

__all__ = [
    "CHANNELS",
    "DEFAULT_SLEEPER_SPACING_M",
    "DEFAULT_WAVELENGTH_BAND_M",
    "DEFAULT_WHITE_NOISE_BAND_M",
    "EQUAL_ENERGY_LEVEL_SEED",
    "GERMAN_HALF_CONTACT_DISTANCE_M",
    "SPECTRA",
    "TRACK_CHANNELS",
    "HarmonicProfile",
    "IrregularitySample",
    "MeasuredIrregularity",
    "Profile",
    "RailRoughness",
    "RoughnessSpectrum",
    "SleeperPassing",
    "SpectrumUnits",
    "TrackIrregularity",
    "WhiteNoiseSample",
    "add_rail_roughness",
    "channels_of",
    "contact_filter_transfer",
    "derive_seed",
    "equal_energy_psd_si",
    "equal_energy_white_noise",
    "harmonic",
    "irregularity",
    "iso3095_spectrum",
    "iteration_seed",
    "load_irregularity_csv",
    "native_units",
    "psd",
    "psd_si",
    "psd_si_radpm",
    "rail_roughness",
    "roughness_spectrum",
    "sample_psd",
    "sleeper_passing",
    "sleeper_passing_frequency_hz",
    "sleeper_stiffness_factor",
    "track_from_profiles",
    "track_irregularity",
]
