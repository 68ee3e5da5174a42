#pragma once
// P-values for the activity maps and the false-discovery-rate threshold.
//
// CCA: Bartlett's chi-square approximation to Wilks' lambda for the first canonical
// correlation, chi2 = -(Neff - 1 - (p + q + 1) / 2) ln(1 - rho^2) with p q degrees of
// freedom, where p is the number of spatial filters the (restricted) solution uses. With all
// five filters for every voxel the restricted CCA is far too conservative (no false
// positives at p < 0.05 on null data); with the filters used it is calibrated (the test
// Significance.FalsePositiveRateOnNullDataIsNearTheNominalLevel measures about 5%).
// GLM: Student's t with the degrees of freedom the caller gives.
// Neff for the noise's autocorrelation comes from NoiseAutocorrelation (the maps); the AR(1)
// form below, Neff = N (1 - a r1) / (1 + a r1) for AR(1) noise a against a regressor of lag-1
// autocorrelation r1 (Bartlett's variance formula for a correlation of two AR(1) series),
// is what the off-task null is compared with in its test.

#include <vector>

namespace neuroglow
{

double EffectiveSamples(double n, double noiseAr1, double regressorLag1);

/// Two-sided p for a canonical correlation rho of p spatial and q temporal signals.
double CcaPValue(double rho, int p, int q, double effectiveN);

/// The smallest rho whose CcaPValue(rho, p, q, effectiveN) is at most `pvalue` (1 when none is).
double CcaRhoReaching(double pvalue, int p, int q, double effectiveN);

/// Two-sided p for a GLM t statistic with `dof` degrees of freedom.
double TPValue(double t, double dof);

/// Benjamini-Hochberg: the largest p-value threshold with FDR <= q among `pvalues`
/// (0 when none passes).
double FdrThreshold(std::vector<double> pvalues, double q);

} // namespace neuroglow
