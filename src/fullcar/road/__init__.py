"""Road inputs: ISO 8608 spectra, coherent multi-track profiles, road filters,
cross-spectral matrices, the road as a state-space model and deterministic events.

SI units: elevations in m, distances in m, spatial frequency n in cycles/m,
time frequency f in Hz (ω in rad/s where a name says ``rad``), speed in m/s.
PSDs are one-sided.
"""

from .coherence import COHERENCE, FRONT_REAR, isotropic_coherence
from .events import SIDES, RoadEvent, bump, ramp, step
from .filters import (
    NOISE_INTENSITY,
    integrated_white_noise,
    pade_bandwidth,
    pade_delay,
    pade_phase_error,
    shaping_filter,
    shaping_filter_psd_hz,
    shaping_filter_variance,
)
from .iso8608 import DEFAULT_BAND, N0, ROAD_CLASSES, RoadSpectrum, class_gd0
from .spectra import cross_spectral_matrix
from .statespace import (
    COHERENCE_FORMS,
    VARIANTS,
    RoadModel,
    RoadRateModel,
    road_model,
    road_rate_model,
    tracks,
    white_noise_intensity,
)
from .synthesis import HarmonicTracks, RoadProfile, synthesize_tracks, wheel_inputs

__all__ = [
    "ROAD_CLASSES", "N0", "DEFAULT_BAND", "class_gd0", "RoadSpectrum",
    "COHERENCE", "FRONT_REAR", "isotropic_coherence",
    "HarmonicTracks", "RoadProfile", "synthesize_tracks", "wheel_inputs",
    "NOISE_INTENSITY", "shaping_filter", "shaping_filter_psd_hz", "shaping_filter_variance",
    "integrated_white_noise", "pade_delay", "pade_phase_error", "pade_bandwidth",
    "cross_spectral_matrix",
    "RoadRateModel", "road_rate_model", "RoadModel", "road_model", "VARIANTS", "COHERENCE_FORMS", "tracks",
    "white_noise_intensity",
    "SIDES", "RoadEvent", "step", "ramp", "bump",
]
