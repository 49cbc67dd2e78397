#include "test_util.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "dataset/json_io.h"
#include "dataset/results_csv.h"
#include "eval/bop19.h"

namespace bopeval::testing {
namespace {

namespace fs = std::filesystem;

fs::path CacheRoot() {
  static const fs::path root = [] {
    const fs::path exe = fs::read_symlink("/proc/self/exe");
    const auto stamp = fs::last_write_time(exe).time_since_epoch().count();
    return fs::path(BOPEVAL_REPORTS_TEST_CACHE) /
           fmt::format("fixture_{}_{}", stamp, fs::file_size(exe));
  }();
  return root;
}

// flock()ed for the lifetime of the object.
class FileLock {
 public:
  explicit FileLock(const fs::path& path) : fd_(open(path.c_str(), O_CREAT | O_RDWR, 0644)) {
    if (fd_ >= 0) flock(fd_, LOCK_EX);
  }
  ~FileLock() {
    if (fd_ >= 0) {
      flock(fd_, LOCK_UN);
      close(fd_);
    }
  }
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  int fd_;
};

// Removed at exit (test_support::TempDir).
const fs::path& ProcessRoot() {
  static const test_support::TempDir d("reports_test");
  return d.path();
}

void BuildEvals(const fs::path& dir) {
  const fs::path datasets = GoldenDatasets();
  // The noisy method: every pose rotated about a random axis by 6 deg and moved by 15 mm.
  std::vector<Estimate> ests = LoadResultsCsv(datasets / "results/synth_icmi-test.csv");
  std::mt19937 rng(12345);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (Estimate& e : ests) {
    const Eigen::Vector3d axis(n01(rng), n01(rng), n01(rng));
    const Eigen::Vector3d shift(n01(rng), n01(rng), n01(rng));
    e.cam_from_model.R =
        Eigen::AngleAxisd(6.0 * M_PI / 180.0, axis.normalized()).toRotationMatrix() *
        e.cam_from_model.R;
    e.cam_from_model.t += 15.0 * shift.normalized();
  }
  WriteFileAtomic(dir / "noisy_icmi-test.csv", ResultsCsvText(ests));
  EvalOptions opt;
  opt.input.datasets_path = datasets;
  opt.out_dir = dir / "eval";
  opt.errors = {ErrorType::kVsd, ErrorType::kMssd, ErrorType::kMspd, ErrorType::kAd};
  opt.quiet = true;
  RunEval(datasets / "results/synth_icmi-test.csv", opt);
  RunEval(dir / "noisy_icmi-test.csv", opt);
}

}  // namespace

fs::path GoldenDatasets() { return fs::path(BOPEVAL_TEST_DATA) / "golden/dev"; }

fs::path Cached(const std::string& name, const std::function<void(const fs::path&)>& build) {
  fs::create_directories(BOPEVAL_REPORTS_TEST_CACHE);
  FileLock lock(fs::path(BOPEVAL_REPORTS_TEST_CACHE) / "lock");
  // Outputs of older builds of the test binary go.
  for (const auto& e : fs::directory_iterator(BOPEVAL_REPORTS_TEST_CACHE))
    if (e.is_directory() && e.path().filename().string().rfind("fixture_", 0) == 0 &&
        e.path() != CacheRoot())
      fs::remove_all(e.path());
  const fs::path dir = CacheRoot() / name;
  if (!fs::exists(dir / ".done")) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    build(dir);
    WriteFileAtomic(dir / ".done", "");
  }
  return dir;
}

const EvalFixture& Fixture() {
  static const EvalFixture f = [] {
    EvalFixture x;
    const fs::path dir = Cached("evals", BuildEvals);
    x.datasets_path = GoldenDatasets();
    x.synth_csv = x.datasets_path / "results/synth_icmi-test.csv";
    x.noisy_csv = dir / "noisy_icmi-test.csv";
    x.synth_dir = dir / "eval/synth_icmi-test";
    x.noisy_dir = dir / "eval/noisy_icmi-test";
    return x;
  }();
  return f;
}

fs::path FreshDir(const std::string& name) {
  const fs::path d = ProcessRoot() / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

}  // namespace bopeval::testing
