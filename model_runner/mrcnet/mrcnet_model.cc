#include "model_runner/mrcnet/mrcnet_model.h"

#include <fmt/format.h>

#include <algorithm>
#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>

#include "core/input_error.h"
#include "dataset/json_io.h"
#ifdef BOPEVAL_HAVE_TORCH
#include "model_runner/mrcnet/torch_backend.h"
#endif

namespace bopeval {

bool MrcNetModelInfo::HasBatch(int n) const {
  return std::find(batch_sizes.begin(), batch_sizes.end(), n) != batch_sizes.end();
}

MrcNetModelInfo LoadMrcNetModelInfo(const std::filesystem::path& dir) {
  MrcNetModelInfo m;
  m.dir = dir;
  m.json_path = dir / "model.json";
  const std::string file = m.json_path.string();
  if (!std::filesystem::is_directory(dir))
    throw InputError(dir.string(), 0, "", "MRC-Net model folder does not exist");
  const Json j = LoadJsonFile(m.json_path);
  auto str = [&](const char* key) {
    const Json& v = JsonMember(j, key, file, "");
    if (!v.is_string()) throw InputError(file, 0, key, "expected a string, got " + v.dump());
    return v.get<std::string>();
  };
  if (str("format") != "bopeval-mrcnet")
    throw InputError(file, 0, "format", "expected \"bopeval-mrcnet\"");
  if (JsonInt(JsonMember(j, "version", file, ""), file, "version") != 1)
    throw InputError(file, 0, "version", "unsupported version (this bopeval reads 1)");
  m.dataset = str("dataset");
  m.layout = str("layout");
  if (m.layout != "split" && m.layout != "monolithic")
    throw InputError(file, 0, "layout", "expected \"split\" or \"monolithic\", got " + m.layout);
  m.num_rotation_bins =
      JsonInt(JsonMember(j, "num_rotation_bins", file, ""), file, "num_rotation_bins");
  m.input_size = JsonInt(JsonMember(j, "input_size", file, ""), file, "input_size");
  if (m.input_size < 32 || m.input_size % 32 != 0)
    throw InputError(file, 0, "input_size",
                     fmt::format("must be a positive multiple of 32 (official: {})", kMrcCropSize));
  m.depth_bins = JsonInt(JsonMember(j, "depth_bins", file, ""), file, "depth_bins");
  m.xy_cells = JsonInt(JsonMember(j, "xy_cells", file, ""), file, "xy_cells");
  if (m.depth_bins <= 0) throw InputError(file, 0, "depth_bins", "must be > 0");
  if (m.xy_cells != m.input_size / 4)
    throw InputError(
        file, 0, "xy_cells",
        fmt::format("must be input_size / 4 = {} (official: {})", m.input_size / 4, kMrcXyCells));
  const Json& dr = JsonMember(j, "depth_range", file, "");
  if (!dr.is_array() || dr.size() != 2)
    throw InputError(file, 0, "depth_range", "expected [near, far]");
  m.depth_range.near = JsonNumber(dr[0], file, "depth_range[0]");
  m.depth_range.far = JsonNumber(dr[1], file, "depth_range[1]");
  if (!(m.depth_range.far > m.depth_range.near))
    throw InputError(file, 0, "depth_range", "far must be > near");
  const Json& bs = JsonMember(j, "batch_sizes", file, "");
  if (!bs.is_array() || bs.empty()) throw InputError(file, 0, "batch_sizes", "expected a list");
  for (size_t i = 0; i < bs.size(); ++i)
    m.batch_sizes.push_back(JsonInt(bs[i], file, fmt::format("batch_sizes[{}]", i)));
  if (j.contains("fov_mode")) {
    const std::string f = str("fov_mode");
    if (f == "official")
      m.fov_mode = FovMode::kOfficial;
    else if (f == "training")
      m.fov_mode = FovMode::kTraining;
    else
      throw InputError(file, 0, "fov_mode", "expected \"official\" or \"training\"");
  }
  if (j.contains("persp_correction")) {
    const Json& v = j["persp_correction"];
    if (!v.is_boolean())
      throw InputError(file, 0, "persp_correction", "expected true or false, got " + v.dump());
    m.persp_correction = v.get<bool>();
  }
  if (j.contains("mesh_folder")) m.mesh_folder = str("mesh_folder");
  const Json& objs = JsonMember(j, "objects", file, "");
  if (!objs.is_array() || objs.empty())
    throw InputError(file, 0, "objects", "expected a non-empty list");
  for (size_t i = 0; i < objs.size(); ++i) {
    const std::string ctx = fmt::format("objects[{}]", i);
    const int obj = JsonInt(JsonMember(objs[i], "obj_id", file, ctx), file, ctx + ".obj_id");
    const int idx =
        JsonInt(JsonMember(objs[i], "decoder_index", file, ctx), file, ctx + ".decoder_index");
    m.decoder_index[obj] = idx;
  }
  if (j.contains("torchscript")) {
    const Json& ts = j["torchscript"];
    if (!ts.is_array()) throw InputError(file, 0, "torchscript", "expected a list of file names");
    for (size_t i = 0; i < ts.size(); ++i) {
      if (!ts[i].is_string())
        throw InputError(file, 0, fmt::format("torchscript[{}]", i), "expected a string");
      m.torchscript_files.push_back(ts[i].get<std::string>());
    }
  }
  // K must be a HEALPix x Hopf grid size: checked by the caller (So3Grid::NsideForBins).
  return m;
}

struct Stage1Output::Blobs {
  cv::Mat x4, x8, x16;
};

MrcNetBackend ParseMrcNetBackend(const std::string& name) {
  if (name == "opencv") return MrcNetBackend::kOpenCv;
  if (name == "torch") return MrcNetBackend::kTorch;
  throw InputError("", 0, "backend", "expected opencv or torch, got " + name);
}

bool MrcNetTorchBackendAvailable() {
#ifdef BOPEVAL_HAVE_TORCH
  return true;
#else
  return false;
#endif
}

struct MrcNetNetworks::Impl {
  int threads = 0;
  MrcNetBackend backend = MrcNetBackend::kOpenCv;
  std::map<std::string, cv::dnn::Net> nets;  // by file name
#ifdef BOPEVAL_HAVE_TORCH
  std::map<std::string, std::unique_ptr<TorchNet>> torch_nets;  // by file name

  TorchNet& GetTorch(const std::filesystem::path& onnx_path) {
    std::filesystem::path path = onnx_path;
    path.replace_extension(".pt");
    const std::string key = path.filename().string();
    auto it = torch_nets.find(key);
    if (it != torch_nets.end()) return *it->second;
    return *torch_nets.emplace(key, std::make_unique<TorchNet>(path)).first->second;
  }
#endif

  // Loads the graph of onnx_path (its .pt twin with the torch backend).
  void Load(const std::filesystem::path& onnx_path) {
#ifdef BOPEVAL_HAVE_TORCH
    if (backend == MrcNetBackend::kTorch) {
      GetTorch(onnx_path);
      return;
    }
#endif
    Get(onnx_path);
  }

  std::vector<cv::Mat> Run(const std::filesystem::path& onnx_path,
                           const std::vector<std::pair<std::string, cv::Mat>>& inputs,
                           const std::vector<std::string>& outputs);

  cv::dnn::Net& Get(const std::filesystem::path& path) {
    const std::string key = path.filename().string();
    auto it = nets.find(key);
    if (it != nets.end()) return it->second;
    if (!std::filesystem::exists(path))
      throw InputError(path.string(), 0, "", "ONNX file missing (export it with export_mrcnet.py)");
    cv::dnn::Net net;
    try {
      net = cv::dnn::readNetFromONNX(path.string());
    } catch (const cv::Exception& e) {
      throw InputError(path.string(), 0, "",
                       fmt::format("not a readable ONNX network: {}", e.what()));
    }
    if (net.empty()) throw InputError(path.string(), 0, "", "not a readable ONNX network");
    net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
    return nets.emplace(key, std::move(net)).first->second;
  }
};

MrcNetNetworks::MrcNetNetworks(MrcNetModelInfo info, int threads, MrcNetBackend backend)
    : info_(std::move(info)), impl_(std::make_unique<Impl>()) {
  impl_->threads = threads;
  impl_->backend = backend;
  if (backend == MrcNetBackend::kTorch) {
    const std::string file = info_.json_path.string();
    if (!MrcNetTorchBackendAvailable())
      throw InputError(file, 0, "backend",
                       "backend torch: this bopeval was built without libtorch (configure "
                       "with -DBOPEVAL_WITH_TORCH=ON and Debian's libtorch-dev installed)");
    if (info_.layout != "split")
      throw InputError(file, 0, "layout", "backend torch runs the split layout only");
    if (info_.torchscript_files.empty())
      throw InputError(file, 0, "torchscript",
                       "backend torch needs the TorchScript traces (export with "
                       "export_mrcnet.py --torchscript)");
#ifdef BOPEVAL_HAVE_TORCH
    SetTorchThreads(threads);
#endif
  }
  if (threads > 0) cv::setNumThreads(threads);
}

MrcNetNetworks::~MrcNetNetworks() = default;

namespace {

cv::Mat Blob4(const std::vector<float>& data, int n, int c, int s) {
  const int sz[] = {n, c, s, s};
  cv::Mat m(4, sz, CV_32F);
  std::copy(data.begin(), data.end(), m.ptr<float>());
  return m;
}

cv::Mat Blob2(const std::vector<float>& data, int n, int c) {
  cv::Mat m(n, c, CV_32F);
  std::copy(data.begin(), data.end(), m.ptr<float>());
  return m;
}

std::vector<cv::Mat> Forward(cv::dnn::Net& net, const std::filesystem::path& file,
                             const std::vector<std::pair<std::string, cv::Mat>>& inputs,
                             const std::vector<std::string>& outputs) {
  std::vector<cv::Mat> outs;
  try {
    for (const auto& [name, blob] : inputs) net.setInput(blob, name);
    net.forward(outs, outputs);
  } catch (const cv::Exception& e) {
    throw InputError(file.string(), 0, "",
                     fmt::format("OpenCV dnn failed to run the network (inputs {}): {}",
                                 fmt::format("{}", inputs.size()), e.what()));
  }
  for (cv::Mat& m : outs) m = m.clone();  // outputs may alias the net's buffers
  return outs;
}

std::vector<float> Flat(const cv::Mat& m) {
  const float* p = m.ptr<float>();
  return std::vector<float>(p, p + m.total());
}

std::string ObjFile(const char* stem, int obj, int n) {
  return fmt::format("{}_obj{:06d}_b{}.onnx", stem, obj, n);
}

}  // namespace

std::vector<cv::Mat> MrcNetNetworks::Impl::Run(
    const std::filesystem::path& onnx_path,
    const std::vector<std::pair<std::string, cv::Mat>>& inputs,
    const std::vector<std::string>& outputs) {
#ifdef BOPEVAL_HAVE_TORCH
  if (backend == MrcNetBackend::kTorch) {
    // Split graphs: the inputs are in the traced modules' argument order and the outputs
    // read are the first ones of each module's tuple.
    std::vector<cv::Mat> in;
    for (const auto& p : inputs) in.push_back(p.second);
    return GetTorch(onnx_path).Forward(in, outputs.size());
  }
#endif
  return Forward(Get(onnx_path), onnx_path, inputs, outputs);
}

void MrcNetNetworks::Preload(int obj_id, int n, bool stage2) {
  const auto& d = info_.dir;
  if (info_.layout == "monolithic") {
    impl_->Get(d / ObjFile("stage1", obj_id, n));
    if (stage2) impl_->Get(d / ObjFile("stage2", obj_id, n));
  } else {
    impl_->Load(d / fmt::format("encoder_b{}.onnx", n));
    impl_->Load(d / ObjFile("decoder", obj_id, n));
    impl_->Load(d / fmt::format("heads1_b{}.onnx", n));
    if (stage2) impl_->Load(d / fmt::format("stage2_b{}.onnx", n));
  }
}

Stage1Output MrcNetNetworks::Stage1(int obj_id, int n, const std::vector<float>& img4,
                                    const std::vector<float>& fov) {
  const int s = info_.input_size;
  const cv::Mat img = Blob4(img4, n, 4, s), f = Blob2(fov, n, 3);
  std::vector<cv::Mat> o;
  std::filesystem::path heads_file;
  if (info_.layout == "monolithic") {
    heads_file = info_.dir / ObjFile("stage1", obj_id, n);
    o = impl_->Run(heads_file, {{"img4", img}, {"fov", f}},
                   {"rot_logits", "z_logits", "xy_logits", "feat_x4", "feat_x8", "feat_x16"});
  } else {
    const auto enc_file = info_.dir / fmt::format("encoder_b{}.onnx", n);
    const auto dec_file = info_.dir / ObjFile("decoder", obj_id, n);
    heads_file = info_.dir / fmt::format("heads1_b{}.onnx", n);
    auto enc = impl_->Run(enc_file, {{"img4", img}}, {"enc_x4", "enc_x8", "enc_x16"});
    auto dec = impl_->Run(dec_file, {{"enc_x4", enc[0]}, {"enc_x8", enc[1]}, {"enc_x16", enc[2]}},
                          {"feat_x4"});
    auto heads = impl_->Run(heads_file, {{"feat_x4", dec[0]}, {"fov", f}},
                            {"rot_logits", "z_logits", "xy_logits", "feat_x8", "feat_x16"});
    o = {heads[0], heads[1], heads[2], dec[0], heads[3], heads[4]};
  }
  const size_t cells = static_cast<size_t>(info_.xy_cells) * info_.xy_cells;
  auto check = [&](const cv::Mat& m, size_t per_row, const char* field, const char* what) {
    if (m.total() != per_row * n)
      throw InputError(info_.json_path.string(), 0, field,
                       fmt::format("model.json says {} {} but {} outputs {} values per crop",
                                   per_row, what, heads_file.string(), m.total() / n));
  };
  check(o[0], info_.num_rotation_bins, "num_rotation_bins", "rotation bins");
  check(o[1], info_.depth_bins, "depth_bins", "depth bins");
  check(o[2], cells, "xy_cells", "xy cells (squared)");
  Stage1Output out;
  out.batch = n;
  out.rot_logits = Flat(o[0]);
  out.z_logits = Flat(o[1]);
  out.xy_logits = Flat(o[2]);
  out.features = std::make_shared<Stage1Output::Blobs>();
  out.features->x4 = o[3];
  out.features->x8 = o[4];
  out.features->x16 = o[5];
  return out;
}

Stage2Output MrcNetNetworks::Stage2(int obj_id, int n, const Stage1Output& s1,
                                    const std::vector<float>& render4,
                                    const std::vector<float>& fov2) {
  const int s = info_.input_size;
  const cv::Mat r = Blob4(render4, n, 4, s), f = Blob2(fov2, n, 3);
  std::vector<cv::Mat> o;
  const auto& F = *s1.features;
  std::filesystem::path file;
  if (info_.layout == "monolithic") {
    file = info_.dir / ObjFile("stage2", obj_id, n);
    o = impl_->Run(
        file,
        {{"feat_x4", F.x4}, {"feat_x8", F.x8}, {"feat_x16", F.x16}, {"render4", r}, {"fov2", f}},
        {"rot6d_res", "z_res", "xy_res"});
  } else {
    const auto enc_file = info_.dir / fmt::format("encoder_b{}.onnx", n);
    const auto dec_file = info_.dir / ObjFile("decoder", obj_id, n);
    file = info_.dir / fmt::format("stage2_b{}.onnx", n);
    auto enc = impl_->Run(enc_file, {{"img4", r}}, {"enc_x4", "enc_x8", "enc_x16"});
    auto dec = impl_->Run(dec_file, {{"enc_x4", enc[0]}, {"enc_x8", enc[1]}, {"enc_x16", enc[2]}},
                          {"feat_x4"});
    o = impl_->Run(file,
                   {{"feat_x4", F.x4},
                    {"feat_x8", F.x8},
                    {"feat_x16", F.x16},
                    {"synt_x4", dec[0]},
                    {"fov2", f}},
                   {"rot6d_res", "z_res", "xy_res"});
  }
  if (o[0].total() != 6u * n || o[1].total() != 1u * n || o[2].total() != 2u * n)
    throw InputError(file.string(), 0, "",
                     "stage-2 outputs are not rot6d_res (N, 6), z_res (N, 1), xy_res (N, 2)");
  return {Flat(o[0]), Flat(o[1]), Flat(o[2])};
}

}  // namespace bopeval
