#include "tracker/nets/ChatNets.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "tracker/nets/ChatModules.h"

namespace canyon::tracker::nets {
namespace {

bool fail(std::string* why, const std::string& field, long long value, const char* range) {
  if (why != nullptr) {
    std::ostringstream s;
    s << field << " = " << value << ", allowed " << range;
    *why = s.str();
  }
  return false;
}

// File format: a torch archive with "canyon_header" (int64 tensor: magic, version, options...)
// and "model" (the module's parameters and buffers, normalisation included).
constexpr std::int64_t kMagicVo = 0x564f434841540001;  // "VOCHAT" + 1
constexpr std::int64_t kMagicVp = 0x5650434841540001;  // "VPCHAT" + 1
constexpr std::int64_t kFormatVersion = 1;

std::vector<std::int64_t> chanStaHeader(const ChanStaOptions& c) {
  return {c.history_length, c.num_paths, c.key_dim, c.value_dim, c.spatial_heads, c.temporal_heads};
}

ChanStaOptions chanStaFromHeader(const std::vector<std::int64_t>& h, std::size_t at) {
  ChanStaOptions c;
  c.history_length = static_cast<int>(h.at(at + 0));
  c.num_paths = static_cast<int>(h.at(at + 1));
  c.key_dim = static_cast<int>(h.at(at + 2));
  c.value_dim = static_cast<int>(h.at(at + 3));
  c.spatial_heads = static_cast<int>(h.at(at + 4));
  c.temporal_heads = static_cast<int>(h.at(at + 5));
  return c;
}

void saveArchive(const std::string& what, const std::string& path,
                 const std::vector<std::int64_t>& header, const torch::nn::Module& module,
                 const std::string& provenance) {
  // A name of this process: two writers of one model never share a temporary.
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  try {
    torch::serialize::OutputArchive archive;
    archive.write("canyon_header", torch::tensor(header, torch::kInt64));
    if (!provenance.empty()) archive.write("canyon_provenance", c10::IValue(provenance));
    torch::serialize::OutputArchive model;
    module.save(model);
    archive.write("model", model);
    archive.save_to(tmp);
    std::filesystem::rename(tmp, path);
  } catch (const std::exception& e) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(what + "::save: cannot write '" + path + "': " + e.what());
  }
}

// Reads the header and leaves the "model" sub-archive in `model`.
std::vector<std::int64_t> loadArchive(const std::string& what, const std::string& path,
                                      std::int64_t magic, torch::serialize::InputArchive& model) {
  if (!std::ifstream(path, std::ios::binary)) {
    throw std::runtime_error(what + "::load: cannot open '" + path + "'");
  }
  std::vector<std::int64_t> header;
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(path);
    torch::Tensor h;
    archive.read("canyon_header", h);
    h = h.to(torch::kInt64).contiguous();
    header.assign(h.data_ptr<std::int64_t>(), h.data_ptr<std::int64_t>() + h.numel());
    archive.read("model", model);
  } catch (const c10::Error& e) {
    throw std::runtime_error(
        what + "::load: '" + path +
        "' is not a readable model file (truncated or corrupted?): " + e.what_without_backtrace());
  }
  if (header.size() < 2 || header[0] != magic) {
    throw std::runtime_error(what + "::load: '" + path + "' is not a " + what + " model file");
  }
  if (header[1] != kFormatVersion) {
    throw std::runtime_error(what + "::load: '" + path + "' has format version " +
                             std::to_string(header[1]) + ", expected " +
                             std::to_string(kFormatVersion));
  }
  return header;
}

void loadModule(const std::string& what, const std::string& path, torch::nn::Module& module,
                torch::serialize::InputArchive& model) {
  try {
    module.load(model);
  } catch (const c10::Error& e) {
    throw std::runtime_error(
        what + "::load: '" + path +
        "' does not match the model it describes: " + e.what_without_backtrace());
  }
  // The archive has no checksum of its own: a damaged file can load and give NaN everywhere.
  for (const auto& item : module.named_parameters())
    if (!torch::isfinite(item.value()).all().item<bool>())
      throw std::runtime_error(what + "::load: '" + path + "': parameter " + item.key() +
                               " is not finite (the file is corrupted)");
  for (const auto& item : module.named_buffers())
    if (item.value().is_floating_point() && !torch::isfinite(item.value()).all().item<bool>())
      throw std::runtime_error(what + "::load: '" + path + "': buffer " + item.key() +
                               " is not finite (the file is corrupted)");
}

torch::Tensor vecToTensor(const Eigen::VectorXd& v) {
  std::vector<float> f(v.data(), v.data() + v.size());
  return torch::tensor(f, torch::kFloat32);
}

Eigen::VectorXd tensorToVec(const torch::Tensor& t) {
  const torch::Tensor c = t.to(torch::kFloat64).contiguous();
  return Eigen::Map<const Eigen::VectorXd>(c.data_ptr<double>(), c.numel());
}

void setBuffer(torch::Tensor& buffer, const Eigen::VectorXd& v, const char* name) {
  if (v.size() != buffer.numel()) {
    throw std::invalid_argument(std::string("Normalization::") + name + " has " +
                                std::to_string(v.size()) + " entries, expected " +
                                std::to_string(buffer.numel()));
  }
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i]) || (std::string(name).find("std") != std::string::npos && v[i] <= 0))
      throw std::invalid_argument(std::string("Normalization::") + name +
                                  " must be finite (std > 0)");
  }
  torch::NoGradGuard no_grad;
  buffer.copy_(vecToTensor(v));
}

// One sample's channel window as [1, Gamma, N, 6] and [1, Gamma, N] tensors.
void windowTensors(const ChanStaOptions& c, const ChannelWindow& w, torch::Tensor* z,
                   torch::Tensor* valid) {
  const int g = c.history_length, n = c.num_paths;
  if (w.z.rows() != static_cast<Eigen::Index>(g) * n || w.z.cols() != 6) {
    throw std::invalid_argument("ChannelWindow::z is " + std::to_string(w.z.rows()) + " x " +
                                std::to_string(w.z.cols()) + ", expected " + std::to_string(g * n) +
                                " x 6 (Gamma * N_est x 6)");
  }
  if (w.valid.size() != 0 && (w.valid.rows() != g || w.valid.cols() != n)) {
    throw std::invalid_argument("ChannelWindow::valid must be empty or " + std::to_string(g) +
                                " x " + std::to_string(n));
  }
  *z = torch::empty({1, g, n, 6}, torch::kFloat32);
  *valid = torch::ones({1, g, n}, torch::kBool);
  float* zp = z->data_ptr<float>();
  bool* vp = valid->data_ptr<bool>();
  for (int r = 0; r < g * n; ++r) {
    for (int k = 0; k < 6; ++k) zp[r * 6 + k] = static_cast<float>(w.z(r, k));
    if (w.valid.size() != 0) vp[r] = w.valid(r / n, r % n) != 0;
  }
}

}  // namespace

std::string readModelProvenance(const std::string& path) {
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(path);
    c10::IValue v;
    if (archive.try_read("canyon_provenance", v) && v.isString()) return v.toStringRef();
  } catch (const c10::Error& e) {
    throw std::runtime_error("'" + path +
                             "' is not a readable model file: " + e.what_without_backtrace());
  }
  return "";
}

// --- Options ---------------------------------------------------------------------------------

const char* toString(VpChatFix fix) {
  return fix == VpChatFix::kFused ? "fused" : "wls";
}

VpChatFix vpChatFixFromString(const std::string& name) {
  if (name == "wls") return VpChatFix::kWls;
  if (name == "fused") return VpChatFix::kFused;
  throw std::invalid_argument("VP-ChAT fix '" + name + "': allowed values are wls, fused");
}

bool ChanStaOptions::IsValid(std::string* why) const {
  if (history_length < 2 || history_length > 64)
    return fail(why, "ChanStaOptions::history_length", history_length, "[2, 64]");
  if (num_paths < 1 || num_paths > 64)
    return fail(why, "ChanStaOptions::num_paths", num_paths, "[1, 64]");
  if (key_dim < 1 || key_dim > 1024)
    return fail(why, "ChanStaOptions::key_dim", key_dim, "[1, 1024]");
  if (value_dim < 1 || value_dim > 1024)
    return fail(why, "ChanStaOptions::value_dim", value_dim, "[1, 1024]");
  if (spatial_heads < 1 || spatial_heads > 16)
    return fail(why, "ChanStaOptions::spatial_heads", spatial_heads, "[1, 16]");
  if (temporal_heads < 1 || temporal_heads > 16)
    return fail(why, "ChanStaOptions::temporal_heads", temporal_heads, "[1, 16]");
  return true;
}

bool OrientationNetOptions::IsValid(std::string* why) const {
  return chansta.IsValid(why);
}

bool PositionNetOptions::IsValid(std::string* why) const {
  if (!chansta.IsValid(why)) return false;
  if (decoder_heads < 1 || decoder_heads > 16)
    return fail(why, "PositionNetOptions::decoder_heads", decoder_heads, "[1, 16]");
  if (cross_heads < 1 || cross_heads > 16)
    return fail(why, "PositionNetOptions::cross_heads", cross_heads, "[1, 16]");
  if (fix != VpChatFix::kWls && fix != VpChatFix::kFused)
    return fail(why, "PositionNetOptions::fix", static_cast<int>(fix), "wls (0) or fused (1)");
  return true;
}

// --- OrientationNet --------------------------------------------------------------------------

OrientationNet::OrientationNet(const OrientationNetOptions& options)
    : impl_(std::make_unique<Impl>()) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("OrientationNetOptions: " + why);
  impl_->options = options;
  torch::manual_seed(options.seed);  // deterministic initialisation
  impl_->module = VoChat(options);
  impl_->module->eval();
}

OrientationNet::~OrientationNet() = default;
OrientationNet::OrientationNet(OrientationNet&&) noexcept = default;
OrientationNet& OrientationNet::operator=(OrientationNet&&) noexcept = default;

double OrientationNet::predict(const ChannelWindow& channels,
                               const Eigen::VectorXd& heading_history_rad) const {
  const ChanStaOptions& c = impl_->options.chansta;
  if (heading_history_rad.size() != c.history_length - 1) {
    throw std::invalid_argument(
        "OrientationNet::predict: heading_history_rad has " +
        std::to_string(heading_history_rad.size()) +
        " entries, expected Gamma - 1 = " + std::to_string(c.history_length - 1));
  }
  torch::Tensor z, valid;
  windowTensors(c, channels, &z, &valid);
  const torch::Tensor h = vecToTensor(heading_history_rad).unsqueeze(0);
  torch::InferenceMode guard;
  VoChat& m = impl_->module;
  const std::lock_guard<std::mutex> lock(impl_->mutex);
  const torch::Tensor r = cachedChanSta(m->chansta, impl_->cache,
                                        normalizeChannels(z, valid, m->z_mean, m->z_std), valid);
  return (m->head(r, h) * m->heading_std + m->heading_mean).item<double>();
}

void OrientationNet::save(const std::string& path, const std::string& provenance) const {
  std::vector<std::int64_t> header{kMagicVo, kFormatVersion};
  for (std::int64_t v : chanStaHeader(impl_->options.chansta)) header.push_back(v);
  header.push_back(static_cast<std::int64_t>(impl_->options.seed));
  saveArchive("OrientationNet", path, header, *impl_->module, provenance);
}

OrientationNet OrientationNet::load(const std::string& path) {
  torch::serialize::InputArchive model;
  const std::vector<std::int64_t> h = loadArchive("OrientationNet", path, kMagicVo, model);
  if (h.size() != 9) {
    throw std::runtime_error("OrientationNet::load: '" + path + "' has a malformed header");
  }
  OrientationNetOptions o;
  o.chansta = chanStaFromHeader(h, 2);
  o.seed = static_cast<std::uint64_t>(h[8]);
  std::string why;
  if (!o.IsValid(&why)) {
    throw std::runtime_error("OrientationNet::load: '" + path + "' holds bad options: " + why);
  }
  OrientationNet net(o);
  loadModule("OrientationNet", path, *net.impl_->module, model);
  net.impl_->module->eval();
  return net;
}

const OrientationNetOptions& OrientationNet::options() const {
  return impl_->options;
}

Normalization OrientationNet::normalization() const {
  const VoChat& m = impl_->module;
  Normalization n;
  n.z_mean = tensorToVec(m->z_mean);
  n.z_std = tensorToVec(m->z_std);
  n.history_mean = tensorToVec(m->heading_mean);
  n.history_std = tensorToVec(m->heading_std);
  return n;
}

void OrientationNet::setNormalization(const Normalization& n) {
  impl_->cache.clear();
  VoChat& m = impl_->module;
  setBuffer(m->z_mean, n.z_mean, "z_mean");
  setBuffer(m->z_std, n.z_std, "z_std");
  setBuffer(m->heading_mean, n.history_mean, "history_mean");
  setBuffer(m->heading_std, n.history_std, "history_std");
}

std::int64_t OrientationNet::numParameters() const {
  return countParameters(*impl_->module);
}

// --- PositionNet -----------------------------------------------------------------------------

PositionNet::PositionNet(const PositionNetOptions& options) : impl_(std::make_unique<Impl>()) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("PositionNetOptions: " + why);
  impl_->options = options;
  torch::manual_seed(options.seed);
  impl_->module = VpChat(options);
  impl_->module->eval();
}

PositionNet::~PositionNet() = default;
PositionNet::PositionNet(PositionNet&&) noexcept = default;
PositionNet& PositionNet::operator=(PositionNet&&) noexcept = default;

Eigen::Vector2d PositionNet::predictCorrection(const ChannelWindow& channels,
                                               const Eigen::MatrixXd& positions_m) const {
  const ChanStaOptions& c = impl_->options.chansta;
  if (positions_m.rows() != c.history_length || positions_m.cols() != 2) {
    throw std::invalid_argument(
        "PositionNet::predict: positions_m is " + std::to_string(positions_m.rows()) + " x " +
        std::to_string(positions_m.cols()) +
        ", expected Gamma x 2 = " + std::to_string(c.history_length) + " x 2");
  }
  torch::Tensor z, valid;
  windowTensors(c, channels, &z, &valid);
  torch::Tensor p = torch::empty({1, c.history_length, 2}, torch::kFloat32);
  float* pp = p.data_ptr<float>();
  for (int t = 0; t < c.history_length; ++t) {
    pp[2 * t] = static_cast<float>(positions_m(t, 0));
    pp[2 * t + 1] = static_cast<float>(positions_m(t, 1));
  }
  torch::InferenceMode guard;
  VpChat& m = impl_->module;
  const std::lock_guard<std::mutex> lock(impl_->mutex);
  const torch::Tensor r = cachedChanSta(m->chansta, impl_->cache,
                                        normalizeChannels(z, valid, m->z_mean, m->z_std), valid);
  const torch::Tensor d =
      (m->decode(r, valid, p) * m->corr_std + m->corr_mean).to(torch::kFloat64).contiguous();
  return {d.data_ptr<double>()[0], d.data_ptr<double>()[1]};
}

Eigen::Vector2d PositionNet::predict(const ChannelWindow& channels,
                                     const Eigen::MatrixXd& positions_m) const {
  const Eigen::Vector2d d = predictCorrection(channels, positions_m);
  return positions_m.row(positions_m.rows() - 1).transpose() + d;
}

void PositionNet::save(const std::string& path, const std::string& provenance) const {
  std::vector<std::int64_t> header{kMagicVp, kFormatVersion};
  for (std::int64_t v : chanStaHeader(impl_->options.chansta)) header.push_back(v);
  header.push_back(impl_->options.decoder_heads);
  header.push_back(impl_->options.cross_heads);
  header.push_back(static_cast<std::int64_t>(impl_->options.seed));
  header.push_back(static_cast<std::int64_t>(impl_->options.fix));
  saveArchive("PositionNet", path, header, *impl_->module, provenance);
}

PositionNet PositionNet::load(const std::string& path) {
  torch::serialize::InputArchive model;
  const std::vector<std::int64_t> h = loadArchive("PositionNet", path, kMagicVp, model);
  // 11 entries: models written before the fix entry, which all correct the WLS fix.
  if (h.size() != 11 && h.size() != 12) {
    throw std::runtime_error("PositionNet::load: '" + path + "' has a malformed header");
  }
  PositionNetOptions o;
  o.chansta = chanStaFromHeader(h, 2);
  o.decoder_heads = static_cast<int>(h[8]);
  o.cross_heads = static_cast<int>(h[9]);
  o.seed = static_cast<std::uint64_t>(h[10]);
  if (h.size() == 12) o.fix = static_cast<VpChatFix>(h[11]);  // IsValid() below checks it
  std::string why;
  if (!o.IsValid(&why)) {
    throw std::runtime_error("PositionNet::load: '" + path + "' holds bad options: " + why);
  }
  PositionNet net(o);
  loadModule("PositionNet", path, *net.impl_->module, model);
  net.impl_->module->eval();
  return net;
}

const PositionNetOptions& PositionNet::options() const {
  return impl_->options;
}

Normalization PositionNet::normalization() const {
  const VpChat& m = impl_->module;
  Normalization n;
  n.z_mean = tensorToVec(m->z_mean);
  n.z_std = tensorToVec(m->z_std);
  n.history_mean = tensorToVec(m->pos_mean);
  n.history_std = tensorToVec(m->pos_std);
  n.output_mean = tensorToVec(m->corr_mean);
  n.output_std = tensorToVec(m->corr_std);
  return n;
}

void PositionNet::setNormalization(const Normalization& n) {
  impl_->cache.clear();
  VpChat& m = impl_->module;
  setBuffer(m->z_mean, n.z_mean, "z_mean");
  setBuffer(m->z_std, n.z_std, "z_std");
  setBuffer(m->pos_mean, n.history_mean, "history_mean");
  setBuffer(m->pos_std, n.history_std, "history_std");
  setBuffer(m->corr_mean, n.output_mean, "output_mean");
  setBuffer(m->corr_std, n.output_std, "output_std");
}

std::int64_t PositionNet::numParameters() const {
  return countParameters(*impl_->module);
}

}  // namespace canyon::tracker::nets
