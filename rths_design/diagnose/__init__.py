"""Diagnosis: find where a model and measured records disagree, name the missing effect, fix it.

The model it fixes is :class:`rths_design.plants.Model` (the one every stage uses); the effect
registry is :data:`rths_design.plants.EFFECTS` and the effects' forms
:func:`rths_design.plants.predict`.

The workflow (``rths_design.diagnose.workflow``)
------------------------------------------------
diagnose                            compare, localize, name (held-out evidence), fix, repeat
localize, gap_percent               where the gap lives; NRMS gap of x_m

Records and results (``rths_design.diagnose.results``)
------------------------------------------------------
Measured, Candidate, Diagnosis      one record; one candidate effect's fit and evidence; the result

Confusion matrices on the virtual rig (``rths_design.diagnose.campaign``)
-------------------------------------------------------------------------
campaign_cases, run_campaign        the cases (kinds x magnitudes x seeds, pairs, clean, outside); their diagnoses
summarize                           shares right against the issue's targets, and the matrix
"""

from .campaign import campaign_cases, run_campaign, summarize
from .results import Candidate, Diagnosis, Measured
from .workflow import diagnose, gap_percent, localize

__all__ = ["diagnose", "Diagnosis", "Measured", "Candidate", "localize", "gap_percent", "campaign_cases",
           "run_campaign", "summarize"]
