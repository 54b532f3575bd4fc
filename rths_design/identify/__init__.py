"""Identification from measured records (seed Secs. 4.2, 6.3, 8.1, 8.2, 9.1).

FRF estimation (``rths_design.identify.frf``)
---------------------------------------------
estimate_frf, Frf                    H1/H2/Hv, coherence, standard error; MIMO
frf_from_experiments                 MIMO FRF from one experiment per excited input
frf_from_records                     SISO or MIMO, chosen by the records
default_segment                      the Welch segment length for a record

Rational fitting (``rths_design.identify.fit``)
-----------------------------------------------
fit_frf, fit_rational, FitResult     SK start, stable NLS, delay grid, MIMO

Modal identification (``rths_design.identify.era``, ``.updating``)
------------------------------------------------------------------
era, EraResult                       Juang & Pappa ERA from records or FRFs
mac, modal_frequencies               modal assurance criterion (Table 8.2), frequencies of a realization
markov_from_frf                      Markov parameters from an FRF by inverse FFT
update_stiffness, condense_static    eq. (8.6) objective, eq. (8.8) condensation
EQ_8_7_KIP_PER_IN                    the seed's updated stiffness of eq. (8.7)

MR damper (``rths_design.identify.bouc_wen``)
---------------------------------------------
fit_bouc_wen, BoucWenFit             Table 9.1 from constant-voltage tests
BoucWenTest, sine_tests              one test record; the seed's sine tests at several voltages

Test signals (``rths_design.identify.excitation``)
--------------------------------------------------
band_limited_noise                   seeded band-limited white noise
periodic_response, white_noise_test  exact synthetic records of a plant
"""

from .bouc_wen import BoucWenFit, BoucWenTest, fit_bouc_wen, sine_tests
from .era import EraResult, era, mac, markov_from_frf, modal_frequencies
from .excitation import band_limited_noise, periodic_response, white_noise_test
from .fit import FitResult, fit_frf, fit_rational
from .frf import Frf, default_segment, estimate_frf, frf_from_experiments, frf_from_records
from .updating import EQ_8_7_KIP_PER_IN, condense_static, update_stiffness

__all__ = ["estimate_frf", "Frf", "frf_from_experiments", "frf_from_records", "default_segment", "fit_frf", "fit_rational",
           "FitResult", "era", "EraResult", "mac", "modal_frequencies", "markov_from_frf", "update_stiffness",
           "condense_static", "EQ_8_7_KIP_PER_IN", "fit_bouc_wen", "BoucWenFit", "BoucWenTest", "sine_tests",
           "band_limited_noise", "periodic_response", "white_noise_test"]
