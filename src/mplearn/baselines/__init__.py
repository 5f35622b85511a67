"""Comparison models: SEDS (Khansari-Zadeh & Billard 2011), CLF-DM (Khansari-Zadeh &
Billard 2014), TP-GMM (Calinon et al. 2013) and their GMR maths."""

from mplearn.baselines._clfdm import CLFDM
from mplearn.baselines._gmr import gmr_field, gmr_weights, log_gaussian, precision_cholesky
from mplearn.baselines._seds import SEDS, SEDSParameters, seds_objective
from mplearn.baselines._tpgmm import TPGMM

__all__ = ["CLFDM", "SEDS", "SEDSParameters", "TPGMM", "gmr_field", "gmr_weights", "log_gaussian",
           "precision_cholesky", "seds_objective"]
