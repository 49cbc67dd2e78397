#include "eval/error_type.h"

#include <fmt/format.h>

#include <stdexcept>

namespace bopeval {

std::string ErrorTypeName(ErrorType t) {
  switch (t) {
    case ErrorType::kVsd:
      return "vsd";
    case ErrorType::kMssd:
      return "mssd";
    case ErrorType::kMspd:
      return "mspd";
    case ErrorType::kAd:
      return "ad";
    case ErrorType::kAdd:
      return "add";
    case ErrorType::kAdi:
      return "adi";
    case ErrorType::kRe:
      return "re";
    case ErrorType::kTe:
      return "te";
    case ErrorType::kProj:
      return "proj";
  }
  return "?";
}

ErrorType ParseErrorType(const std::string& name) {
  for (ErrorType t :
       {ErrorType::kVsd, ErrorType::kMssd, ErrorType::kMspd, ErrorType::kAd, ErrorType::kAdd,
        ErrorType::kAdi, ErrorType::kRe, ErrorType::kTe, ErrorType::kProj}) {
    if (ErrorTypeName(t) == name) return t;
  }
  throw std::invalid_argument(fmt::format(
      "unknown error type '{}' (valid: vsd, mssd, mspd, ad, add, adi, re, te, proj)", name));
}

std::vector<ErrorType> ParseErrorTypes(const std::string& list) {
  std::vector<ErrorType> out;
  size_t s = 0;
  while (s <= list.size()) {
    const size_t c = list.find(',', s);
    const std::string tok = list.substr(s, c == std::string::npos ? std::string::npos : c - s);
    if (!tok.empty()) {
      const ErrorType t = ParseErrorType(tok);
      bool dup = false;
      for (ErrorType o : out) dup |= o == t;
      if (!dup) out.push_back(t);
    }
    if (c == std::string::npos) break;
    s = c + 1;
  }
  if (out.empty()) throw std::invalid_argument("no error type given");
  return out;
}

std::vector<double> Bop19Fractions() {
  // np.arange(0.05, 0.51, 0.05): eval_bop19_pose.py passes these on the
  // command line as shortest round-trip text, so they stay exactly these.
  std::vector<double> v;
  for (int i = 0; i < 10; ++i) v.push_back(0.05 + i * 0.05);
  return v;
}

std::vector<double> DecimalFractions() {
  // Thresholds typed as decimals (eval_calc_scores.py --correct_th_ad=0.05,...).
  return {0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5};
}

std::vector<double> Bop19MspdThresholds() {
  std::vector<double> v;
  for (int i = 1; i <= 10; ++i) v.push_back(5.0 * i);
  return v;
}

Normalization NormalizationOf(ErrorType t) {
  switch (t) {
    case ErrorType::kMssd:
    case ErrorType::kAd:
    case ErrorType::kAdd:
    case ErrorType::kAdi:
      return Normalization::kDiameter;
    case ErrorType::kMspd:
      return Normalization::kImageWidth;
    default:
      return Normalization::kNone;
  }
}

std::vector<double> DefaultThresholds(ErrorType t) {
  switch (t) {
    case ErrorType::kMspd:
      return Bop19MspdThresholds();
    case ErrorType::kRe:
    case ErrorType::kTe:
    case ErrorType::kProj:
      return {5.0};
    case ErrorType::kAd:
    case ErrorType::kAdd:
    case ErrorType::kAdi:
      return DecimalFractions();
    default:
      return Bop19Fractions();
  }
}

std::string ErrorSignature(ErrorType t, int n_top, double vsd_delta, double vsd_tau) {
  std::string s = fmt::format("error={}_ntop={}", ErrorTypeName(t), n_top);
  if (t == ErrorType::kVsd) s += fmt::format("_delta={:.3f}_tau={:.3f}", vsd_delta, vsd_tau);
  return s;
}

std::string ScoreSignature(double threshold, double visib_gt_min) {
  return fmt::format("th={:.3f}_min-visib={:.3f}", threshold, visib_gt_min);
}

}  // namespace bopeval
