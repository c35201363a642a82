"""Signal analysis: time-synchronous averaging, spectra, sidebands and gear condition indicators.

Speed (:mod:`gearvib.signal.speed`)
    estimate_shaft_speed, SpeedEstimate, detect_pulses, estimate_mesh_frequency,
    mesh_candidates, estimate_mesh_order, track_shaft_angle, AMBIGUITY_SCORE
Time-synchronous averaging (:mod:`gearvib.signal.tsa`)
    time_synchronous_average, TSAResult, angular_resample, regular_signal, residual_signal,
    difference_signal, order_amplitudes
Spectra (:mod:`gearvib.signal.spectrum`)
    amplitude_spectrum, welch_psd, order_spectrum, band_envelope, envelope_spectrum,
    sideband_table, tsa_sideband_table
Indicators (:mod:`gearvib.signal.indicators`)
    indicators, indicators_from_tsa, INDICATOR_NAMES, rms, peak, peak_to_peak, crest_factor,
    skewness, kurtosis, fm0, fm4, m6a, m8a, na4, na4_star, na4_series, nb4, nb4_envelope,
    energy_ratio, sideband_level_factor, sideband_index, energy_operator
Whole chain (:mod:`gearvib.signal.analysis`, :mod:`gearvib.signal.record`)
    analyze_signal, GearAnalysis, SpeedWarning, speed_check, mesh_coherence,
    RETENTION_WARNING; analyze_channels (a multichannel record, one speed), RecordAnalysis,
    choose_channels, REFERENCE_SAMPLES
"""

from .analysis import *  # noqa: F403
from .analysis import __all__ as _analysis_all
from .indicators import *  # noqa: F403
from .indicators import __all__ as _indicators_all
from .record import *  # noqa: F403
from .record import __all__ as _record_all
from .spectrum import *  # noqa: F403
from .spectrum import __all__ as _spectrum_all
from .speed import *  # noqa: F403
from .speed import __all__ as _speed_all
from .tsa import *  # noqa: F403
from .tsa import __all__ as _tsa_all

__all__: list[str] = [
    *_speed_all,
    *_tsa_all,
    *_spectrum_all,
    *_indicators_all,
    *_analysis_all,
    *_record_all,
]
