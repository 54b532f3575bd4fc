"""Matplotlib figures used by the command line and the studies.

Every figure has labelled axes with units, a legend, log-frequency axes in Hz
and the seed's figure number in its title. Figures are written atomically
(:func:`save_figure`). The non-interactive Agg backend is used, so no display
is needed; matplotlib is imported only when a figure is drawn.

Shared (``rths_design.plotting._base``)
---------------------------------------
pyplot, figure_format, save_figure   matplotlib (Agg) on first use; the figure type of a path; atomic save
FIGURE_FORMATS                       the figure types, by suffix

Designs (``rths_design.plotting.design``)
-----------------------------------------
design_figure, knob_figure           a design's loop and closed loop (Figs. 6.9, 6.10, 8.4); limits per knob
pareto_figure                        a robust-design search's non-dominated designs

Predictions and runs (``rths_design.plotting.prediction``)
----------------------------------------------------------
analysis_figure, simulation_figure   a prediction (Figs. 7.3-7.5, 8.10-8.11); a simulated test (Figs. 7.7, 8.12)

Records (``rths_design.plotting.identification``)
-------------------------------------------------
pdc_figure, identify_figure          the PDC (Fig. 4.7); an identified fit against its FRF
diagnosis_figure                     a diagnosis: measured against the model, before and after
"""

from ._base import FIGURE_FORMATS, figure_format, pyplot, save_figure
from .design import design_figure, knob_figure, pareto_figure
from .identification import diagnosis_figure, identify_figure, pdc_figure
from .prediction import analysis_figure, simulation_figure

__all__ = ["pyplot", "figure_format", "save_figure", "FIGURE_FORMATS", "design_figure", "knob_figure", "pareto_figure",
           "analysis_figure", "simulation_figure", "pdc_figure", "identify_figure", "diagnosis_figure"]
