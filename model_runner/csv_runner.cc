#include "model_runner/csv_runner.h"

#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <set>

#include "core/input_error.h"
#include "model_runner/runner_options.h"

namespace bopeval {

void CsvRunner::LoadCsv(const std::filesystem::path& csv, const RunnerConfig& config) {
  const std::string file = csv.string();
  const std::vector<Estimate> ests = LoadResultsCsv(csv);
  CheckTimings(ests, file);
  std::set<std::pair<int, int>> images;
  for (const Detection& d : config.detections) images.insert({d.scene_id, d.im_id});
  rows_.clear();
  dropped_rows_ = 0;
  for (const Estimate& e : ests) {
    if (!config.dataset_obj_ids.empty() &&
        std::find(config.dataset_obj_ids.begin(), config.dataset_obj_ids.end(), e.obj_id) ==
            config.dataset_obj_ids.end())
      throw InputError(file, e.line, "obj_id",
                       fmt::format("object {} is not in dataset {}", e.obj_id, config.dataset));
    if (!config.detections.empty() && !images.count({e.scene_id, e.im_id})) {
      ++dropped_rows_;
      continue;
    }
    rows_[{e.scene_id, e.im_id}].push_back(e);
  }
}

void CsvRunner::Configure(const RunnerConfig& config) {
  CheckRunnerOptionKeys("csv", config.options, {});
  if (config.model.empty())
    throw std::invalid_argument("runner csv: --model FILE.csv (the predictions) is required");
  LoadCsv(config.model, config);
}

ImageResult CsvRunner::Run(const ImageRequest& request) {
  ImageResult r;
  auto it = rows_.find({request.scene_id, request.im_id});
  r.time_s = 0.0;  // no rows: the time is never written
  if (it == rows_.end()) return r;
  r.estimates = it->second;
  r.time_s = it->second.front().time;  // < 0 (unknown) stays unknown
  return r;
}

namespace {

std::string ShellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// One pass over the template: a value is never scanned again, so a path holding "{model}"
// stays that path and cannot pull another (unquoted) value into the command.
std::string Substitute(const std::string& cmd, const std::map<std::string, std::string>& values) {
  std::string out;
  for (size_t p = 0; p < cmd.size();) {
    if (cmd[p] == '{') {
      const size_t close = cmd.find('}', p);
      if (close != std::string::npos) {
        auto it = values.find(cmd.substr(p + 1, close - p - 1));
        if (it != values.end()) {
          out += it->second;
          p = close + 1;
          continue;
        }
      }
    }
    out += cmd[p++];
  }
  return out;
}

}  // namespace

void CommandRunner::CheckConfig(const RunnerConfig& config) {
  CheckRunnerOptionKeys("command", config.options, {"command", "out"});
  auto it = config.options.find("command");
  if (it == config.options.end() || it->second.empty())
    throw std::invalid_argument(
        "runner command: --option command='PROGRAM ARGS' is required (placeholders "
        "{detections} {datasets_path} {dataset} {model} {out} {tta})");
}

void CommandRunner::Configure(const RunnerConfig& config) {
  CheckConfig(config);
  const auto it = config.options.find("command");
  // Without "out", the CSV goes into a fresh private folder (mkdtemp, mode 0700) under the
  // temp directory, removed with everything in it on every exit path.
  struct RemoveTemp {
    std::filesystem::path dir;
    ~RemoveTemp() {
      std::error_code e;
      if (!dir.empty()) std::filesystem::remove_all(dir, e);
    }
  } temp;
  std::filesystem::path out;
  if (auto o = config.options.find("out"); o != config.options.end()) {
    out = o->second;
    std::error_code ec;
    std::filesystem::remove(out, ec);
  } else {
    std::string tmpl = (std::filesystem::temp_directory_path() / "bopeval-command-XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr)
      throw std::filesystem::filesystem_error("cannot create a temporary folder", tmpl,
                                              std::error_code(errno, std::generic_category()));
    temp.dir = tmpl;
    out = temp.dir / fmt::format("command_{}-test.csv", config.dataset);
  }
  const std::string cmd =
      Substitute(it->second, {{"detections", ShellQuote(config.detections_file)},
                              {"datasets_path", ShellQuote(config.datasets_path)},
                              {"dataset", ShellQuote(config.dataset)},
                              {"model", ShellQuote(config.model)},
                              {"out", ShellQuote(out)},
                              {"tta", config.tta ? "on" : "off"}});
  const int status = std::system(cmd.c_str());
  if (status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw InputError(out.string(), 0, "command",
                     fmt::format("runner command failed (status {}): {}",
                                 status == -1 ? -1 : WEXITSTATUS(status), cmd));
  if (!std::filesystem::exists(out))
    throw InputError(out.string(), 0, "command",
                     "the command exited 0 but did not write its CSV: " + cmd);
  LoadCsv(out, config);
}

}  // namespace bopeval
