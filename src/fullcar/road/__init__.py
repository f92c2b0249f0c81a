"""Road inputs: ISO 8608 spectra, coherent multi-track profiles, cross-spectral
matrices, the road as a state-space model (and its named python-control
blocks) and deterministic events.

SI units: elevations in m, distances in m, spatial frequency n in cycles/m,
time frequency f in Hz (ω in rad/s where a name says ``rad``), speed in m/s.
PSDs are one-sided.
"""

from .coherence import COHERENCE, FRONT_REAR, isotropic_coherence
from .events import SIDES, RoadEvent, bump, pothole, ramp, speed_hump, step
from .measured import MeasuredProfile, read_profile
from .filters import (
    integrated_white_noise,
    pade_delay,
    shaping_filter,
    shaping_filter_psd_hz,
    shaping_filter_variance,
)
from .iso8608 import DEFAULT_BAND, N0, ROAD_CLASSES, RoadSpectrum, check_spectrum, class_gd0, class_letter
from .spectra import cross_spectral_matrix
from .statespace import (
    COHERENCE_FORMS,
    NOISE_INTENSITY,
    PADE_ORDER_RANGE,
    VARIANTS,
    RoadModel,
    RoadRateModel,
    pade_bandwidth,
    pade_phase_error,
    road_model,
    road_rate_model,
    tracks,
    white_noise_intensity,
)
from .synthesis import HarmonicTracks, RoadProfile, synthesize_tracks, wheel_inputs, wheel_realisations

__all__ = [
    "ROAD_CLASSES", "N0", "DEFAULT_BAND", "class_gd0", "class_letter", "RoadSpectrum", "check_spectrum",
    "COHERENCE", "FRONT_REAR", "isotropic_coherence",
    "HarmonicTracks", "RoadProfile", "synthesize_tracks", "wheel_realisations", "wheel_inputs",
    "shaping_filter", "shaping_filter_psd_hz", "shaping_filter_variance", "integrated_white_noise", "pade_delay",
    "cross_spectral_matrix",
    "RoadRateModel", "road_rate_model", "RoadModel", "road_model", "VARIANTS", "COHERENCE_FORMS", "tracks",
    "white_noise_intensity", "NOISE_INTENSITY", "PADE_ORDER_RANGE", "pade_phase_error", "pade_bandwidth",
    "SIDES", "RoadEvent", "step", "ramp", "bump", "speed_hump", "pothole", "MeasuredProfile", "read_profile",
]
