"""RTHS prediction: substructure partitions and the sampled-data loop.

Partitions (``rths_design.rths.partition``)
-------------------------------------------
SdofPartition, TABLE_7_1     numerical + experimental parts; seed Table 7.1 matrix

Sampled-data loop (``rths_design.rths.sampled``)
-------------------------------------------------
sampled_rths_loop            the loop at fs as one discrete system (CR, ZOH, controller)
sampled_stability            spectral radius over a reference-frequency sweep
"""

from .partition import TABLE_7_1, SdofPartition
from .sampled import SampledStability, cr_parameters, sampled_rths_loop, sampled_stability

__all__ = ["SdofPartition", "TABLE_7_1", "sampled_rths_loop", "sampled_stability",
           "SampledStability", "cr_parameters"]
