// Error types and their BOP'19 parameters (spec §3.1, §4.1, §5.2).
#pragma once

#include <string>
#include <vector>

namespace bopeval {

enum class ErrorType { kVsd, kMssd, kMspd, kAd, kAdd, kAdi, kRe, kTe, kProj };

std::string ErrorTypeName(ErrorType t);
// Throws std::invalid_argument naming the valid types.
ErrorType ParseErrorType(const std::string& name);
std::vector<ErrorType> ParseErrorTypes(const std::string& comma_list);

// 0.05 + i * 0.05 for i = 0..9 in double (0.15000000000000002, 0.35000000000000003):
// BOP'19's taus and thresholds for vsd and mssd.
std::vector<double> Bop19Fractions();
// 0.05, 0.1, ..., 0.5 as decimals: the ad/add/adi thresholds (not part of BOP'19;
// bop_toolkit's eval_calc_scores.py gets them as typed text).
std::vector<double> DecimalFractions();
// 5, 10, ..., 50 (px).
std::vector<double> Bop19MspdThresholds();

enum class Normalization { kNone, kDiameter, kImageWidth };
Normalization NormalizationOf(ErrorType t);

// Correctness thresholds used by bopeval's default run: BOP'19 ones for
// vsd/mssd/mspd, DecimalFractions() of the diameter for ad/add/adi,
// 5 deg / 5 mm / 5 px for re/te/proj (bop_toolkit's defaults).
std::vector<double> DefaultThresholds(ErrorType t);

// Signatures of bop_toolkit's folder and file names.
std::string ErrorSignature(ErrorType t, int n_top, double vsd_delta = 0, double vsd_tau = 0);
std::string ScoreSignature(double threshold, double visib_gt_min);

}  // namespace bopeval
