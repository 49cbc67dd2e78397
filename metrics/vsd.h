// Visible Surface Discrepancy (bop_toolkit pose_error.vsd, spec §3.2), with every quirk of
// the reference: distances from integer pixel coordinates in float64, the visibility
// difference in float32, missing test depth counted as visible (bop19), V_est including
// V_gt ∩ {est rendered}, 1.0 for an empty union, step cost e >= tau.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/pose.h"
#include "dataset/image.h"
#include "metrics/visibility.h"
#include "render/renderer.h"

namespace bopeval {

enum class VsdCost {
  kStep,     // cost 1 where e >= tau (SIXD'17 onwards, BOP)
  kTlinear,  // min(e / tau, 1) (ECCVW'16)
};

// 0.05 + i * 0.05 for i = 0..9, in float64 (np.arange(0.05, 0.51, 0.05)).
std::vector<double> BopVsdTaus();

struct VsdParams {
  double delta = 15.0;  // mm (5 for ITODD)
  std::vector<double> taus = BopVsdTaus();
  bool normalized_by_diameter = true;
  VsdCost cost = VsdCost::kStep;
  VisibMode visib_mode = VisibMode::kBop19;
};

// Pixel counts behind one VSD evaluation (for tests and diagnostics).
struct VsdStats {
  long union_count = 0;
  long inter_count = 0;
  std::vector<double> errors;  // one per tau
};

// VSD from depth images of equal size (test depth in mm; renders: camera Z, 0 = none). Step
// cost, bop19 visibility. Throws std::invalid_argument on a size mismatch.
std::vector<double> Vsd(const DepthImage& test_depth_mm, const DepthImage& depth_est,
                        const DepthImage& depth_gt, const Eigen::Matrix3d& K, double delta,
                        const std::vector<double>& taus, bool normalized_by_diameter,
                        double diameter);

// Same on renders of the two poses at the test depth's size (no canvas offset); only the
// union of their hit boxes is visited (a pixel outside both cannot be visible).
VsdStats VsdFromRenders(const DepthImage& test_depth_mm, const DepthPatch& est,
                        const DepthPatch& gt, const Eigen::Matrix3d& K, double diameter,
                        const VsdParams& params = {});

// misc.overlapping_sphere_projections: false when either Z is exactly 0 (or a value is NaN);
// otherwise ||(X_e/Z_e, Y_e/Z_e) - (X_g/Z_g, Y_g/Z_g)|| < radius * (1/Z_e + 1/Z_g), negative
// Z not special-cased.
bool SphereProjectionsOverlap(double radius, const Eigen::Vector3d& t_e,
                              const Eigen::Vector3d& t_g);

// The error calculator's VSD of two cam_from_model poses: the bounding-sphere precheck
// (radius = diameter / 2; no overlap gives 1.0 for every tau without rendering), then renders
// of both poses at the test depth's size with fx, fy, cx, cy of K, then VSD.
std::vector<double> Vsd(const Renderer& renderer, int obj_id, const Pose& cam_from_model_est,
                        const Pose& cam_from_model_gt, const DepthImage& test_depth_mm,
                        const Eigen::Matrix3d& K, double diameter, const VsdParams& params = {},
                        const RenderOptions& render_options = {});

// As above with the GT render done once by the caller (RenderForVsd) and reused for every
// estimate of that GT instance. cam_from_model_gt is needed for the precheck (its t only).
DepthPatch RenderForVsd(const Renderer& renderer, int obj_id, const Pose& cam_from_model,
                        const Eigen::Matrix3d& K, int width, int height,
                        const RenderOptions& render_options = {});
std::vector<double> VsdWithGtRender(const Renderer& renderer, int obj_id,
                                    const Pose& cam_from_model_est, const Pose& cam_from_model_gt,
                                    const DepthPatch& gt_render, const DepthImage& test_depth_mm,
                                    const Eigen::Matrix3d& K, double diameter,
                                    const VsdParams& params = {},
                                    const RenderOptions& render_options = {});

}  // namespace bopeval
