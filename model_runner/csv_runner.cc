#include "model_runner/csv_runner.h"

#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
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

const char* const kPlaceholders[] = {"detections", "datasets_path", "dataset",
                                     "model",      "out",           "tta"};

// The placeholder "{name}" starting at text[p], or "".
std::string PlaceholderAt(const std::string& text, size_t p) {
  if (text[p] != '{') return "";
  for (const char* name : kPlaceholders) {
    const std::string ph = std::string("{") + name + "}";
    if (text.compare(p, ph.size(), ph) == 0) return name;
  }
  return "";
}

// One word of the template: its pieces, each literal (quoted) or open to substitution.
struct Piece {
  std::string text;
  bool quoted = false;
};
using Word = std::vector<Piece>;

std::invalid_argument TemplateError(const std::string& what) {
  return std::invalid_argument("runner command: option command: " + what +
                               " (the program runs without a shell: PROGRAM ARGS with "
                               "placeholders as arguments; shell features through "
                               "sh -c 'SCRIPT \"$1\"' sh {detections})");
}

// Splits the template into words once, as a shell would split a simple command: blanks
// separate words, '...' quotes literally, "..." quotes with \" \\ \$ \` escapes, a backslash
// escapes the next character. There is no expansion, and the shell's operators (; & | < > ( )
// $ `) are refused outside quotes, as is a placeholder inside quotes (quoting is never needed:
// a value is always one argument).
std::vector<Word> SplitTemplate(const std::string& t) {
  std::vector<Word> words;
  Word word;
  bool in_word = false;
  auto add = [&](char c, bool quoted) {
    if (word.empty() || word.back().quoted != quoted) word.push_back({"", quoted});
    word.back().text += c;
    in_word = true;
  };
  for (size_t p = 0; p < t.size(); ++p) {
    const char c = t[p];
    if (c == ' ' || c == '\t' || c == '\n') {
      if (in_word) words.push_back(std::move(word));
      word.clear();
      in_word = false;
    } else if (c == '\'' || c == '"') {
      const size_t start = p;
      in_word = true;
      for (++p; p < t.size() && t[p] != c; ++p) {
        if (c == '"' && t[p] == '\\' && p + 1 < t.size() &&
            std::string("\"\\$`").find(t[p + 1]) != std::string::npos)
          ++p;
        else if (c == '"' && (t[p] == '$' || t[p] == '`'))
          throw TemplateError(
              fmt::format("'{}' inside \"...\" (no expansion without a shell)", t[p]));
        if (!PlaceholderAt(t, p).empty())
          throw TemplateError(fmt::format("placeholder {{{}}} inside quotes", PlaceholderAt(t, p)));
        add(t[p], true);
      }
      if (p >= t.size()) throw TemplateError(fmt::format("unterminated quote at {}", start));
      if (word.empty()) word.push_back({"", true});  // '' is an empty argument
    } else if (c == '\\') {
      if (p + 1 >= t.size()) throw TemplateError("a trailing backslash");
      add(t[++p], true);
    } else if (std::string(";&|<>()$`").find(c) != std::string::npos) {
      throw TemplateError(fmt::format("shell operator '{}'", c));
    } else {
      add(c, false);
    }
  }
  if (in_word) words.push_back(std::move(word));
  return words;
}

// The arguments: the template's words with the placeholders of their unquoted pieces replaced,
// in one pass (a value is never scanned again: a path holding "{model}" stays that path).
std::vector<std::string> CommandArgs(const std::vector<Word>& words,
                                     const std::map<std::string, std::string>& values) {
  std::vector<std::string> args;
  for (const Word& w : words) {
    std::string a;
    for (const Piece& piece : w) {
      if (piece.quoted) {
        a += piece.text;
        continue;
      }
      for (size_t p = 0; p < piece.text.size();) {
        const std::string name = PlaceholderAt(piece.text, p);
        if (!name.empty()) {
          a += values.at(name);
          p += name.size() + 2;
        } else {
          a += piece.text[p++];
        }
      }
    }
    args.push_back(std::move(a));
  }
  return args;
}

// The arguments for messages: each in single quotes where it holds more than [A-Za-z0-9_./=,:+-].
std::string ShowArgs(const std::vector<std::string>& args) {
  std::string out;
  for (const std::string& a : args) {
    if (!out.empty()) out += ' ';
    const bool plain = !a.empty() && a.find_first_not_of(
                                         "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmn"
                                         "opqrstuvwxyz0123456789_./=,:+-") == std::string::npos;
    if (plain) {
      out += a;
      continue;
    }
    out += '\'';
    for (char c : a) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    out += '\'';
  }
  return out;
}

// Runs args[0] (searched in $PATH) with the arguments, no shell; its exit status, or 127 when
// it cannot be started (*error: why).
int RunProgram(const std::vector<std::string>& args, std::string* error) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = ::posix_spawnp(&pid, argv[0], nullptr, nullptr, argv.data(), environ);
  if (rc != 0) {
    *error = std::strerror(rc);
    return 127;
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) {
      *error = std::strerror(errno);
      return 127;
    }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  *error = fmt::format("killed by signal {}", WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

}  // namespace

void CommandRunner::CheckConfig(const RunnerConfig& config) {
  CheckRunnerOptionKeys("command", config.options, {"command", "out"});
  auto it = config.options.find("command");
  if (it == config.options.end() || it->second.empty())
    throw std::invalid_argument(
        "runner command: --option command='PROGRAM ARGS' is required (placeholders "
        "{detections} {datasets_path} {dataset} {model} {out} {tta})");
  if (SplitTemplate(it->second).empty())
    throw std::invalid_argument("runner command: option command: no program");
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
    for (const auto& [what, input] :
         {std::pair<const char*, std::filesystem::path>{"--detections", config.detections_file},
          {"--model", config.model}})
      if (!input.empty() && std::filesystem::exists(out, ec) &&
          std::filesystem::equivalent(out, input, ec))
        throw std::invalid_argument(fmt::format(
            "runner command: option out '{}' is the {} file (an input it would replace)",
            out.string(), what));
    std::filesystem::remove(out, ec);
  } else {
    std::string tmpl = (std::filesystem::temp_directory_path() / "bopeval-command-XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr)
      throw std::filesystem::filesystem_error("cannot create a temporary folder", tmpl,
                                              std::error_code(errno, std::generic_category()));
    temp.dir = tmpl;
    out = temp.dir / fmt::format("command_{}-test.csv", config.dataset);
  }
  const std::vector<std::string> args =
      CommandArgs(SplitTemplate(it->second), {{"detections", config.detections_file.string()},
                                              {"datasets_path", config.datasets_path.string()},
                                              {"dataset", config.dataset},
                                              {"model", config.model.string()},
                                              {"out", out.string()},
                                              {"tta", config.tta ? "on" : "off"}});
  const std::string cmd = ShowArgs(args);
  std::string why;
  const int status = RunProgram(args, &why);
  if (status != 0)
    throw InputError(out.string(), 0, "command",
                     fmt::format("runner command failed (status {}{}): {}", status,
                                 why.empty() ? "" : ", " + why, cmd));
  if (!std::filesystem::exists(out))
    throw InputError(out.string(), 0, "command",
                     "the command exited 0 but did not write its CSV: " + cmd);
  LoadCsv(out, config);
}

}  // namespace bopeval
