// The Python module `bopeval` (pybind11): pose errors on numpy arrays, and the BOP'19, BOP'24
// and paper protocols on estimates in memory. A thin binding: every number comes from the
// library functions the CLI calls (metrics/pose_error.h, eval/vsd_errors.h,
// EvaluateBop19/EvaluateBop24/ComputePaperMetrics), so it is the CLI's to the last bit.
//
// Arguments are converted and checked with the GIL held; the computation runs with the GIL
// released, in a TBB arena of `threads` workers (0 = all cores). Bad arguments raise
// ValueError naming the argument; bad input data (files, estimates) raise bopeval.InputError
// (a ValueError) with .file, .line and .field.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/input_error.h"
#include "dataset/image.h"
#include "dataset/json_io.h"
#include "dataset/results_csv.h"
#include "eval/bop19.h"
#include "eval/bop24.h"
#include "eval/error_type.h"
#include "eval/errors_stage.h"
#include "eval/eval_data.h"
#include "eval/paper_metrics.h"
#include "eval/vsd_errors.h"
#include "metrics/pose_error.h"
#include "model_runner/mrcnet/training_samples.h"
#include "render/renderer.h"

namespace py = pybind11;

namespace bopeval {
namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// The rotation tolerance of the results CSV (CsvOptions), also for the pose functions.
constexpr double kRotationTolerance = CsvOptions{}.rotation_tolerance;

[[noreturn]] void Fail(const std::string& what) { throw std::invalid_argument(what); }

std::string ShapeText(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) {
    if (i) s += ", ";
    s += std::to_string(a.shape(i));
  }
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// A float64 C-contiguous copy/view of `obj`, or ValueError naming `name`.
Array ToArray(py::handle obj, const std::string& name) {
  if (obj.is_none()) Fail(name + ": None is not an array");
  Array a = Array::ensure(obj);
  if (!a) Fail(name + ": not convertible to a float64 array");
  return a;
}

void CheckFinite(const Array& a, const std::string& name) {
  const double* p = a.data();
  for (py::ssize_t i = 0; i < a.size(); ++i)
    if (!std::isfinite(p[i]))
      Fail(name + ": non-finite value " + std::to_string(p[i]) + " at flat index " +
           std::to_string(i));
}

void CheckRotationArg(const Eigen::Matrix3d& R, const std::string& name) {
  try {
    CheckRotation(R, kRotationTolerance, name, 0, "");
  } catch (const InputError& e) {
    Fail(e.what());
  }
}

// R: (3, 3) or (N, 3, 3); t: (3,), (3, 1), (N, 3) or (N, 3, 1). Finite, R rotations.
struct Poses {
  std::vector<Pose> poses;
  bool single = true;
};

// R: (3, 3) -> one matrix, (N, 3, 3) -> N; finite rotations.
std::vector<Eigen::Matrix3d> ToRotations(py::handle obj, const std::string& name, bool* single) {
  const Array R = ToArray(obj, name);
  py::ssize_t n = 1;
  if (R.ndim() == 2 && R.shape(0) == 3 && R.shape(1) == 3) {
    *single = true;
  } else if (R.ndim() == 3 && R.shape(1) == 3 && R.shape(2) == 3) {
    *single = false;
    n = R.shape(0);
  } else {
    Fail(name + ": expected shape (3, 3) or (N, 3, 3), got " + ShapeText(R));
  }
  CheckFinite(R, name);
  std::vector<Eigen::Matrix3d> out(n);
  for (py::ssize_t i = 0; i < n; ++i) {
    for (int k = 0; k < 9; ++k) out[i](k / 3, k % 3) = R.data()[i * 9 + k];
    CheckRotationArg(out[i], *single ? name : name + "[" + std::to_string(i) + "]");
  }
  return out;
}

// t: (3,) or (3, 1) -> one vector, (N, 3) or (N, 3, 1) -> N; finite.
std::vector<Eigen::Vector3d> ToTranslations(py::handle obj, const std::string& name, bool* single) {
  const Array t = ToArray(obj, name);
  py::ssize_t n = 1;
  if ((t.ndim() == 1 && t.shape(0) == 3) || (t.ndim() == 2 && t.shape(0) == 3 && t.shape(1) == 1)) {
    *single = true;
  } else if ((t.ndim() == 2 && t.shape(1) == 3) ||
             (t.ndim() == 3 && t.shape(1) == 3 && t.shape(2) == 1)) {
    *single = false;
    n = t.shape(0);
  } else {
    Fail(name + ": expected shape (3,), (3, 1), (N, 3) or (N, 3, 1), got " + ShapeText(t));
  }
  CheckFinite(t, name);
  std::vector<Eigen::Vector3d> out(n);
  for (py::ssize_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) out[i][k] = t.data()[i * 3 + k];
  return out;
}

// R and t of the same count (either may be absent: identity / zero).
Poses ToPoses(py::handle R_obj, py::handle t_obj, const std::string& rname,
              const std::string& tname) {
  Poses out;
  bool r_single = true, t_single = true;
  std::vector<Eigen::Matrix3d> Rs;
  std::vector<Eigen::Vector3d> ts;
  if (!R_obj.is_none()) Rs = ToRotations(R_obj, rname, &r_single);
  if (!t_obj.is_none()) ts = ToTranslations(t_obj, tname, &t_single);
  if (!Rs.empty() && !ts.empty() && (r_single != t_single || Rs.size() != ts.size()))
    Fail(tname + ": " + (t_single ? std::string("one") : std::to_string(ts.size())) +
         " translation(s) for " + (r_single ? std::string("one") : std::to_string(Rs.size())) +
         " rotation(s) in " + rname);
  out.single = Rs.empty() ? t_single : r_single;
  out.poses.resize(std::max(Rs.size(), ts.size()));
  for (size_t i = 0; i < out.poses.size(); ++i) {
    if (!Rs.empty()) out.poses[i].R = Rs[i];
    if (!ts.empty()) out.poses[i].t = ts[i];
  }
  return out;
}

// Estimate and GT batches of equal size, or one side single (broadcast).
struct PosePairs {
  Poses est, gt;
  size_t n = 1;
  bool single = true;
  const Pose& Est(size_t i) const { return est.poses[est.single ? 0 : i]; }
  const Pose& Gt(size_t i) const { return gt.poses[gt.single ? 0 : i]; }
};

// need_R / need_t: None is a ValueError (else: identity / zero, for re and te).
PosePairs ToPosePairs(py::handle R_est, py::handle t_est, py::handle R_gt, py::handle t_gt,
                      bool need_R = true, bool need_t = true) {
  for (const auto& [h, name, need] :
       {std::make_tuple(R_est, "R_est", need_R), std::make_tuple(t_est, "t_est", need_t),
        std::make_tuple(R_gt, "R_gt", need_R), std::make_tuple(t_gt, "t_gt", need_t)})
    if (need && h.is_none()) Fail(std::string(name) + ": None is not an array");
  PosePairs p;
  p.est = ToPoses(R_est, t_est, "R_est", "t_est");
  p.gt = ToPoses(R_gt, t_gt, "R_gt", "t_gt");
  p.single = p.est.single && p.gt.single;
  if (!p.est.single && !p.gt.single && p.est.poses.size() != p.gt.poses.size())
    Fail("R_est, R_gt: " + std::to_string(p.est.poses.size()) + " estimates but " +
         std::to_string(p.gt.poses.size()) + " GT poses (give equal counts or one GT pose)");
  p.n = p.est.single ? p.gt.poses.size() : p.est.poses.size();
  return p;
}

// (M, 3) model points, M >= 1, finite -> 3 x M.
Points3 ToPoints(py::handle obj, const std::string& name) {
  const Array a = ToArray(obj, name);
  if (a.ndim() != 2 || a.shape(1) != 3 || a.shape(0) < 1)
    Fail(name + ": expected shape (M, 3) with M >= 1, got " + ShapeText(a));
  CheckFinite(a, name);
  Points3 pts(3, a.shape(0));
  for (py::ssize_t i = 0; i < a.shape(0); ++i)
    for (int k = 0; k < 3; ++k) pts(k, i) = a.data()[i * 3 + k];
  return pts;
}

Eigen::Matrix3d ToK(py::handle obj, const std::string& name) {
  const Array a = ToArray(obj, name);
  if (a.ndim() != 2 || a.shape(0) != 3 || a.shape(1) != 3)
    Fail(name + ": expected shape (3, 3), got " + ShapeText(a));
  CheckFinite(a, name);
  Eigen::Matrix3d K;
  for (int k = 0; k < 9; ++k) K(k / 3, k % 3) = a.data()[k];
  return K;
}

// None: the identity only; else a sequence of {'R': (3, 3), 't': (3,) or (3, 1)} as
// bop_toolkit's misc.get_symmetry_transformations returns.
std::vector<Pose> ToSymmetries(py::handle obj) {
  if (obj.is_none()) return {Pose{}};
  if (!py::isinstance<py::sequence>(obj) || py::isinstance<py::str>(obj))
    Fail("syms: expected None or a sequence of {'R': (3, 3), 't': (3, 1)} dicts");
  std::vector<Pose> out;
  const py::sequence seq = py::reinterpret_borrow<py::sequence>(obj);
  for (size_t i = 0; i < seq.size(); ++i) {
    const std::string name = "syms[" + std::to_string(i) + "]";
    const py::object s = seq[i];
    if (!py::isinstance<py::dict>(s) || !s.contains("R") || !s.contains("t"))
      Fail(name + ": expected a dict with keys 'R' and 't'");
    const Poses p = ToPoses(s["R"], s["t"], name + "['R']", name + "['t']");
    if (!p.single) Fail(name + ": expected one R (3, 3) and one t (3, 1)");
    out.push_back(p.poses[0]);
  }
  if (out.empty()) Fail("syms: empty (give None for no symmetry)");
  return out;
}

int CheckThreads(int threads) {
  if (threads < 0) Fail("threads: " + std::to_string(threads) + " is negative (0 = all cores)");
  return threads;
}

// Runs f with the GIL released, on `threads` TBB workers (0: all cores).
template <class F>
void RunReleased(int threads, F&& f) {
  CheckThreads(threads);
  py::gil_scoped_release release;
  if (threads > 0) {
    tbb::task_arena arena(threads);
    arena.execute(f);
  } else {
    f();
  }
}

// One value per pose pair: a float for single poses, else an (N,) array.
template <class F>
py::object PerPair(const PosePairs& pairs, int threads, F&& error) {
  std::vector<double> out(pairs.n);
  if (pairs.n == 1) {  // no arena for one pair (its set-up costs more than a small model)
    CheckThreads(threads);
    py::gil_scoped_release release;
    out[0] = error(pairs.Est(0), pairs.Gt(0));
  } else {
    RunReleased(threads, [&] {
      tbb::parallel_for(size_t(0), pairs.n,
                        [&](size_t i) { out[i] = error(pairs.Est(i), pairs.Gt(i)); });
    });
  }
  if (pairs.single) return py::float_(out[0]);
  py::array_t<double> a(static_cast<py::ssize_t>(out.size()));
  std::copy(out.begin(), out.end(), a.mutable_data());
  return a;
}

// nlohmann JSON (ours, as written to the files) -> Python objects.
py::object ToPython(const Json& j) {
  switch (j.type()) {
    case Json::value_t::null:
      return py::none();
    case Json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case Json::value_t::number_integer:
      return py::int_(j.get<long long>());
    case Json::value_t::number_unsigned:
      return py::int_(j.get<unsigned long long>());
    case Json::value_t::number_float:
      return py::float_(j.get<double>());
    case Json::value_t::string:
      return py::str(j.get<std::string>());
    case Json::value_t::array: {
      py::list l;
      for (const Json& e : j) l.append(ToPython(e));
      return l;
    }
    case Json::value_t::object: {
      py::dict d;
      for (auto it = j.begin(); it != j.end(); ++it) d[py::str(it.key())] = ToPython(it.value());
      return d;
    }
    default:
      throw std::runtime_error("unsupported JSON value");
  }
}

py::array_t<double> Matrix3ToArray(const Eigen::Matrix3d& M) {
  py::array_t<double> a({3, 3});
  for (int k = 0; k < 9; ++k) a.mutable_data()[k] = M(k / 3, k % 3);
  return a;
}

py::array_t<double> Vector3ToColumn(const Eigen::Vector3d& v) {
  py::array_t<double> a({3, 1});
  for (int k = 0; k < 3; ++k) a.mutable_data()[k] = v[k];
  return a;
}

// ---------------------------------------------------------------- Dataset

class PyDataset {
 public:
  PyDataset(const std::filesystem::path& datasets_path, const std::string& name,
            const std::string& split, const std::string& split_type, const std::string& targets,
            std::optional<std::vector<int>> obj_ids, int threads)
      : name_(name), split_(split), split_type_(split_type) {
    options_.datasets_path = datasets_path;
    options_.targets_filename = targets;
    options_.overrides.obj_ids = std::move(obj_ids);
    RunReleased(threads, [&] { data_ = LoadDatasetData(name_, split_, split_type_, options_); });
  }

  const DatasetData& data() const { return data_; }
  const DatasetOptions& options() const { return options_; }
  const std::string& name() const { return name_; }
  const std::string& split() const { return split_; }
  const std::string& split_type() const { return split_type_; }

  // The renderer of every model, made on first use (GIL released by the caller).
  const Renderer& renderer() {
    std::call_once(renderer_once_, [&] {
      renderer_ = std::make_unique<Renderer>();
      for (const auto& [id, m] : data_.models) renderer_->AddModel(m);
    });
    return *renderer_;
  }

  // The data as BOP'24's detection mode sees it (targets rebuilt from the GT), on first use.
  const DatasetData& detection_data() {
    std::call_once(detection_once_,
                   [&] { detection_ = std::make_unique<DatasetData>(WithGtObjectTargets(data_)); });
    return *detection_;
  }

  const ModelInfo& Info(int obj_id) const {
    auto it = data_.models_info.find(obj_id);
    if (it == data_.models_info.end() || !data_.symmetries.count(obj_id))
      Fail("obj_id: object " + std::to_string(obj_id) + " is not in dataset '" + name_ + "'");
    return it->second;
  }
  const ObjectModel& Model(int obj_id) const {
    Info(obj_id);
    return data_.models.at(obj_id);
  }
  const SceneData& Scene(int scene_id) const {
    auto it = data_.scenes.find(scene_id);
    if (it == data_.scenes.end())
      Fail("scene_id: scene " + std::to_string(scene_id) + " has no targets in dataset '" + name_ +
           "'");
    return it->second;
  }
  const CameraInfo& Camera(int scene_id, int im_id) const {
    const SceneData& sd = Scene(scene_id);
    auto it = sd.camera.find(im_id);
    if (it == sd.camera.end())
      Fail("im_id: image " + std::to_string(im_id) + " is not in scene " +
           std::to_string(scene_id));
    return it->second;
  }

 private:
  std::string name_, split_, split_type_;
  DatasetOptions options_;
  DatasetData data_;
  std::once_flag renderer_once_, detection_once_;
  std::unique_ptr<Renderer> renderer_;
  std::unique_ptr<DatasetData> detection_;
};

// ---------------------------------------------------------------- estimates

constexpr const char* kEstimatesSource = "estimates";

int ToId(double v, const std::string& name) {
  if (!(std::isfinite(v) && v == std::floor(v) && v >= std::numeric_limits<int>::min() &&
        v <= std::numeric_limits<int>::max()))
    Fail(name + ": " + std::to_string(v) + " is not an integer id");
  return static_cast<int>(v);
}

// Values are kept as given (non-finite ones too): ValidateEstimates reports them with the row.
void FillPose(const Array& R, const Array& t, size_t i, Estimate* e) {
  for (int k = 0; k < 9; ++k) e->cam_from_model.R(k / 3, k % 3) = R.data()[i * 9 + k];
  for (int k = 0; k < 3; ++k) e->cam_from_model.t[k] = t.data()[i * 3 + k];
}

// A dict of arrays {scene_id, im_id, obj_id, score: (N,), R: (N, 3, 3) or (N, 9), t: (N, 3) or
// (N, 3, 1), time: (N,) optional}, or a sequence of dicts with those keys (R (3, 3), t (3,) or
// (3, 1), as bop_toolkit's inout.load_bop_results returns). Rows are numbered from 1.
std::vector<Estimate> ToEstimates(py::handle obj) {
  std::vector<Estimate> out;
  if (py::isinstance<py::dict>(obj)) {
    const py::dict d = py::reinterpret_borrow<py::dict>(obj);
    for (const char* key : {"scene_id", "im_id", "obj_id", "score", "R", "t"})
      if (!d.contains(key)) Fail(std::string("estimates: no key '") + key + "'");
    auto column = [&](const char* key) {
      const Array a = ToArray(d[key], std::string("estimates['") + key + "']");
      if (a.ndim() != 1)
        Fail(std::string("estimates['") + key + "']: expected shape (N,), got " + ShapeText(a));
      return a;
    };
    const Array scene = column("scene_id"), im = column("im_id"), obj_ids = column("obj_id"),
                score = column("score");
    const py::ssize_t n = scene.shape(0);
    const std::optional<Array> time = d.contains("time") && !d["time"].is_none()
                                          ? std::optional<Array>(column("time"))
                                          : std::nullopt;
    for (const auto& [key, a] : std::vector<std::pair<const char*, const Array*>>{
             {"im_id", &im}, {"obj_id", &obj_ids}, {"score", &score}})
      if (a->shape(0) != n)
        Fail(std::string("estimates['") + key + "']: " + std::to_string(a->shape(0)) +
             " values but scene_id has " + std::to_string(n));
    if (time && time->shape(0) != n)
      Fail("estimates['time']: " + std::to_string(time->shape(0)) + " values but scene_id has " +
           std::to_string(n));
    const Array R = ToArray(d["R"], "estimates['R']"), t = ToArray(d["t"], "estimates['t']");
    const bool r_ok = R.ndim() >= 2 && R.shape(0) == n &&
                      ((R.ndim() == 3 && R.shape(1) == 3 && R.shape(2) == 3) ||
                       (R.ndim() == 2 && R.shape(1) == 9));
    if (!r_ok)
      Fail("estimates['R']: expected shape (" + std::to_string(n) + ", 3, 3) or (" +
           std::to_string(n) + ", 9), got " + ShapeText(R));
    const bool t_ok = t.ndim() >= 2 && t.shape(0) == n &&
                      ((t.ndim() == 2 && t.shape(1) == 3) ||
                       (t.ndim() == 3 && t.shape(1) == 3 && t.shape(2) == 1));
    if (!t_ok)
      Fail("estimates['t']: expected shape (" + std::to_string(n) + ", 3) or (" +
           std::to_string(n) + ", 3, 1), got " + ShapeText(t));
    out.resize(n);
    for (py::ssize_t i = 0; i < n; ++i) {
      Estimate& e = out[i];
      const std::string row = "[" + std::to_string(i) + "]";
      e.line = static_cast<int>(i) + 1;
      e.scene_id = ToId(scene.data()[i], "estimates['scene_id']" + row);
      e.im_id = ToId(im.data()[i], "estimates['im_id']" + row);
      e.obj_id = ToId(obj_ids.data()[i], "estimates['obj_id']" + row);
      e.score = score.data()[i];
      e.time = time ? time->data()[i] : -1.0;
      FillPose(R, t, i, &e);
    }
    return out;
  }
  if (!py::isinstance<py::sequence>(obj) || py::isinstance<py::str>(obj))
    Fail(
        "estimates: expected a dict of arrays or a sequence of dicts "
        "(scene_id, im_id, obj_id, score, R, t, time)");
  const py::sequence seq = py::reinterpret_borrow<py::sequence>(obj);
  out.resize(seq.size());
  for (size_t i = 0; i < seq.size(); ++i) {
    const std::string row = "estimates[" + std::to_string(i) + "]";
    const py::object item = seq[i];
    if (!py::isinstance<py::dict>(item)) Fail(row + ": expected a dict");
    const py::dict d = py::reinterpret_borrow<py::dict>(item);
    for (const char* key : {"scene_id", "im_id", "obj_id", "score", "R", "t"})
      if (!d.contains(key)) Fail(row + ": no key '" + key + "'");
    auto scalar = [&](const char* key) {
      const Array a = ToArray(d[key], row + "['" + key + "']");
      if (a.size() != 1) Fail(row + "['" + key + "']: expected one number, got " + ShapeText(a));
      return a.data()[0];
    };
    Estimate& e = out[i];
    e.line = static_cast<int>(i) + 1;
    e.scene_id = ToId(scalar("scene_id"), row + "['scene_id']");
    e.im_id = ToId(scalar("im_id"), row + "['im_id']");
    e.obj_id = ToId(scalar("obj_id"), row + "['obj_id']");
    e.score = scalar("score");
    e.time = d.contains("time") && !d["time"].is_none() ? scalar("time") : -1.0;
    const Array R = ToArray(d["R"], row + "['R']"), t = ToArray(d["t"], row + "['t']");
    if (!((R.ndim() == 2 && R.shape(0) == 3 && R.shape(1) == 3) ||
          (R.ndim() == 1 && R.shape(0) == 9)))
      Fail(row + "['R']: expected shape (3, 3) or (9,), got " + ShapeText(R));
    if (!((t.ndim() == 1 && t.shape(0) == 3) ||
          (t.ndim() == 2 && t.shape(0) == 3 && t.shape(1) == 1)))
      Fail(row + "['t']: expected shape (3,) or (3, 1), got " + ShapeText(t));
    FillPose(R, t, 0, &e);
  }
  return out;
}

// Estimates converted (GIL held), validated as the CSV loader validates (source
// "estimates", line = row + 1) and checked against the dataset.
ResultsData ToResults(py::handle estimates, const DatasetData& data, double rotation_tolerance) {
  if (!(std::isfinite(rotation_tolerance) && rotation_tolerance >= 0))
    Fail("rotation_tolerance: " + std::to_string(rotation_tolerance) +
         " is not a finite value >= 0");
  std::vector<Estimate> ests = ToEstimates(estimates);
  CsvOptions csv;
  csv.rotation_tolerance = rotation_tolerance;
  ValidateEstimates(ests, kEstimatesSource, csv);
  return MakeResults(std::move(ests), kEstimatesSource, data);
}

std::vector<ErrorType> ToErrorTypes(py::handle obj) {
  if (py::isinstance<py::str>(obj)) return ParseErrorTypes(obj.cast<std::string>());
  if (!py::isinstance<py::sequence>(obj))
    Fail("errors: expected a comma-separated string or a sequence of error type names");
  std::vector<ErrorType> out;
  for (const py::handle e : py::reinterpret_borrow<py::sequence>(obj)) {
    if (!py::isinstance<py::str>(e)) Fail("errors: every entry must be a string");
    out.push_back(ParseErrorType(e.cast<std::string>()));
  }
  return out;
}

// ---------------------------------------------------------------- MrcNetSampler

template <typename T>
py::array_t<T> ToNumpy(const std::vector<T>& v, std::vector<py::ssize_t> shape) {
  py::array_t<T> a(shape);
  if (static_cast<size_t>(a.size()) != v.size())
    throw std::logic_error("MrcNetSampler: sample array of unexpected size");
  std::memcpy(a.mutable_data(), v.data(), v.size() * sizeof(T));
  return a;
}

std::unique_ptr<MrcNetSampler> MakeSampler(const std::filesystem::path& dataset_dir,
                                           const std::string& split,
                                           std::optional<std::vector<int>> obj_ids,
                                           int rotation_bins, int input_size, int depth_bins,
                                           std::pair<double, double> depth_range,
                                           const std::string& fov_mode, double min_visib_fract,
                                           double box_jitter, const std::string& mesh_folder) {
  MrcNetSampleOptions o;
  o.dataset_dir = dataset_dir;
  o.split = split;
  if (obj_ids) {
    if (obj_ids->empty()) Fail("obj_ids: empty (give None for every object of models_info)");
    o.obj_ids = *obj_ids;
  }
  o.num_rotation_bins = rotation_bins;
  o.input_size = input_size;
  o.xy_cells = input_size / 4;
  o.depth_bins = depth_bins;
  o.depth_range = {depth_range.first, depth_range.second};
  if (fov_mode == "training")
    o.fov_mode = FovMode::kTraining;
  else if (fov_mode == "official")
    o.fov_mode = FovMode::kOfficial;
  else
    Fail("fov_mode: '" + fov_mode + "' is not 'training' or 'official'");
  if (!(std::isfinite(min_visib_fract) && min_visib_fract >= 0 && min_visib_fract <= 1))
    Fail("min_visib_fract: " + std::to_string(min_visib_fract) + " is not in [0, 1]");
  if (!(std::isfinite(box_jitter) && box_jitter >= 0))
    Fail("box_jitter: " + std::to_string(box_jitter) + " is not a finite value >= 0");
  o.min_visib_fract = min_visib_fract;
  o.box_jitter = box_jitter;
  o.mesh_folder = mesh_folder;
  o.quiet = true;
  o.Check();
  if (!std::filesystem::is_directory(dataset_dir))
    Fail("dataset_dir: '" + dataset_dir.string() + "' is not a folder");
  py::gil_scoped_release release;
  return std::make_unique<MrcNetSampler>(o);
}

py::dict SampleToDict(const MrcNetSampler& sampler, const MrcNetSample& s) {
  const py::ssize_t S = sampler.options().input_size, C = sampler.options().xy_cells,
                    K = sampler.num_rotation_bins();
  py::dict d;
  d["img4"] = ToNumpy(s.img4, {4, 4, S, S});
  d["render4"] = ToNumpy(s.render4, {4, 4, S, S});
  d["mask"] = ToNumpy(s.mask, {4, C, C});
  d["rot_label"] = ToNumpy(s.rot_label, {4, K});
  d["rot_nearest"] = ToNumpy(s.rot_nearest, {4});
  d["fov"] = ToNumpy(s.fov, {4, 3});
  d["fov2"] = ToNumpy(s.fov2, {4, 3});
  d["tau"] = ToNumpy(s.tau, {4, 3});
  d["tau0"] = ToNumpy(s.tau0, {4, 3});
  d["tau_reg"] = ToNumpy(s.tau_reg, {4, 3});
  d["delta_R"] = ToNumpy(s.delta_R, {4, 3, 3});
  d["obj_index"] = py::int_(s.obj_index);
  return d;
}

// ---------------------------------------------------------------- docstrings

constexpr const char* kModuleDoc = R"(bopeval: BOP pose-error metrics and protocols in-process.

The numbers are those of the `bopeval` command line (equal to bop_toolkit's), computed by the
same C++ code. Poses are cam_from_model: x_cam = R @ x_model + t, t in mm.

Pose arguments: R (3, 3) with t (3,) or (3, 1) for one pose, or R (N, 3, 3) with t (N, 3) or
(N, 3, 1) for N poses; either side (estimate or GT) may be a single pose. Arrays are converted
to float64; they must be finite and R a rotation (|R^T R - I| and |det R - 1| <= 0.02, the
results CSV's rule), else ValueError naming the argument. One pose pair gives a float, N give
an (N,) array.

Functions: mssd, mspd, add, adi, re, te, proj, vsd; Dataset; evaluate (BOP'19), bop24, paper;
MrcNetSampler (MRC-Net training samples of a BOP split on the fly).
Bad data raises bopeval.InputError (a ValueError) with .file, .line and .field.)";

constexpr const char* kSamplerDoc =
    R"(MrcNetSampler(dataset_dir, split='train_pbr', *, obj_ids=None, rotation_bins=4608, input_size=64, depth_bins=200, depth_range=(0.2, 5.0), fov_mode='training', min_visib_fract=0.2, box_jitter=0.04, mesh_folder='models')

MRC-Net training samples of a BOP split made on the fly, by the C++ code of `bopeval
mrcnet-samples` (data_specs/mrcnet_samples.md): sample(i, seed) is row i of the npy files
that command writes with --seed seed and the same options.

dataset_dir: a BOP dataset folder (e.g. .../lmo); split: a folder of it with
<scene>/scene_gt.json, scene_gt_info.json (`bopeval gt-info` makes it), scene_camera.json,
rgb/<im>.png or .jpg, mask_visib/. obj_ids: the decoder order (None: every object of
models_info.json, read from models_eval/, else mesh_folder/, else models/); every id given
must be in models_info and have an instance in the split. rotation_bins: K, a HEALPix x Hopf
grid size (576, 1944, 4608, ...). input_size: S (a multiple of 32; S / 4 xy cells).
mesh_folder: the meshes obj_<id>.ply (T-LESS: 'models_cad').

Loads the meshes, label tables, renderer and instance list once (GIL released); bad options
raise ValueError, bad or missing files bopeval.InputError naming the file.

len(sampler): the instances (GT with visib_fract >= min_visib_fract, in scene / image / gt
order). instances: int32 (N, 4) of scene_id, im_id, gt_id, obj_index. obj_ids: list.
meta: dict, what samples.json holds (without the seed). sample(i, seed=1): dict of numpy
arrays (see sample's docstring).)";

constexpr const char* kSampleDoc =
    R"(sample(i, seed=1) -> dict

Instance i's four in-plane-rotated crops (GIL released; thread-safe):
img4 uint8 (4, 4, S, S) (B, G, R, box map), render4 uint8 (4, 4, S, S) (stage-2 render, box
map), mask uint8 (4, C, C), rot_label uint8 (4, K), rot_nearest int32 (4,), fov, fov2, tau,
tau0, tau_reg float32 (4, 3), delta_R float32 (4, 3, 3), obj_index int. The random box
jitter and render pose come from a stream of (seed, scene_id, im_id, gt_id). IndexError for
i outside [0, len); bopeval.InputError for a missing or bad rgb / mask_visib image.)";

constexpr const char* kMssdDoc =
    R"(mssd(R_est, t_est, R_gt, t_gt, pts, syms=None, *, threads=0) -> float | ndarray

Maximum Symmetry-aware Surface Distance (mm), bop_toolkit's pose_error.mssd: the minimum
over the symmetries of the maximum vertex distance. pts: (M, 3) model vertices (mm);
syms: None (no symmetry) or a list of {'R': (3, 3), 't': (3, 1)} as
misc.get_symmetry_transformations / Dataset.symmetries returns. No centre-distance
precheck (the errors stage's +inf when ||t_est - t_gt|| >= diameter is not applied).)";

constexpr const char* kMspdDoc =
    R"(mspd(R_est, t_est, R_gt, t_gt, K, pts, syms=None, *, threads=0) -> float | ndarray

Maximum Symmetry-aware Projection Distance (px), bop_toolkit's pose_error.mspd. K: (3, 3)
camera matrix (skew included); pts, syms as in mssd.)";

constexpr const char* kAddDoc =
    R"(add(R_est, t_est, R_gt, t_gt, pts, *, threads=0) -> float | ndarray

Average Distance of model points (ADD, mm), bop_toolkit's pose_error.add.)";

constexpr const char* kAdiDoc =
    R"(adi(R_est, t_est, R_gt, t_gt, pts, *, threads=0) -> float | ndarray

ADD-S / ADI (mm), bop_toolkit's pose_error.adi: mean over the GT-posed vertices of the
distance to the nearest estimate-posed vertex (exact nearest neighbour).)";

constexpr const char* kReDoc =
    R"(re(R_est, R_gt, *, threads=0) -> float | ndarray

Rotation error in degrees, bop_toolkit's pose_error.re:
arccos(clip((trace(R_est @ inv(R_gt)) - 1) / 2, -1, 1)).)";

constexpr const char* kTeDoc =
    R"(te(t_est, t_gt, *, threads=0) -> float | ndarray

Translation error ||t_gt - t_est|| (mm), bop_toolkit's pose_error.te. t: (3,), (3, 1),
(N, 3) or (N, 3, 1).)";

constexpr const char* kProjDoc =
    R"(proj(R_est, t_est, R_gt, t_gt, K, pts, *, threads=0) -> float | ndarray

Mean 2D distance of the projected vertices (px), bop_toolkit's pose_error.proj.)";

constexpr const char* kVsdDoc =
    R"(vsd(R_est, t_est, R_gt, t_gt, depth, K, dataset, obj_id, delta=None, taus=None,
    normalized_by_diameter=True, *, threads=0) -> ndarray

Visible Surface Discrepancy as the errors stage computes it (bop_toolkit's
pose_error.vsd with the bounding-sphere precheck of eval_calc_errors.py): the model of
obj_id in `dataset` is rendered (Embree) at both poses on the depth image's canvas.
depth: (H, W) test depth in mm (converted to float32 as bop_toolkit's); K: (3, 3);
delta: mm (None: the dataset's VSD delta); taus: None for BOP's 0.05..0.5; the diameter is
the dataset's. Returns (len(taus),) for one pose pair, (N, len(taus)) for N.)";

constexpr const char* kDatasetDoc =
    R"(Dataset(datasets_path, name, split='test', split_type='',
        targets='test_targets_bop19.json', obj_ids=None, *, threads=0)

A BOP dataset loaded once: models_info, models_eval meshes, symmetries, the targets and
every target scene's cameras, GT and GT info, with the checks of `bopeval eval`
(bop_toolkit's dataset table for `name`). datasets_path/name/ is the dataset folder; targets
is a file in it or a path. obj_ids: only these objects (a partial dataset, --obj-ids).)";

constexpr const char* kEvaluateDoc =
    R"(evaluate(dataset, estimates, errors=('vsd', 'mssd', 'mspd'), *, n_top=-1,
         visib_gt_min=-1.0, vsd_delta=None, rotation_tolerance=0.02, threads=0) -> dict

The BOP'19 evaluation of `bopeval eval` on estimates in memory: errors, matching, recalls,
average recalls. estimates: a dict of arrays {'scene_id', 'im_id', 'obj_id', 'score': (N,),
'R': (N, 3, 3) or (N, 9), 't': (N, 3) or (N, 3, 1) in mm, 'time': (N,) s per image,
optional (-1 = unknown)}, or a list of dicts with those keys (bop_toolkit's
inout.load_bop_results). Rows are checked as the results CSV's (finite, R a rotation within
rotation_tolerance, known objects, scenes and images, consistent per-image times):
bopeval.InputError with file 'estimates', line = row + 1 and the field.

Returns the content of the CLI's bopeval_summary.json without 'result_name':
'scores_bop19' (= scores_bop19.json: bop19_average_recall[_vsd|_mssd|_mspd],
bop19_average_time_per_image), 'average_recall' per error type, and 'recalls' per type
({'thresholds', 'taus' (vsd), 'recall' per threshold, 'scores' per threshold with
'obj_recalls' and 'scene_recalls' keyed by id strings, as in the files}).)";

constexpr const char* kBop24Doc =
    R"(bop24(dataset, estimates, *, posedetr=False, max_estimates_per_image=None,
      rotation_tolerance=0.02, threads=0) -> dict

BOP'24 6D detection (`bopeval bop24`): per-image cap (100, 200 for xyzibd), mssd, mssd_mm,
mspd (with posedetr: also ad, ad_mm and pandas means), COCO AP per object, mAP. The
dataset's targets are used as the image list (the object sets come from the GT), as the CLI
does with --targets-filename. estimates as in evaluate. Returns the keys of
scores_bop24.json plus 'obj_map': {setting name: {obj_id: mean AP over the thresholds}} for
objects with GT (the mean_ths column of mAP_<name>.csv).)";

constexpr const char* kPaperDoc =
    R"(paper(dataset, estimates, *, auc='vocap', sym_convention='auto', sym_obj_ids=None,
      instances=False, rotation_tolerance=0.02, threads=0) -> dict

ADD, ADD-S, ADD(-S) recall at 0.1 d and the AUC up to 10 cm (`bopeval paper`) with the
dataset's targets. auc: 'vocap' or 'gdrnpp'; sym_convention: 'auto', 'paper' or 'bop';
sym_obj_ids replaces the convention's list; instances: per-instance errors. Returns the
content of scores_paper*.json.)";

}  // namespace
}  // namespace bopeval

PYBIND11_MODULE(bopeval, m) {
  using namespace bopeval;
  m.doc() = kModuleDoc;
  // The docstrings start with the Python signature (numpy shapes instead of "handle").
  py::options options;
  options.disable_function_signatures();
  m.attr("__version__") = BOPEVAL_VERSION;

  // bopeval.InputError(ValueError): .file, .line, .field.
  static py::handle input_error =
      py::exception<InputError>(m, "InputError", PyExc_ValueError).release();
  input_error.attr("__doc__") =
      "Bad input data: .file (a path, or 'estimates' for rows given in memory), .line (1-based; "
      "0 when the format has no lines) and .field.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      py::object exc = py::reinterpret_borrow<py::object>(input_error)(e.what());
      exc.attr("file") = e.file();
      exc.attr("line") = e.line();
      exc.attr("field") = e.field();
      PyErr_SetObject(input_error.ptr(), exc.ptr());
    } catch (const std::filesystem::filesystem_error& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    }
  });

  m.def(
      "mssd",
      [](py::handle R_est, py::handle t_est, py::handle R_gt, py::handle t_gt, py::handle pts,
         py::handle syms, int threads) {
        const PosePairs pp = ToPosePairs(R_est, t_est, R_gt, t_gt);
        const Points3 p = ToPoints(pts, "pts");
        const std::vector<Pose> s = ToSymmetries(syms);
        return PerPair(pp, threads, [&](const Pose& e, const Pose& g) { return Mssd(e, g, p, s); });
      },
      kMssdDoc, py::arg("R_est"), py::arg("t_est"), py::arg("R_gt"), py::arg("t_gt"),
      py::arg("pts"), py::arg("syms") = py::none(), py::kw_only(), py::arg("threads") = 0);
  m.def(
      "mspd",
      [](py::handle R_est, py::handle t_est, py::handle R_gt, py::handle t_gt, py::handle K,
         py::handle pts, py::handle syms, int threads) {
        const PosePairs pp = ToPosePairs(R_est, t_est, R_gt, t_gt);
        const Eigen::Matrix3d k = ToK(K, "K");
        const Points3 p = ToPoints(pts, "pts");
        const std::vector<Pose> s = ToSymmetries(syms);
        return PerPair(pp, threads,
                       [&](const Pose& e, const Pose& g) { return Mspd(e, g, k, p, s); });
      },
      kMspdDoc, py::arg("R_est"), py::arg("t_est"), py::arg("R_gt"), py::arg("t_gt"), py::arg("K"),
      py::arg("pts"), py::arg("syms") = py::none(), py::kw_only(), py::arg("threads") = 0);
  m.def(
      "add",
      [](py::handle R_est, py::handle t_est, py::handle R_gt, py::handle t_gt, py::handle pts,
         int threads) {
        const PosePairs pp = ToPosePairs(R_est, t_est, R_gt, t_gt);
        const Points3 p = ToPoints(pts, "pts");
        return PerPair(pp, threads, [&](const Pose& e, const Pose& g) { return Add(e, g, p); });
      },
      kAddDoc, py::arg("R_est"), py::arg("t_est"), py::arg("R_gt"), py::arg("t_gt"), py::arg("pts"),
      py::kw_only(), py::arg("threads") = 0);
  m.def(
      "adi",
      [](py::handle R_est, py::handle t_est, py::handle R_gt, py::handle t_gt, py::handle pts,
         int threads) {
        const PosePairs pp = ToPosePairs(R_est, t_est, R_gt, t_gt);
        const Points3 p = ToPoints(pts, "pts");
        return PerPair(pp, threads, [&](const Pose& e, const Pose& g) { return Adi(e, g, p); });
      },
      kAdiDoc, py::arg("R_est"), py::arg("t_est"), py::arg("R_gt"), py::arg("t_gt"), py::arg("pts"),
      py::kw_only(), py::arg("threads") = 0);
  m.def(
      "re",
      [](py::handle R_est, py::handle R_gt, int threads) {
        const PosePairs pp = ToPosePairs(R_est, py::none(), R_gt, py::none(), true, false);
        return PerPair(pp, threads, [&](const Pose& e, const Pose& g) { return Re(e, g); });
      },
      kReDoc, py::arg("R_est"), py::arg("R_gt"), py::kw_only(), py::arg("threads") = 0);
  m.def(
      "te",
      [](py::handle t_est, py::handle t_gt, int threads) {
        const PosePairs pp = ToPosePairs(py::none(), t_est, py::none(), t_gt, false, true);
        return PerPair(pp, threads, [&](const Pose& e, const Pose& g) { return Te(e, g); });
      },
      kTeDoc, py::arg("t_est"), py::arg("t_gt"), py::kw_only(), py::arg("threads") = 0);
  m.def(
      "proj",
      [](py::handle R_est, py::handle t_est, py::handle R_gt, py::handle t_gt, py::handle K,
         py::handle pts, int threads) {
        const PosePairs pp = ToPosePairs(R_est, t_est, R_gt, t_gt);
        const Eigen::Matrix3d k = ToK(K, "K");
        const Points3 p = ToPoints(pts, "pts");
        return PerPair(pp, threads, [&](const Pose& e, const Pose& g) { return Proj(e, g, k, p); });
      },
      kProjDoc, py::arg("R_est"), py::arg("t_est"), py::arg("R_gt"), py::arg("t_gt"), py::arg("K"),
      py::arg("pts"), py::kw_only(), py::arg("threads") = 0);

  py::class_<PyDataset, std::shared_ptr<PyDataset>>(m, "Dataset", kDatasetDoc)
      .def(py::init([](const std::filesystem::path& datasets_path, const std::string& name,
                       const std::string& split, const std::string& split_type,
                       const std::string& targets, std::optional<std::vector<int>> obj_ids,
                       int threads) {
             return std::make_shared<PyDataset>(datasets_path, name, split, split_type, targets,
                                                std::move(obj_ids), threads);
           }),
           py::arg("datasets_path"), py::arg("name"), py::arg("split") = "test",
           py::arg("split_type") = "", py::arg("targets") = "test_targets_bop19.json",
           py::arg("obj_ids") = py::none(), py::kw_only(), py::arg("threads") = 0)
      .def_property_readonly("name", &PyDataset::name, "The dataset name (bop_toolkit's table).")
      .def_property_readonly("split", &PyDataset::split)
      .def_property_readonly("split_type", &PyDataset::split_type)
      .def_property_readonly(
          "obj_ids", [](const PyDataset& d) { return d.data().params.obj_ids; },
          "The dataset's object ids (ascending).")
      .def_property_readonly(
          "vsd_delta",
          [](const PyDataset& d) -> py::object {
            if (d.data().params.vsd_delta) return py::float_(*d.data().params.vsd_delta);
            return py::none();
          },
          "VSD misalignment tolerance (mm) of bop_toolkit's table, or None.")
      .def_property_readonly(
          "image_size",
          [](const PyDataset& d) {
            return py::make_tuple(d.data().params.im_width, d.data().params.im_height);
          },
          "(width, height) of the test images.")
      .def(
          "diameter", [](const PyDataset& d, int obj_id) { return d.Info(obj_id).diameter; },
          "diameter(obj_id) -> float: the model's diameter (mm, models_info.json).",
          py::arg("obj_id"))
      .def(
          "points",
          [](const PyDataset& d, int obj_id) {
            const Points3& v = d.Model(obj_id).vertices;
            py::array_t<double> a({static_cast<py::ssize_t>(v.cols()), py::ssize_t(3)});
            for (Eigen::Index i = 0; i < v.cols(); ++i)
              for (int k = 0; k < 3; ++k) a.mutable_data()[i * 3 + k] = v(k, i);
            return a;
          },
          "points(obj_id) -> ndarray (M, 3): the models_eval vertices (mm), as the errors "
          "stage uses them.",
          py::arg("obj_id"))
      .def(
          "symmetries",
          [](const PyDataset& d, int obj_id) {
            d.Info(obj_id);
            py::list l;
            for (const Pose& s : d.data().symmetries.at(obj_id)) {
              py::dict e;
              e["R"] = Matrix3ToArray(s.R);
              e["t"] = Vector3ToColumn(s.t);
              l.append(e);
            }
            return l;
          },
          "symmetries(obj_id) -> list of {'R': (3, 3), 't': (3, 1)}: the symmetry "
          "transformations the errors stage uses (identity first), for mssd/mspd.",
          py::arg("obj_id"))
      .def_property_readonly(
          "targets",
          [](const PyDataset& d) {
            py::list l;
            for (const SceneTargets& st : d.data().targets)
              for (const ImageTargets& it : st.images)
                for (const Target& t : it.objects) {
                  py::dict e;
                  e["scene_id"] = st.scene_id;
                  e["im_id"] = it.im_id;
                  e["obj_id"] = t.obj_id;
                  e["inst_count"] = t.inst_count;
                  l.append(e);
                }
            return l;
          },
          "The targets: list of {'scene_id', 'im_id', 'obj_id', 'inst_count'} in file order.")
      .def(
          "gt",
          [](const PyDataset& d, int scene_id, int im_id) {
            d.Camera(scene_id, im_id);
            const SceneData& sd = d.Scene(scene_id);
            py::list l;
            const auto& gts = sd.gt.at(im_id);
            const auto& infos = sd.gt_info.at(im_id);
            for (size_t i = 0; i < gts.size(); ++i) {
              py::dict e;
              e["obj_id"] = gts[i].obj_id;
              e["R"] = Matrix3ToArray(gts[i].cam_from_model.R);
              e["t"] = Vector3ToColumn(gts[i].cam_from_model.t);
              e["visib_fract"] = infos[i].visib_fract;
              l.append(e);
            }
            return l;
          },
          "gt(scene_id, im_id) -> list of {'obj_id', 'R': (3, 3), 't': (3, 1), 'visib_fract'} "
          "in gt_id order (a target scene's image).",
          py::arg("scene_id"), py::arg("im_id"))
      .def(
          "K",
          [](const PyDataset& d, int scene_id, int im_id) {
            return Matrix3ToArray(d.Camera(scene_id, im_id).K);
          },
          "K(scene_id, im_id) -> ndarray (3, 3): the image's cam_K.", py::arg("scene_id"),
          py::arg("im_id"))
      .def(
          "depth",
          [](const PyDataset& d, int scene_id, int im_id) {
            const CameraInfo& cam = d.Camera(scene_id, im_id);
            DepthImage img;
            {
              py::gil_scoped_release release;
              img = LoadDepthImage(d.data().paths().Depth(scene_id, im_id), cam.depth_scale,
                                   d.data().params.im_width, d.data().params.im_height);
            }
            py::array_t<double> a({img.height, img.width});
            std::copy(img.data.begin(), img.data.end(), a.mutable_data());
            return a;
          },
          "depth(scene_id, im_id) -> ndarray (H, W): the test depth in mm, as the errors stage "
          "reads it (float32(raw) * float32(depth_scale)).",
          py::arg("scene_id"), py::arg("im_id"));

  py::class_<MrcNetSampler>(m, "MrcNetSampler", kSamplerDoc)
      .def(py::init(&MakeSampler), py::arg("dataset_dir"), py::arg("split") = "train_pbr",
           py::kw_only(), py::arg("obj_ids") = py::none(), py::arg("rotation_bins") = 4608,
           py::arg("input_size") = 64, py::arg("depth_bins") = 200,
           py::arg("depth_range") = std::pair<double, double>(0.2, 5.0),
           py::arg("fov_mode") = "training", py::arg("min_visib_fract") = 0.2,
           py::arg("box_jitter") = 0.04, py::arg("mesh_folder") = "models")
      .def("__len__", &MrcNetSampler::num_instances)
      .def_property_readonly(
          "instances",
          [](const MrcNetSampler& s) {
            const py::ssize_t n = s.num_instances();
            py::array_t<std::int32_t> a({n, py::ssize_t(4)});
            for (py::ssize_t i = 0; i < n; ++i) {
              const MrcNetInstanceRef& r = s.instance(static_cast<int>(i));
              std::int32_t* row = a.mutable_data() + i * 4;
              row[0] = r.scene_id;
              row[1] = r.im_id;
              row[2] = r.gt_id;
              row[3] = r.obj_index;
            }
            return a;
          },
          "int32 (N, 4): scene_id, im_id, gt_id, obj_index of every instance.")
      .def_property_readonly(
          "obj_ids", [](const MrcNetSampler& s) { return s.obj_ids(); },
          "The objects in decoder order (obj_index = position).")
      .def_property_readonly(
          "meta", [](const MrcNetSampler& s) { return ToPython(s.Meta()); },
          "What samples.json holds (format, version, split, input_size, xy_cells, depth_bins, "
          "depth_range, num_rotation_bins, fov_mode, obj_ids, min_visib_fract, box_jitter, "
          "num_instances, num_images), without the seed.")
      .def(
          "sample",
          [](const MrcNetSampler& s, int i, std::uint64_t seed) {
            MrcNetSample out;
            {
              py::gil_scoped_release release;
              out = s.Make(i, seed);
            }
            return SampleToDict(s, out);
          },
          kSampleDoc, py::arg("i"), py::arg("seed") = 1)
      .def("__repr__", [](const MrcNetSampler& s) {
        return "<bopeval.MrcNetSampler " + s.options().dataset_dir.string() + " " +
               s.options().split + ": " + std::to_string(s.num_instances()) + " instances, K " +
               std::to_string(s.num_rotation_bins()) + ", S " +
               std::to_string(s.options().input_size) + ">";
      });

  m.def(
      "vsd",
      [](py::handle R_est, py::handle t_est, py::handle R_gt, py::handle t_gt, py::handle depth,
         py::handle K, PyDataset& dataset, int obj_id, std::optional<double> delta,
         std::optional<std::vector<double>> taus, bool normalized_by_diameter, int threads) {
        const PosePairs pp = ToPosePairs(R_est, t_est, R_gt, t_gt);
        const Array dep = ToArray(depth, "depth");
        if (dep.ndim() != 2 || dep.shape(0) < 1 || dep.shape(1) < 1)
          Fail("depth: expected shape (H, W), got " + ShapeText(dep));
        CheckFinite(dep, "depth");
        const Eigen::Matrix3d k = ToK(K, "K");
        const double diameter = dataset.Info(obj_id).diameter;
        if (!delta) delta = dataset.data().params.vsd_delta;
        if (!delta) Fail("delta: dataset '" + dataset.name() + "' has no VSD delta; give one");
        if (!(std::isfinite(*delta) && *delta > 0))
          Fail("delta: " + std::to_string(*delta) + " mm is not a finite value > 0");
        const std::vector<double> ts = taus ? *taus : ErrorsOptions{}.vsd_taus;
        if (ts.empty()) Fail("taus: empty");
        for (double tau : ts)
          if (!(std::isfinite(tau) && tau > 0))
            Fail("taus: " + std::to_string(tau) + " is not > 0");
        DepthImage img;
        img.height = static_cast<int>(dep.shape(0));
        img.width = static_cast<int>(dep.shape(1));
        img.data.assign(dep.data(), dep.data() + dep.size());  // float32, as bop_toolkit's
        std::vector<std::vector<double>> out(pp.n);
        RunReleased(threads, [&] {
          const Renderer& renderer = dataset.renderer();
          // One GT render per distinct GT pose, as the errors stage renders each GT once.
          std::vector<DepthPatch> gt_renders(pp.gt.poses.size());
          tbb::parallel_for(size_t(0), gt_renders.size(), [&](size_t i) {
            gt_renders[i] =
                RenderGtForVsd(renderer, obj_id, pp.gt.poses[i], k, img.width, img.height);
          });
          tbb::parallel_for(size_t(0), pp.n, [&](size_t i) {
            out[i] = ComputeVsdErrors(renderer, obj_id, diameter, pp.Est(i), pp.Gt(i),
                                      gt_renders[pp.gt.single ? 0 : i], k, img, *delta, ts,
                                      normalized_by_diameter);
          });
        });
        const py::ssize_t nt = static_cast<py::ssize_t>(ts.size());
        py::array_t<double> a = pp.single
                                    ? py::array_t<double>(nt)
                                    : py::array_t<double>({static_cast<py::ssize_t>(pp.n), nt});
        for (size_t i = 0; i < pp.n; ++i)
          std::copy(out[i].begin(), out[i].end(), a.mutable_data() + i * ts.size());
        return a;
      },
      kVsdDoc, py::arg("R_est"), py::arg("t_est"), py::arg("R_gt"), py::arg("t_gt"),
      py::arg("depth"), py::arg("K"), py::arg("dataset"), py::arg("obj_id"),
      py::arg("delta") = py::none(), py::arg("taus") = py::none(),
      py::arg("normalized_by_diameter") = true, py::kw_only(), py::arg("threads") = 0);

  m.def(
      "evaluate",
      [](PyDataset& dataset, py::handle estimates, py::handle errors, int n_top,
         double visib_gt_min, std::optional<double> vsd_delta, double rotation_tolerance,
         int threads) {
        EvalOptions o;
        o.input = dataset.options();
        o.errors = ToErrorTypes(errors);
        o.n_top = n_top;
        o.visib_gt_min = visib_gt_min;
        o.vsd_delta = vsd_delta;
        o.quiet = true;
        o.write_matches = false;
        CheckThreads(threads);
        o.Check();
        const ResultsData results = ToResults(estimates, dataset.data(), rotation_tolerance);
        EvalSummary s;
        RunReleased(threads, [&] { s = EvaluateBop19(dataset.data(), results, o, nullptr); });
        Json j = s.SummaryJson();
        j.erase("result_name");
        return ToPython(j);
      },
      kEvaluateDoc, py::arg("dataset"), py::arg("estimates"),
      py::arg("errors") = std::vector<std::string>{"vsd", "mssd", "mspd"}, py::kw_only(),
      py::arg("n_top") = -1, py::arg("visib_gt_min") = -1.0, py::arg("vsd_delta") = py::none(),
      py::arg("rotation_tolerance") = kRotationTolerance, py::arg("threads") = 0);

  m.def(
      "bop24",
      [](PyDataset& dataset, py::handle estimates, bool posedetr,
         std::optional<int> max_estimates_per_image, double rotation_tolerance, int threads) {
        Bop24Options o;
        o.input = dataset.options();
        o.errors = posedetr ? Bop24PoseDetrErrors() : Bop24DefaultErrors();
        o.means = posedetr ? Bop24Means::kPandas : Bop24Means::kNumpy;
        o.max_estimates_per_image = max_estimates_per_image;
        o.write_matches = false;
        o.quiet = true;
        CheckThreads(threads);
        const DatasetData* data = nullptr;
        {
          py::gil_scoped_release release;
          data = &dataset.detection_data();
        }
        const ResultsData all = ToResults(estimates, *data, rotation_tolerance);
        Bop24Summary s;
        RunReleased(threads, [&] { s = EvaluateBop24(*data, all, o, nullptr); });
        py::dict out = ToPython(s.Bop24Json());
        py::dict obj_map;
        for (const Bop24TypeScores& t : s.types) {
          py::dict per;
          for (const auto& [obj_id, v] : t.obj_map) per[py::int_(obj_id)] = v;
          obj_map[py::str(t.spec.Name())] = per;
        }
        out["obj_map"] = obj_map;
        return out;
      },
      kBop24Doc, py::arg("dataset"), py::arg("estimates"), py::kw_only(),
      py::arg("posedetr") = false, py::arg("max_estimates_per_image") = py::none(),
      py::arg("rotation_tolerance") = kRotationTolerance, py::arg("threads") = 0);

  m.def(
      "paper",
      [](PyDataset& dataset, py::handle estimates, const std::string& auc,
         const std::string& sym_convention, std::optional<std::vector<int>> sym_obj_ids,
         bool instances, double rotation_tolerance, int threads) {
        PaperOptions o;
        o.input = dataset.options();
        o.auc = ParseAucVariant(auc);
        o.sym_convention = ParseSymConvention(sym_convention);
        o.symmetric_obj_ids = std::move(sym_obj_ids);
        o.write_instances = instances;
        o.quiet = true;
        CheckThreads(threads);
        ResolveSymmetricObjIds(dataset.data().params, o);  // fails before the errors
        const ResultsData results = ToResults(estimates, dataset.data(), rotation_tolerance);
        PaperSummary s;
        RunReleased(threads, [&] { s = ComputePaperMetrics(dataset.data(), results, o); });
        return ToPython(s.ToJson());
      },
      kPaperDoc, py::arg("dataset"), py::arg("estimates"), py::kw_only(), py::arg("auc") = "vocap",
      py::arg("sym_convention") = "auto", py::arg("sym_obj_ids") = py::none(),
      py::arg("instances") = false, py::arg("rotation_tolerance") = kRotationTolerance,
      py::arg("threads") = 0);
}
