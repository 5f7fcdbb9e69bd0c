#include "tracker/nets/Trainer.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <random>
#include <sstream>
#include <stdexcept>

#include "tracker/nets/ChatModules.h"

namespace canyon::tracker::nets {
namespace {

bool fail(std::string* why, const std::string& msg) {
  if (why != nullptr) *why = msg;
  return false;
}

template <class T>
std::string str(T v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

bool allFinite(const std::vector<float>& v) {
  return std::all_of(v.begin(), v.end(), [](float x) { return std::isfinite(x); });
}

bool checkCommon(int g, int n, int count, const std::vector<float>& channels,
                 const std::vector<std::uint8_t>& valid, const std::vector<int>& group,
                 std::string* why) {
  if (g < 2) return fail(why, "history_length = " + str(g) + ", allowed >= 2");
  if (n < 1) return fail(why, "num_paths = " + str(n) + ", allowed >= 1");
  if (count < 1) return fail(why, "the dataset holds no sample");
  const std::size_t rows = static_cast<std::size_t>(count) * g * n;
  if (channels.size() != rows * 6)
    return fail(why, "channels has " + str(channels.size()) + " values, expected n x Gamma x " +
                         "N_est x 6 = " + str(rows * 6));
  if (!valid.empty() && valid.size() != rows)
    return fail(why, "path_valid has " + str(valid.size()) + " values, expected 0 or " + str(rows));
  if (!group.empty() && group.size() != static_cast<std::size_t>(count))
    return fail(why, "group has " + str(group.size()) + " values, expected 0 or " + str(count));
  if (!allFinite(channels)) return fail(why, "channels holds a non-finite value");
  return true;
}

torch::Tensor floats(const std::vector<float>& v, std::vector<std::int64_t> shape) {
  return torch::from_blob(const_cast<float*>(v.data()), shape, torch::kFloat32).clone();
}

torch::Tensor validTensor(const std::vector<std::uint8_t>& v, int count, int g, int n) {
  if (v.empty()) return torch::ones({count, g, n}, torch::kBool);
  return torch::from_blob(const_cast<std::uint8_t*>(v.data()), {count, g, n}, torch::kUInt8)
      .clone()
      .ne(0);
}

// Train / validation indices (seeded), by group when groups are given.
void split(int count, const std::vector<int>& group, double fraction, std::uint64_t seed,
           std::vector<std::int64_t>* train, std::vector<std::int64_t>* val) {
  std::mt19937_64 rng(seed);
  train->clear();
  val->clear();
  if (group.empty()) {
    std::vector<std::int64_t> idx(count);
    std::iota(idx.begin(), idx.end(), 0);
    std::shuffle(idx.begin(), idx.end(), rng);
    const auto nv = static_cast<std::size_t>(std::lround(fraction * count));
    val->assign(idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(nv));
    train->assign(idx.begin() + static_cast<std::ptrdiff_t>(nv), idx.end());
  } else {
    std::vector<int> ids(group);
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    std::shuffle(ids.begin(), ids.end(), rng);
    auto nv = static_cast<std::size_t>(std::lround(fraction * static_cast<double>(ids.size())));
    if (fraction > 0.0 && nv == 0 && ids.size() > 1) nv = 1;
    if (nv >= ids.size()) nv = ids.size() - 1;  // keep at least one training group
    const std::vector<int> val_ids(ids.begin(), ids.begin() + static_cast<std::ptrdiff_t>(nv));
    for (int i = 0; i < count; ++i) {
      const bool is_val = std::find(val_ids.begin(), val_ids.end(), group[i]) != val_ids.end();
      (is_val ? val : train)->push_back(i);
    }
  }
  std::sort(val->begin(), val->end());
  if (train->empty()) throw std::invalid_argument("Trainer: the training split is empty");
}

torch::Tensor indexTensor(const std::vector<std::int64_t>& v) {
  return torch::tensor(v, torch::kInt64);
}

double safeStd(double s) {
  return (std::isfinite(s) && s > 1e-9) ? s : 1.0;
}

// Per-column mean / std of z over the valid paths.
void channelStats(const torch::Tensor& z, const torch::Tensor& valid, Normalization* n) {
  const torch::Tensor rows = z.reshape({-1, 6}).index({valid.reshape({-1})}).to(torch::kFloat64);
  for (int k = 0; k < 6; ++k) {
    if (rows.size(0) == 0) break;
    const torch::Tensor c = rows.select(1, k);
    n->z_mean[k] = c.mean().item<double>();
    n->z_std[k] = safeStd(rows.size(0) > 1 ? c.std().item<double>() : 1.0);
  }
}

Eigen::VectorXd meanOf(const torch::Tensor& x) {  // x [m, d] -> d means
  const torch::Tensor m = x.to(torch::kFloat64).mean(0).contiguous();
  return Eigen::Map<const Eigen::VectorXd>(m.data_ptr<double>(), m.numel());
}

Eigen::VectorXd stdOf(const torch::Tensor& x) {
  const torch::Tensor s = x.to(torch::kFloat64).std(0).contiguous();
  Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(s.data_ptr<double>(), s.numel());
  for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = safeStd(x.size(0) > 1 ? v[i] : 1.0);
  return v;
}

struct ThreadGuard {
  explicit ThreadGuard(int n) : old(torch::get_num_threads()) { torch::set_num_threads(n); }
  ~ThreadGuard() { torch::set_num_threads(old); }
  int old;
};

// The tensors of one dataset: inputs z, valid, history and the normalised target.
struct Batchable {
  torch::Tensor z, valid, history, target;
  Batchable select(const torch::Tensor& idx) const {
    return {z.index_select(0, idx), valid.index_select(0, idx), history.index_select(0, idx),
            target.index_select(0, idx)};
  }
};

using ForwardFn = std::function<torch::Tensor(const Batchable&)>;
using NoiseFn = std::function<torch::Tensor(const torch::Tensor& history)>;

double evaluateLoss(torch::nn::Module& module, const ForwardFn& forward, const Batchable& data) {
  module.eval();
  torch::NoGradGuard no_grad;
  const std::int64_t n = data.z.size(0);
  double sum = 0.0;
  for (std::int64_t start = 0; start < n; start += 1024) {
    const std::int64_t end = std::min(n, start + 1024);
    const Batchable b = data.select(torch::arange(start, end, torch::kInt64));
    sum += torch::mse_loss(forward(b), b.target, torch::Reduction::Sum).item<double>();
  }
  return sum / static_cast<double>(data.target.numel());
}

// One batch's channels perturbed as `a` says (ChannelAugmentation); z [b, Gamma, N, 6] with
// columns |alpha|, delay, AoA az / el, AoD az / el (tracker::ZColumn), valid [b, Gamma, N].
void augmentChannels(const ChannelAugmentation& a, torch::Tensor* z, torch::Tensor* valid) {
  if (!a.enabled()) return;
  torch::Tensor zz = z->clone(), v = valid->clone();
  const torch::Tensor vf = v.to(torch::kFloat32).unsqueeze(-1);
  if (a.delay_sd_s > 0) {
    zz.select(-1, 1) += static_cast<float>(a.delay_sd_s) * torch::randn_like(zz.select(-1, 1)) *
                        v.to(torch::kFloat32);
  }
  if (a.angle_sd_rad > 0) {
    torch::Tensor angles = zz.slice(-1, 2, 6);
    angles += static_cast<float>(a.angle_sd_rad) * torch::randn_like(angles) * vf;
  }
  if (a.extra_probability > 0) {
    // Donor: the next slot's path of the same step (cyclic), when it is detected.
    const torch::Tensor donor = zz.roll(1, 2), donor_valid = v.roll(1, 2);
    const torch::Tensor add = v.logical_not() & donor_valid &
                              (torch::rand(v.sizes()) < static_cast<float>(a.extra_probability));
    torch::Tensor spurious = donor.clone();
    spurious.select(-1, 0) *= 0.1f + 0.2f * torch::rand(v.sizes());
    spurious.select(-1, 1) += 30e-9f * torch::rand(v.sizes());
    spurious.slice(-1, 2, 6) +=
        0.349f * (2.0f * torch::rand(spurious.slice(-1, 2, 6).sizes()) - 1.0f);
    zz = torch::where(add.unsqueeze(-1), spurious, zz);
    v = v | add;
  }
  if (a.miss_probability > 0)
    v = v & (torch::rand(v.sizes()) >= static_cast<float>(a.miss_probability));
  *z = zz;
  *valid = v;
}

TrainingHistory runTraining(torch::nn::Module& module, const ForwardFn& forward,
                            const NoiseFn& noise, const Batchable& train_set,
                            const Batchable& val_set, const TrainerOptions& o) {
  TrainingHistory history;
  history.num_train_samples = static_cast<int>(train_set.z.size(0));
  history.num_val_samples = val_set.z.defined() ? static_cast<int>(val_set.z.size(0)) : 0;
  const bool has_val = history.num_val_samples > 0;
  torch::optim::Adam adam(module.parameters(), torch::optim::AdamOptions(o.learning_rate));
  std::vector<torch::Tensor> best;
  const auto snapshot = [&] {
    best.clear();
    for (const torch::Tensor& p : module.parameters()) best.push_back(p.detach().clone());
  };
  double best_val = std::numeric_limits<double>::infinity();
  const std::int64_t n = train_set.z.size(0);
  for (int epoch = 1; epoch <= o.max_epochs; ++epoch) {
    // lr 1e-3 x 0.95 every 80 epochs (Sec. IV-B).
    const double lr = o.learning_rate * std::pow(o.lr_decay, (epoch - 1) / o.lr_decay_epochs);
    for (auto& group : adam.param_groups()) {
      static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
    }
    module.train();
    const torch::Tensor perm = torch::randperm(n, torch::kInt64);
    double sum = 0.0;
    for (std::int64_t start = 0; start < n; start += o.batch_size) {
      const std::int64_t end = std::min(n, start + static_cast<std::int64_t>(o.batch_size));
      Batchable b = train_set.select(perm.slice(0, start, end));
      b.history = noise(b.history);
      augmentChannels(o.channel_augmentation, &b.z, &b.valid);
      const torch::Tensor loss = torch::mse_loss(forward(b), b.target);
      adam.zero_grad();
      loss.backward();
      adam.step();
      sum += loss.item<double>() * static_cast<double>(end - start);
    }
    EpochStats s;
    s.epoch = epoch;
    s.train_loss = sum / static_cast<double>(n);
    s.val_loss = has_val ? evaluateLoss(module, forward, val_set) : s.train_loss;
    s.learning_rate = lr;
    history.epochs.push_back(s);
    if (o.on_epoch) o.on_epoch(s);
    if (!has_val) {
      history.best_epoch = epoch;
      history.best_val_loss = s.val_loss;
      continue;
    }
    if (s.val_loss < best_val) {
      best_val = s.val_loss;
      history.best_epoch = epoch;
      history.best_val_loss = best_val;
      snapshot();
    } else if (epoch - history.best_epoch >= o.patience) {
      history.stopped_early = true;
      break;
    }
  }
  if (has_val && !best.empty()) {
    torch::NoGradGuard no_grad;
    std::vector<torch::Tensor> params = module.parameters();
    for (std::size_t i = 0; i < params.size(); ++i) params[i].copy_(best[i]);
  }
  module.eval();
  return history;
}

// --- Dataset tensors ---------------------------------------------------------------------------

Batchable orientationTensors(const OrientationDataset& d, const VoChat& m) {
  const int n = d.size(), g = d.history_length, p = d.num_paths;
  Batchable b;
  b.z = floats(d.channels, {n, g, p, 6});
  b.valid = validTensor(d.path_valid, n, g, p);
  b.history = floats(d.heading_history_rad, {n, g - 1});
  b.target = (floats(d.heading_rad, {n}) - m->heading_mean) / m->heading_std;
  return b;
}

Batchable positionTensors(const PositionDataset& d, const VpChat& m) {
  const int n = d.size(), g = d.history_length, p = d.num_paths;
  Batchable b;
  b.z = floats(d.channels, {n, g, p, 6});
  b.valid = validTensor(d.path_valid, n, g, p);
  b.history = floats(d.positions_m, {n, g, 2});
  b.target = (floats(d.correction_m, {n, 2}) - m->corr_mean) / m->corr_std;
  return b;
}

void checkMatch(const ChanStaOptions& c, int g, int n, const char* what) {
  if (c.history_length != g || c.num_paths != n) {
    throw std::invalid_argument(std::string("Trainer::train: the ") + what +
                                " has Gamma x N_est = " + str(g) + " x " + str(n) + ", the net " +
                                str(c.history_length) + " x " + str(c.num_paths));
  }
}

}  // namespace

bool OrientationDataset::IsValid(std::string* why) const {
  const int n = size();
  if (!checkCommon(history_length, num_paths, n, channels, path_valid, group, why)) return false;
  if (heading_history_rad.size() != static_cast<std::size_t>(n) * (history_length - 1))
    return fail(why, "heading_history_rad has " + str(heading_history_rad.size()) +
                         " values, expected n x (Gamma - 1) = " +
                         str(static_cast<std::size_t>(n) * (history_length - 1)));
  if (!allFinite(heading_history_rad) || !allFinite(heading_rad))
    return fail(why, "heading_history_rad or heading_rad holds a non-finite value");
  return true;
}

bool PositionDataset::IsValid(std::string* why) const {
  const int n = size();
  if (correction_m.size() % 2 != 0)
    return fail(why, "correction_m has an odd number of values (" + str(correction_m.size()) +
                         "), expected n x 2");
  if (!checkCommon(history_length, num_paths, n, channels, path_valid, group, why)) return false;
  if (positions_m.size() != static_cast<std::size_t>(n) * history_length * 2)
    return fail(why, "positions_m has " + str(positions_m.size()) +
                         " values, expected n x Gamma x 2 = " +
                         str(static_cast<std::size_t>(n) * history_length * 2));
  if (!allFinite(positions_m) || !allFinite(correction_m))
    return fail(why, "positions_m or correction_m holds a non-finite value");
  return true;
}

bool TrainerOptions::IsValid(std::string* why) const {
  const auto bad = [&](const char* f, double v, const char* range) {
    return fail(why, std::string("TrainerOptions::") + f + " = " + str(v) + ", allowed " + range);
  };
  if (max_epochs < 1) return bad("max_epochs", max_epochs, ">= 1");
  if (batch_size < 1) return bad("batch_size", batch_size, ">= 1");
  if (!(std::isfinite(learning_rate) && learning_rate > 0))
    return bad("learning_rate", learning_rate, "> 0");
  if (!(lr_decay > 0 && lr_decay <= 1)) return bad("lr_decay", lr_decay, "(0, 1]");
  if (lr_decay_epochs < 1) return bad("lr_decay_epochs", lr_decay_epochs, ">= 1");
  if (patience < 1) return bad("patience", patience, ">= 1");
  if (!(validation_fraction >= 0 && validation_fraction <= 0.9))
    return bad("validation_fraction", validation_fraction, "[0, 0.9]");
  std::string augmentation_why;
  if (!channel_augmentation.IsValid(&augmentation_why)) return fail(why, augmentation_why);
  if (!(std::isfinite(heading_history_noise_rad) && heading_history_noise_rad >= 0))
    return bad("heading_history_noise_rad", heading_history_noise_rad, ">= 0 (rad)");
  if (!(std::isfinite(position_history_noise_m) && position_history_noise_m >= 0))
    return bad("position_history_noise_m", position_history_noise_m, ">= 0 (m)");
  if (num_threads < 1) return bad("num_threads", num_threads, ">= 1");
  return true;
}

bool ChannelAugmentation::IsValid(std::string* why) const {
  const auto bad = [why](const char* field, double v, const char* range) {
    return fail(
        why, std::string("ChannelAugmentation::") + field + " = " + str(v) + ", allowed " + range);
  };
  if (!(miss_probability >= 0 && miss_probability < 1))
    return bad("miss_probability", miss_probability, "in [0, 1)");
  if (!(extra_probability >= 0 && extra_probability < 1))
    return bad("extra_probability", extra_probability, "in [0, 1)");
  if (!(std::isfinite(delay_sd_s) && delay_sd_s >= 0))
    return bad("delay_sd_s", delay_sd_s, ">= 0 (s)");
  if (!(std::isfinite(angle_sd_rad) && angle_sd_rad >= 0))
    return bad("angle_sd_rad", angle_sd_rad, ">= 0 (rad)");
  return true;
}

Trainer::Trainer(const TrainerOptions& options) : options_(options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(why);
}

namespace {

/// What training both nets shares: checks, seed, split, normalisation fitted on the training
/// rows (`fit_norm(train rows)`), tensors, the epoch loop.
template <typename Net, typename Dataset, typename FitNorm, typename ToTensors>
TrainingHistory trainNet(Net& net, const Dataset& data, const char* dataset_name,
                         const TrainerOptions& options, const FitNorm& fit_norm,
                         const ToTensors& to_tensors, const NoiseFn& noise) {
  std::string why;
  if (!data.IsValid(&why)) throw std::invalid_argument(std::string(dataset_name) + ": " + why);
  checkMatch(net.options().chansta, data.history_length, data.num_paths, "dataset");
  const ThreadGuard threads(options.num_threads);
  torch::manual_seed(options.seed);
  std::vector<std::int64_t> train_idx, val_idx;
  split(data.size(), data.group, options.validation_fraction, options.seed, &train_idx, &val_idx);
  auto& m = net.impl().module;
  if (options.fit_normalization) net.setNormalization(fit_norm(indexTensor(train_idx)));
  const Batchable all = to_tensors(data, m);
  const Batchable train_set = all.select(indexTensor(train_idx));
  const Batchable val_set = val_idx.empty() ? Batchable{} : all.select(indexTensor(val_idx));
  const ForwardFn forward = [&m](const Batchable& b) {
    return m->forwardNormalized(b.z, b.valid, b.history);
  };
  TrainingHistory h = runTraining(*m, forward, noise, train_set, val_set, options);
  net.impl().cache.clear();  // the weights changed
  return h;
}

template <typename Net, typename Dataset, typename ToTensors>
double evaluateNet(const Net& net, const Dataset& data, const char* dataset_name,
                   const ToTensors& to_tensors) {
  std::string why;
  if (!data.IsValid(&why)) throw std::invalid_argument(std::string(dataset_name) + ": " + why);
  checkMatch(net.options().chansta, data.history_length, data.num_paths, "dataset");
  auto m = net.impl().module;  // shared handle
  const ForwardFn forward = [&m](const Batchable& b) {
    return m->forwardNormalized(b.z, b.valid, b.history);
  };
  return evaluateLoss(*m, forward, to_tensors(data, m));
}

/// Channel statistics over the valid paths of the training rows `ti`.
Normalization channelNormalization(const std::vector<float>& channels,
                                   const std::vector<std::uint8_t>& path_valid, int n, int g,
                                   int num_paths, const torch::Tensor& ti) {
  Normalization norm;
  channelStats(floats(channels, {n, g, num_paths, 6}).index_select(0, ti),
               validTensor(path_valid, n, g, num_paths).index_select(0, ti), &norm);
  return norm;
}

}  // namespace

TrainingHistory Trainer::train(OrientationNet& net, const OrientationDataset& data) const {
  const int n = data.size(), g = data.history_length;
  // Headings over the history inputs and the targets together (the same quantity).
  const auto fit = [&](const torch::Tensor& ti) {
    Normalization norm =
        channelNormalization(data.channels, data.path_valid, n, g, data.num_paths, ti);
    const torch::Tensor headings =
        torch::cat({floats(data.heading_history_rad, {n, g - 1}).index_select(0, ti).reshape(-1),
                    floats(data.heading_rad, {n}).index_select(0, ti)})
            .unsqueeze(1);
    norm.history_mean = meanOf(headings);
    norm.history_std = stdOf(headings);
    return norm;
  };
  const double sigma = options_.heading_history_noise_rad;
  const NoiseFn noise = [sigma](const torch::Tensor& h) {
    return sigma > 0 ? h + sigma * torch::randn_like(h) : h;
  };
  return trainNet(net, data, "OrientationDataset", options_, fit, orientationTensors, noise);
}

TrainingHistory Trainer::train(PositionNet& net, const PositionDataset& data) const {
  const int n = data.size(), g = data.history_length;
  const auto fit = [&](const torch::Tensor& ti) {
    Normalization norm =
        channelNormalization(data.channels, data.path_valid, n, g, data.num_paths, ti);
    const torch::Tensor pos = floats(data.positions_m, {n, g, 2}).index_select(0, ti);
    norm.history_mean = meanOf(pos.reshape({-1, 2}));
    norm.history_std = stdOf(pos.reshape({-1, 2}));
    const torch::Tensor corr = floats(data.correction_m, {n, 2}).index_select(0, ti);
    norm.output_mean = meanOf(corr);
    norm.output_std = stdOf(corr);
    return norm;
  };
  const double sigma = options_.position_history_noise_m;
  // Noise on the Gamma - 1 previous positions only; the current single-shot fix is the real
  // input.
  const NoiseFn noise = [sigma, g](const torch::Tensor& p) {
    if (sigma <= 0) return p;
    torch::Tensor mask = torch::ones({1, g, 1});
    mask.index_put_({0, g - 1, 0}, 0.0);
    return p + sigma * torch::randn_like(p) * mask;
  };
  return trainNet(net, data, "PositionDataset", options_, fit, positionTensors, noise);
}

double Trainer::evaluate(const OrientationNet& net, const OrientationDataset& data) {
  return evaluateNet(net, data, "OrientationDataset", orientationTensors);
}

double Trainer::evaluate(const PositionNet& net, const PositionDataset& data) {
  return evaluateNet(net, data, "PositionDataset", positionTensors);
}

}  // namespace canyon::tracker::nets
