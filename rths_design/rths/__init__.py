"""RTHS prediction: partitions, sensitivity, continuous and sampled-data analysis, limits.

Partitions (``rths_design.rths.partition``)
-------------------------------------------
Partition                    numerical + experimental parts; Table 7.1, Table 8.3 families
rayleigh                     Rayleigh damping from two modal ratios

Sensitivity, seed Ch. 3 (``rths_design.rths.sensitivity``)
----------------------------------------------------------
linearized_hybrid            eq. (3.4) for an amplitude and a delay error
max_allowable_delay          Ct / (Ke - Me w^2) (Fig. 7.3)
ratios                       alpha, beta and the artificial damping of eq. (3.5)

Continuous analysis, Sec. 7.2 (``rths_design.rths.continuous``)
---------------------------------------------------------------
rths_response, reference_response   x_d / a_g of the hybrid loop and of the reference
system_error                 E_SS of eq. (7.1)
continuous_unstable_poles    argument-principle count of right half-plane poles

Sampled-data loop (``rths_design.rths.sampled``)
-------------------------------------------------
sampled_rths_loop            the loop at fs as one discrete system (CR or Newmark, ZOH)
SampledLoop                  plant and controller prepared once for many partitions

Partition files (``rths_design.rths.partition_file``)
-----------------------------------------------------
read_partition, PartitionSpec        TOML/JSON partition families, sweeps, shown members

Limits (``rths_design.rths.sweep``)
-----------------------------------
stability_sweep, sampled_stability, StabilitySweep
stability_limit              the sampled limit only, stopping at the first unstable member

The whole prediction (``rths_design.rths.analysis``)
----------------------------------------------------
analyze, Analysis            what ``rths-design analyze`` prints and writes
"""

from .analysis import Analysis, analyze, sampled_response
from .continuous import (SystemErrorIndex, continuous_unstable_poles, reference_response,
                         rths_response, system_error)
from .partition import TABLE_7_1, Partition, rayleigh
from .partition_file import PartitionSpec, read_partition
from .sampled import SampledLoop, cr_parameters, sampled_rths_loop, spectral_radius
from .sensitivity import LinearizedHybrid, linearized_hybrid, max_allowable_delay, ratios
from .sweep import StabilitySweep, is_stable, sampled_stability, stability_limit, stability_sweep

__all__ = ["Partition", "TABLE_7_1", "rayleigh", "linearized_hybrid", "LinearizedHybrid",
           "max_allowable_delay", "ratios", "rths_response", "reference_response", "system_error",
           "SystemErrorIndex", "continuous_unstable_poles", "sampled_rths_loop", "cr_parameters",
           "spectral_radius", "SampledLoop", "stability_limit", "stability_sweep", "sampled_stability", "StabilitySweep", "is_stable",
           "read_partition", "PartitionSpec", "analyze", "Analysis", "sampled_response"]
