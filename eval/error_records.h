// Per-estimate error records and bop_toolkit's errors_<scene>.json files.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "eval/error_type.h"

namespace bopeval {

struct GtError {
  int gt_id = 0;
  std::vector<double> values;  // 1 value (mssd, ...), 2 (rete), or one per tau (vsd)
  double visib_fract = 0.0;
};

struct ErrorRecord {
  int scene_id = 0;
  int im_id = 0;
  int obj_id = 0;
  int est_id = 0;
  double score = 0.0;
  std::vector<GtError> errors;  // ascending gt_id
};

// Records of one scene, in processing order.
using SceneErrors = std::vector<ErrorRecord>;
// scene_id -> records; iteration order follows `scene_order` where given.
struct ErrorSet {
  ErrorType type = ErrorType::kMssd;
  int n_top = -1;
  std::vector<int> scene_order;
  std::map<int, SceneErrors> scenes;
};

// The text of errors_<scene>.json.
std::string ErrorFileText(const SceneErrors& records);

// A file of an output tree, written only once everything has been computed.
struct OutputFile {
  std::filesystem::path path;
  std::string text;
};
// Writes each file atomically (see WriteFileAtomic).
void WriteOutputFiles(const std::vector<OutputFile>& files);

// Throws InputError when a folder on the way from `root` to `path` (below root; root itself
// and path's last component are not looked at) is a symbolic link: outputs are never written
// through a link inside the output folder (it could lead anywhere). A path not below root is
// not checked.
void RefuseLinkedFolders(const std::filesystem::path& root, const std::filesystem::path& path);

// The output files of a run, written to disk as they are computed — into a staging folder
// `<root>/.bopeval-staging-<host>-<pid>-<time>` — and moved to their paths (each by one
// rename, so atomically) only by Commit(): memory holds one file's text at a time however many
// files a run writes, and a run that fails before Commit() leaves nothing behind (the destructor
// removes the staging folder, and `root` too when it made it and it is empty). Every path
// must lie on root's file system (under root, in practice).
class StagedOutput {
 public:
  explicit StagedOutput(std::filesystem::path root);
  ~StagedOutput();
  StagedOutput(const StagedOutput&) = delete;
  StagedOutput& operator=(const StagedOutput&) = delete;
  void Add(const std::filesystem::path& path, const std::string& text);
  void Add(const std::vector<OutputFile>& files);
  void Add(const OutputFile& file) { Add(file.path, file.text); }
  // Reserves n consecutive places in the order of the files (the first one's index is
  // returned) for AddAt, which threads may call at once for distinct indices: a parallel stage
  // writes its files as they are made and they still keep a fixed order.
  size_t Reserve(size_t n);
  void AddAt(size_t index, const std::filesystem::path& path, const std::string& text);
  // Moves every staged file into place, in the order added (a later file of the same path
  // wins), and removes the staging folder. First, before any file moves, refuses a symbolic
  // link to a folder on the way to any of them (RefuseLinkedFolders).
  void Commit();

 private:
  void Cleanup() noexcept;
  void MakeStaging();
  std::filesystem::path root_, staging_;
  bool made_root_ = false;
  std::vector<std::filesystem::path> paths_;
};

// bop_toolkit's error folders of a type under result_dir: one, or for VSD one
// per tau (error=vsd_ntop=.._delta=.._tau=..).
std::vector<std::filesystem::path> ErrorFolderPaths(const std::filesystem::path& result_dir,
                                                    ErrorType type, int n_top,
                                                    const std::vector<double>& vsd_taus = {},
                                                    double vsd_delta = 0);

// One error folder: its path and the records with one value per GT.
struct ErrorFolder {
  std::filesystem::path dir;
  ErrorSet set;
};
// Splits a set into its folders (a VSD set holds one value per tau per GT).
std::vector<ErrorFolder> SplitErrorFolders(const ErrorSet& set,
                                           const std::filesystem::path& result_dir,
                                           const std::vector<double>& vsd_taus = {},
                                           double vsd_delta = 0);
// Folder `index` of SplitErrorFolders alone (one folder's copy of the records at a time).
ErrorFolder ErrorFolderOf(const ErrorSet& set, const std::filesystem::path& result_dir,
                          size_t index, const std::vector<double>& vsd_taus = {},
                          double vsd_delta = 0);
// The errors_<scene>.json files of a folder, one per scene of set.scene_order.
std::vector<OutputFile> ErrorFolderFiles(const ErrorFolder& folder);

// Reads an errors_<scene>.json (ours or bop_toolkit's).
SceneErrors LoadErrorFile(const std::filesystem::path& path);

}  // namespace bopeval
