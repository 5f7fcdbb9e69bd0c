#include "channel/synthesis/MeasurementSynthesizer.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <complex>
#include <limits>
#include <random>

#include <Eigen/Cholesky>

#include "channel/radio/AcquisitionDetector.h"
#include "channel/radio/Constants.h"
#include "channel/radio/Ura.h"
#include "channel/synthesis/RandomStreams.h"

namespace canyon::radio {
namespace {

using MapXcd = Eigen::Map<Eigen::MatrixXcd>;
using StridedMapXcd = Eigen::Map<Eigen::MatrixXcd, 0, Eigen::OuterStride<>>;

/// A rows x cols view of `storage`, grown when too small (never shrunk).
MapXcd view(Eigen::MatrixXcd* storage, Eigen::Index rows, Eigen::Index cols) {
  if (storage->size() < rows * cols) storage->resize(rows * cols, 1);
  return MapXcd(storage->data(), rows, cols);
}

bool sameShape(const UraShape& a, const UraShape& b) {
  return a.columns == b.columns && a.rows == b.rows;
}

double toDb(double ratio) {
  return ratio > 0.0 ? 10.0 * std::log10(ratio) : -std::numeric_limits<double>::infinity();
}

/// Adds CN(0, variance) to every entry of `y`, column by column, with Marsaglia's polar method
/// in complex form: (x, y) uniform in the unit disc (each 64-bit draw split into two 32-bit
/// uniforms in (-1, 1), rejected outside the disc), s = x^2 + y^2, z = (x + j y)
/// sqrt(-variance ln(s) / s): |z|^2 is exponential with mean `variance`, the phase uniform,
/// i.e. z ~ CN(0, variance) (32-bit resolution of the uniforms).
template <typename Derived>
void addComplexGaussian(double variance, std::mt19937_64* rng, Eigen::MatrixBase<Derived>* y) {
  constexpr double kScale = 2.0 / 4294967296.0;  // 32-bit integer -> [0, 2)
  for (Eigen::Index j = 0; j < y->cols(); ++j) {
    for (Eigen::Index i = 0; i < y->rows(); ++i) {
      double u = 0.0, v = 0.0, s = 0.0;
      do {
        const std::uint64_t bits = (*rng)();
        u = (static_cast<double>(bits >> 32) + 0.5) * kScale - 1.0;
        v = (static_cast<double>(bits & 0xFFFFFFFFULL) + 0.5) * kScale - 1.0;
        s = u * u + v * v;
      } while (s >= 1.0);
      const double factor = std::sqrt(-variance * std::log(s) / s);
      y->coeffRef(i, j) += std::complex<double>(factor * u, factor * v);
    }
  }
}

}  // namespace

MeasurementSynthesizer::MeasurementSynthesizer(const RadioOptions& options, const BsArray& bs,
                                               const EgoArrayLayout& layout)
    : options_(options),
      bs_(bs),
      layout_(layout),
      pilots_(options),
      delayed_pilots_(pilots_.delayedMatrix(options.num_taps)),
      pulse_(options.sample_period_s, options.rolloff),
      clock_(options),
      sqrt_tx_power_(std::sqrt(options.txPowerW())),
      noise_variance_w_(options.noiseVarianceW()) {}

bool MeasurementSynthesizer::planMatches(const BeamPlan& plan) const {
  return plan.numStreams() == options_.num_streams && sameShape(plan.bsShape(), bs_.shape) &&
         sameShape(plan.egoShape(), layout_.shape);
}

double MeasurementSynthesizer::windowStart_rx_s(const std::vector<channel::Path>& paths,
                                                const ReceiveWindow& window,
                                                double clock_error_s) const {
  if (!window.acquire) return window.start_rx_s;
  if (paths.empty()) return 0.0;
  double first_s = std::numeric_limits<double>::infinity();
  for (const channel::Path& p : paths) first_s = std::min(first_s, p.delay_s);
  // Coarse synchronisation: first arrival on the receiver's clock, minus the guard, rounded
  // down to one of its samples.
  const double ts = options_.sample_period_s;
  return std::floor((first_s + clock_error_s - options_.timing_guard_s) / ts) * ts;
}

int MeasurementSynthesizer::whitenCombiners(const BeamPlan& plan, Workspace* ws,
                                            ArrayMeasurements* out) const {
  const int num_pairs = plan.numMeasurements();
  const int ns = plan.numStreams();
  const int nr = plan.egoShape().size();
  const Eigen::Index pair_cols = static_cast<Eigen::Index>(num_pairs) * ns;
  out->combiners_whitened.resize(nr, pair_cols);
  out->whitening.resize(ns, pair_cols);
  Eigen::MatrixXcd& l_inv = out->whitening;
  ws->gram.resize(ns, ns);
  ws->gram_v.resize(ns, ns);
  ws->identity.setIdentity(ns, ns);
  Eigen::LLT<Eigen::MatrixXcd> llt(ns);
  int regularised = 0;
  for (int m = 0; m < num_pairs; ++m) {
    const Eigen::Index col = static_cast<Eigen::Index>(m) * ns;
    const Eigen::MatrixXcd::ConstColsBlockXpr w = plan.combiner(m);
    // W_m^H W_m = L_m L_m^H, from the Kronecker factors: [W^H W]_{ij} = (h_i^H h_j)(v_i^H v_j).
    const Eigen::MatrixXcd::ConstColsBlockXpr w_h = plan.combinerHorizontal().middleCols(col, ns);
    const Eigen::MatrixXcd::ConstColsBlockXpr w_v = plan.combinerVertical().middleCols(col, ns);
    ws->gram.noalias() = w_h.adjoint() * w_h;
    ws->gram_v.noalias() = w_v.adjoint() * w_v;
    ws->gram.array() *= ws->gram_v.array();
    llt.compute(ws->gram);
    const double max_diagonal = ws->gram.real().diagonal().maxCoeff();
    if (llt.info() != Eigen::Success ||
        llt.matrixLLT().real().diagonal().array().square().minCoeff() < 1e-12 * max_diagonal) {
      // Coincident beams: W_m^H W_m is singular; a tiny diagonal load keeps L_m invertible.
      const double load = 1e-12 * std::max(ws->gram.real().trace(), 1e-300);
      ws->gram.diagonal().array() += load;
      llt.compute(ws->gram);
      ++regularised;
    }
    l_inv.middleCols(col, ns) = llt.matrixL().solve(ws->identity);
    // breve W_m = W_m L_m^{-H}, so breve W_m^H = L_m^{-1} W_m^H.
    // Column j of breve W_m = W_m(:, 0..j) conj(L_m^{-1}(j, 0..j))^T (L_m^{-1} is lower
    // triangular): one matrix-vector product per column.
    for (int j = 0; j < ns; ++j) {
      out->combiners_whitened.col(col + j).noalias() =
          w.leftCols(j + 1) * l_inv.block(j, col, 1, j + 1).adjoint();
    }
  }
  return regularised;
}

void MeasurementSynthesizer::fillDiagnostics(const std::vector<channel::Path>& paths,
                                             double window_offset_s, double signal_energy,
                                             int regularised, const ArrayMeasurements& out,
                                             ArrayDiagnostics* diagnostics) const {
  ArrayDiagnostics d;
  d.num_paths = static_cast<int>(paths.size());
  d.window_offset_s = window_offset_s;
  d.regularised_combiners = regularised;
  const double last_tap_s = (options_.num_taps - 1) * options_.sample_period_s;
  double best_power = -1.0;
  for (std::size_t l = 0; l < paths.size(); ++l) {
    const channel::Path& p = paths[l];
    if (l == 0 || p.delay_s < d.first_arrival_s) d.first_arrival_s = p.delay_s;
    const double tau = p.delay_s - window_offset_s;
    if (tau < 0.0 || tau > last_tap_s) ++d.paths_outside_window;
    const double power = std::norm(p.gain);
    if (power > best_power) {
      best_power = power;
      d.strongest_path = static_cast<int>(l);
    }
  }
  if (!paths.empty()) {
    d.first_arrival_in_window_s = d.first_arrival_s - window_offset_s;
    const double snr = best_power * options_.txPowerW() / noise_variance_w_;
    d.strongest_path_snr_db = toDb(snr);
    d.strongest_path_beamformed_snr_db =
        toDb(snr * static_cast<double>(bs_.shape.size()) * layout_.shape.size());
  }
  const double samples =
      static_cast<double>(out.num_measurements) * out.num_streams * out.num_pilots;
  if (samples > 0.0) d.measured_snr_db = toDb(signal_energy / (samples * noise_variance_w_));
  *diagnostics = d;
}

bool MeasurementSynthesizer::synthesize(const channel::PathSet& paths,
                                        const std::array<BeamPlan, kNumEgoArrays>& plans,
                                        const std::array<ReceiveWindow, kNumEgoArrays>& windows,
                                        const SynthesisStep& step, Measurements* out,
                                        MeasurementDiagnostics* diagnostics, int num_threads) {
  assert(num_threads >= 1);
  for (const BeamPlan& plan : plans) {
    if (!plan.empty() && !planMatches(plan)) return false;
  }
  out->step = step.step;
  out->time_s = step.time_s;
  out->pilots = pilots_.symbols();
  out->delayed_pilots = delayed_pilots_;
  out->sqrt_tx_power = sqrt_tx_power_;
  out->noise_variance_w = noise_variance_w_;
  if (diagnostics != nullptr) {
    diagnostics->step = step.step;
    diagnostics->clock_error_s = clock_.errorAt(step.time_s);
  }
#pragma omp parallel for schedule(static, 1) num_threads(num_threads) if (num_threads > 1)
  for (int a = 0; a < kNumEgoArrays; ++a) {
    synthesizeArray(a, paths[a], plans[a], windows[a], step, &out->arrays[a],
                    diagnostics != nullptr ? &diagnostics->arrays[a] : nullptr);
  }
  return true;
}

namespace {

// An array that is not measured this step (no plan, or a missed acquisition): M = 0.
void markUnmeasured(const RadioOptions& options, int ego_elements, ArrayMeasurements* out) {
  out->num_measurements = 0;
  out->num_streams = options.num_streams;
  out->num_pilots = options.num_pilots;
  out->y_whitened.resize(options.num_streams, 0);
  out->combiners_whitened.resize(ego_elements, 0);
  out->precoders.resize(out->precoders.rows(), 0);
  out->whitening.resize(options.num_streams, 0);
}

}  // namespace

bool MeasurementSynthesizer::synthesizeArray(int array, const std::vector<channel::Path>& paths,
                                             const BeamPlan& plan, const ReceiveWindow& window,
                                             const SynthesisStep& step, ArrayMeasurements* out,
                                             ArrayDiagnostics* diagnostics) {
  const double clock_error_s = clock_.errorAt(step.time_s);
  // Acquisition from the signal: the window comes from the detector on the search (below), the
  // paths are not looked at. An unmeasured array's window is just the search's start.
  const bool detected =
      window.acquire && options_.acquisition_timing == AcquisitionTiming::kDetected;
  const bool search = detected && !plan.empty();
  double start_rx_s =
      detected ? searchStart_rx_s(window) : windowStart_rx_s(paths, window, clock_error_s);
  out->window_acquired = window.acquire;
  out->acquisition_missed = false;
  if (plan.empty()) {
    out->window_start_rx_s = start_rx_s;
    out->precoders.resize(bs_.shape.size(), 0);
    markUnmeasured(options_, layout_.shape.size(), out);
    if (diagnostics != nullptr)
      fillDiagnostics(paths, start_rx_s - clock_error_s, 0.0, 0, *out, diagnostics);
    return true;
  }
  if (!planMatches(plan)) return false;

  Workspace& ws = workspaces_[array];
  const int num_pairs = plan.numMeasurements();
  const int ns = plan.numStreams();
  const int nq = options_.num_pilots;
  const int num_paths = static_cast<int>(paths.size());
  const Eigen::Index pair_cols = static_cast<Eigen::Index>(num_pairs) * ns;

  out->num_measurements = num_pairs;
  out->num_streams = ns;
  out->num_pilots = nq;
  out->precoders = plan.precoders();
  out->precoders_horizontal = plan.precoderHorizontal();
  out->precoders_vertical = plan.precoderVertical();
  out->combiners_horizontal = plan.combinerHorizontal();
  out->combiners_vertical = plan.combinerVertical();
  const int regularised = whitenCombiners(plan, &ws, out);

  // Per path: the 1-D factors of the local steering vectors (AoA through heading and yaw,
  // AoD through the BS boresight) and sqrt(P_t) alpha_l.
  const UraShape& rx_shape = layout_.shape;
  const UraShape& tx_shape = bs_.shape;
  MapXcd rx_h = view(&ws.rx_h, rx_shape.columns, num_paths);
  MapXcd rx_v = view(&ws.rx_v, rx_shape.rows, num_paths);
  MapXcd tx_h = view(&ws.tx_h, tx_shape.columns, num_paths);
  MapXcd tx_v = view(&ws.tx_v, tx_shape.rows, num_paths);
  MapXcd coef = view(&ws.coef, num_paths, 1);
  for (int l = 0; l < num_paths; ++l) {
    const channel::Path& p = paths[l];
    const Direction aoa =
        egoLocalFromGlobal(layout_, array, step.heading_rad, {p.aoa_az_rad, p.aoa_el_rad});
    const Direction aod = bsLocalFromGlobal(bs_, {p.aod_az_rad, p.aod_el_rad});
    steeringVector1d(horizontalSpatialFrequency(aoa), rx_h.col(l));
    steeringVector1d(verticalSpatialFrequency(aoa), rx_v.col(l));
    steeringVector1d(horizontalSpatialFrequency(aod), tx_h.col(l));
    steeringVector1d(verticalSpatialFrequency(aod), tx_v.col(l));
    coef(l, 0) = sqrt_tx_power_ * p.gain;
  }
  // Beam responses of every pair at once, through the Kronecker factors:
  // W^H a_r = (W_h^H a_h) .* (W_v^H a_v), and a_t^H F = conj(F_h^H a_h .* F_v^H a_v).
  MapXcd resp_h = view(&ws.resp_h, pair_cols, num_paths);
  MapXcd resp_v = view(&ws.resp_v, pair_cols, num_paths);
  MapXcd rx_resp = view(&ws.rx_resp, pair_cols, num_paths);
  MapXcd tx_resp = view(&ws.tx_resp, pair_cols, num_paths);
  if (num_paths > 0) {
    const Eigen::MatrixXcd& l_inv = out->whitening;
    resp_h.noalias() = plan.combinerHorizontal().adjoint() * rx_h;
    resp_v.noalias() = plan.combinerVertical().adjoint() * rx_v;
    resp_h.array() *= resp_v.array();
    for (int m = 0; m < num_pairs; ++m) {
      const Eigen::Index row = static_cast<Eigen::Index>(m) * ns;
      // breve W_m^H a_r = L_m^{-1} W_m^H a_r.
      rx_resp.middleRows(row, ns).noalias() =
          l_inv.middleCols(row, ns).lazyProduct(resp_h.middleRows(row, ns));
    }
    for (int l = 0; l < num_paths; ++l) rx_resp.col(l) *= coef(l, 0);
    resp_h.noalias() = plan.precoderHorizontal().adjoint() * tx_h;
    resp_v.noalias() = plan.precoderVertical().adjoint() * tx_v;
    tx_resp = (resp_h.array() * resp_v.array()).conjugate();
  }

  AcquisitionSearch* found = nullptr;
  int detected_lag = -1;
  if (search) {
    AcquisitionSearch& acq = ws.search;
    searchEnergy(paths, num_pairs, ns, clock_error_s, searchStart_rx_s(window), step, array, &ws,
                 &acq);
    found = &acq;
    // The search-back, at most what keeps the strongest path inside the window.
    const double back_s =
        std::min(options_.acquisition_search_back_s,
                 (options_.num_taps - 1) * acq.sample_period_s - options_.timing_guard_s);
    detected_lag = detectFirstArrival(
        acq, options_.acquisition_false_alarm_probability,
        static_cast<int>(std::floor(std::max(0.0, back_s) / acq.sample_period_s + 1e-9)));
    if (detected_lag < 0) {  // a miss: no timing, nothing measured this step
      out->window_start_rx_s = acq.start_rx_s;
      out->acquisition_missed = true;
      markUnmeasured(options_, layout_.shape.size(), out);
      if (diagnostics != nullptr) {
        fillDiagnostics(paths, acq.start_rx_s - clock_error_s, 0.0, regularised, *out, diagnostics);
        fillAcquisitionDiagnostics(paths, acq, detected_lag, clock_error_s, diagnostics);
      }
      return true;
    }
    start_rx_s = windowStartFromDetection(acq, detected_lag, options_.timing_guard_s);
  }
  const double t_off_s = start_rx_s - clock_error_s;  // true time of tap 0 (eq. chan_mod)
  out->window_start_rx_s = start_rx_s;
  out->y_whitened.resize(ns, static_cast<Eigen::Index>(num_pairs) * nq);

  // The pulse-delayed pilot sums Z_l = sum_d f_p(d T_s - tau_l) S_d (zeta^S of eq.
  // mult_element without sqrt(P_t)), tau_l = t_l - t_off.
  MapXcd delayed = view(&ws.delayed, ns, static_cast<Eigen::Index>(num_paths) * nq);
  ws.taps.resize(options_.num_taps);
  for (int l = 0; l < num_paths; ++l) {
    pulse_.taps(paths[l].delay_s - t_off_s, ws.taps);
    pilots_.delayedSum(ws.taps, delayed.middleCols(static_cast<Eigen::Index>(l) * nq, nq));
  }

  if (num_paths == 0) {
    out->y_whitened.setZero();
  } else {
    // rows(:, m L + l) = ((a_t,l^H F_m) Z_l)^T for all m at once: Z_l^T T_l with
    // T_l = [a_t,l^H F_1; ...; a_t,l^H F_M]^T (N_s x M), column l of tx_resp reshaped.
    MapXcd rows = view(&ws.rows, nq, static_cast<Eigen::Index>(num_pairs) * num_paths);
    for (int l = 0; l < num_paths; ++l) {
      const Eigen::Map<const Eigen::MatrixXcd> t_l(tx_resp.col(l).data(), ns, num_pairs);
      StridedMapXcd r_l(rows.data() + static_cast<Eigen::Index>(l) * nq, nq, num_pairs,
                        Eigen::OuterStride<>(static_cast<Eigen::Index>(nq) * num_paths));
      r_l.noalias() =
          delayed.middleCols(static_cast<Eigen::Index>(l) * nq, nq).transpose().lazyProduct(t_l);
    }
    // breve Y_m = sum_l (breve W_m^H a_r,l) sqrt(P_t) alpha_l (a_t,l^H F_m) Z_l, eq. (receive_mat).
    for (int m = 0; m < num_pairs; ++m) {
      out->y_whitened.middleCols(static_cast<Eigen::Index>(m) * nq, nq).noalias() =
          rx_resp.middleRows(static_cast<Eigen::Index>(m) * ns, ns)
              .lazyProduct(
                  rows.middleCols(static_cast<Eigen::Index>(m) * num_paths, num_paths).transpose());
    }
  }
  const double signal_energy = out->y_whitened.squaredNorm();
  if (options_.add_noise) {
    // Whitened noise breve n_m[q] = L_m^{-1} W_m^H n_m[q] ~ CN(0, sigma^2 I_{N_s}), drawn directly.
    std::mt19937_64 rng(noiseSeed(options_.seed, step.step, array));
    addComplexGaussian(noise_variance_w_, &rng, &out->y_whitened);
  }
  if (diagnostics != nullptr) {
    fillDiagnostics(paths, t_off_s, signal_energy, regularised, *out, diagnostics);
    if (found != nullptr)
      fillAcquisitionDiagnostics(paths, *found, detected_lag, clock_error_s, diagnostics);
  }
  return true;
}

double MeasurementSynthesizer::searchStart_rx_s(const ReceiveWindow& window) const {
  return std::isnan(window.search_start_rx_s) ? options_.acquisition_search_start_s
                                              : window.search_start_rx_s;
}

void MeasurementSynthesizer::searchEnergy(const std::vector<channel::Path>& paths, int num_pairs,
                                          int ns, double clock_error_s, double search_start_rx_s,
                                          const SynthesisStep& step, int array, Workspace* ws,
                                          AcquisitionSearch* search) const {
  // The correlator output of entry k = (pair m, receive stream r, pilot stream n) at lag d is
  //   z_k[d] = sum_l A_kl f_p(d T_s - tau_l) + noise,  A_kl = [breve W_m^H a_r,l]_r sqrt(P_t)
  //   alpha_l [a_t,l^H F_m]_n,  tau_l = t_l + clock error - s0,
  // for a synchronisation sequence of ideal autocorrelation and energy Q / N_s per stream (the
  // pilots' energy), so the noise is CN(0, sigma^2 N_s / Q). Its signal energy per lag is
  // f^T G f with G_ll' = sum_k conj(A_kl) A_kl' = sum_m (R_m^H R_m)_ll' (T_m^H T_m)_ll'.
  const int num_paths = static_cast<int>(paths.size());
  const int lags = options_.acquisition_search_lags;
  const double ts = options_.sample_period_s;
  search->start_rx_s = search_start_rx_s;
  search->sample_period_s = ts;
  search->entries_per_lag = num_pairs * ns * ns;
  search->noise_variance = noise_variance_w_ * ns / options_.num_pilots;
  search->energy.assign(static_cast<std::size_t>(lags), 0.0);
  if (num_paths > 0) {
    const Eigen::Index pair_cols = static_cast<Eigen::Index>(num_pairs) * ns;
    const Eigen::Map<const Eigen::MatrixXcd> rx_resp(ws->rx_resp.data(), pair_cols, num_paths);
    const Eigen::Map<const Eigen::MatrixXcd> tx_resp(ws->tx_resp.data(), pair_cols, num_paths);
    Eigen::MatrixXcd& g = ws->search_gram;
    g.setZero(num_paths, num_paths);
    for (int m = 0; m < num_pairs; ++m) {
      const Eigen::Index row = static_cast<Eigen::Index>(m) * ns;
      g.array() += (rx_resp.middleRows(row, ns).adjoint() * rx_resp.middleRows(row, ns)).array() *
                   (tx_resp.middleRows(row, ns).adjoint() * tx_resp.middleRows(row, ns)).array();
    }
    // Lags within the pulse's reach of each path (its tail beyond 40 T_s is below -90 dB).
    constexpr double kReachSamples = 40.0;
    std::vector<double>& tau = ws->search_tau;
    tau.resize(static_cast<std::size_t>(num_paths));
    for (int l = 0; l < num_paths; ++l)
      tau[static_cast<std::size_t>(l)] =
          paths[static_cast<std::size_t>(l)].delay_s + clock_error_s - search->start_rx_s;
    std::vector<double>& f = ws->search_pulse;
    std::vector<int>& active = ws->search_active;
    f.resize(static_cast<std::size_t>(num_paths));
    for (int d = 0; d < lags; ++d) {
      active.clear();
      for (int l = 0; l < num_paths; ++l) {
        const double dt = d * ts - tau[static_cast<std::size_t>(l)];
        if (std::abs(dt) > kReachSamples * ts) continue;
        f[static_cast<std::size_t>(l)] = pulse_.value(dt);
        active.push_back(l);
      }
      double e = 0.0;
      for (int i : active)
        for (int j : active)
          e += f[static_cast<std::size_t>(i)] * f[static_cast<std::size_t>(j)] * g(i, j).real();
      search->energy[static_cast<std::size_t>(d)] = std::max(e, 0.0);
    }
  }
  if (options_.add_noise) {
    // sum_k |s_k + n_k|^2 with n ~ CN(0, sigma_z^2 I_K) has the law of |sqrt(S) + n_1|^2 +
    // sigma_z^2 Gamma(K - 1, 1) (rotate the noise onto the signal's direction): two draws per
    // lag instead of K.
    std::mt19937_64 rng(searchSeed(options_.seed, step.step, array));
    std::normal_distribution<double> normal(0.0, std::sqrt(0.5 * search->noise_variance));
    const int k = search->entries_per_lag;
    std::gamma_distribution<double> rest(k > 1 ? k - 1 : 1, 1.0);
    for (double& e : search->energy) {
      const double re = std::sqrt(e) + normal(rng), im = normal(rng);
      e = re * re + im * im + (k > 1 ? search->noise_variance * rest(rng) : 0.0);
    }
  }
}

void MeasurementSynthesizer::fillAcquisitionDiagnostics(const std::vector<channel::Path>& paths,
                                                        const AcquisitionSearch& search, int lag,
                                                        double clock_error_s,
                                                        ArrayDiagnostics* d) const {
  // Truth side, after the decision: how the detected timing compares with the paths.
  d->acquisition_searched = true;
  d->acquisition_detected = lag >= 0;
  double strongest = 0.0;
  for (const channel::Path& p : paths) strongest = std::max(strongest, std::norm(p.gain));
  double first_s = std::numeric_limits<double>::infinity();
  for (const channel::Path& p : paths)
    if (std::norm(p.gain) >= kSignificantPathFraction * strongest)
      first_s = std::min(first_s, p.delay_s);
  if (lag < 0 || !std::isfinite(first_s)) return;
  const double detected_true_s = search.start_rx_s + lag * search.sample_period_s - clock_error_s;
  d->acquisition_timing_error_s = detected_true_s - first_s;
  // Late: the first significant path lies before the window's tap 0.
  d->acquisition_late_lock = first_s < d->window_offset_s;
}

bool MeasurementSynthesizer::synthesizeTapDomain(int array, const std::vector<channel::Path>& paths,
                                                 const BeamPlan& plan, const ReceiveWindow& window,
                                                 const SynthesisStep& step, ArrayMeasurements* out,
                                                 ArrayDiagnostics* diagnostics) const {
  if (plan.empty() || !planMatches(plan)) return false;
  const double clock_error_s = clock_.errorAt(step.time_s);
  const double start_rx_s = windowStart_rx_s(paths, window, clock_error_s);
  const double t_off_s = start_rx_s - clock_error_s;
  const int num_pairs = plan.numMeasurements();
  const int ns = plan.numStreams();
  const int nq = options_.num_pilots;
  const int nd = options_.num_taps;
  const int nr = layout_.shape.size();
  const int nt = bs_.shape.size();

  out->window_start_rx_s = start_rx_s;
  out->window_acquired = window.acquire;
  out->num_measurements = num_pairs;
  out->num_streams = ns;
  out->num_pilots = nq;
  out->precoders = plan.precoders();
  out->precoders_horizontal = plan.precoderHorizontal();
  out->precoders_vertical = plan.precoderVertical();
  out->combiners_horizontal = plan.combinerHorizontal();
  out->combiners_vertical = plan.combinerVertical();
  Workspace ws;
  const int regularised = whitenCombiners(plan, &ws, out);

  // Taps, eq. (chan_mod): H_d = sum_l alpha_l f_p(d T_s - (t_l - t_off)) a_r,l a_t,l^H.
  std::vector<Eigen::MatrixXcd> taps(nd, Eigen::MatrixXcd::Zero(nr, nt));
  Eigen::VectorXcd a_r(nr);
  Eigen::VectorXcd a_t(nt);
  Eigen::VectorXd p(nd);
  Eigen::MatrixXcd outer(nr, nt);
  for (const channel::Path& path : paths) {
    steeringVector(
        layout_.shape,
        egoLocalFromGlobal(layout_, array, step.heading_rad, {path.aoa_az_rad, path.aoa_el_rad}),
        a_r);
    steeringVector(bs_.shape, bsLocalFromGlobal(bs_, {path.aod_az_rad, path.aod_el_rad}), a_t);
    pulse_.taps(path.delay_s - t_off_s, p);
    outer.noalias() = a_r * a_t.adjoint();
    for (int d = 0; d < nd; ++d) taps[d] += (path.gain * p[d]) * outer;
  }

  // eq. (receive_mat): breve Y_m = breve W_m^H [H_0 F_m, ..., H_{N_d-1} F_m] sqrt(P_t) S.
  out->y_whitened.resize(ns, static_cast<Eigen::Index>(num_pairs) * nq);
  Eigen::MatrixXcd hf(nr, static_cast<Eigen::Index>(nd) * ns);
  Eigen::MatrixXcd whf(ns, static_cast<Eigen::Index>(nd) * ns);
  for (int m = 0; m < num_pairs; ++m) {
    for (int d = 0; d < nd; ++d) {
      hf.middleCols(static_cast<Eigen::Index>(d) * ns, ns).noalias() = taps[d] * plan.precoder(m);
    }
    whf.noalias() = out->combinerWhitened(m).adjoint() * hf;
    out->y_whitened.middleCols(static_cast<Eigen::Index>(m) * nq, nq).noalias() =
        sqrt_tx_power_ * (whf * delayed_pilots_);
  }
  const double signal_energy = out->y_whitened.squaredNorm();
  if (options_.add_noise) {
    // Per-antenna noise n_m[q] ~ CN(0, sigma^2 I_{N_r}), combined and whitened.
    std::mt19937_64 rng(noiseSeed(options_.seed, step.step, array));
    Eigen::MatrixXcd noise = Eigen::MatrixXcd::Zero(nr, nq);
    for (int m = 0; m < num_pairs; ++m) {
      noise.setZero();
      addComplexGaussian(noise_variance_w_, &rng, &noise);
      out->y_whitened.middleCols(static_cast<Eigen::Index>(m) * nq, nq).noalias() +=
          out->combinerWhitened(m).adjoint() * noise;
    }
  }
  if (diagnostics != nullptr) {
    fillDiagnostics(paths, t_off_s, signal_energy, regularised, *out, diagnostics);
  }
  return true;
}

}  // namespace canyon::radio
