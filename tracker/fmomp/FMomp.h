#pragma once

#include <array>
#include <complex>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "channel/radio/ArrayLayout.h"
#include "channel/radio/Measurements.h"
#include "channel/radio/Pilots.h"
#include "channel/radio/RadioOptions.h"
#include "channel/radio/RaisedCosinePulse.h"
#include "tracker/fmomp/ChannelEstimate.h"
#include "tracker/fmomp/FMompGrid.h"
#include "tracker/fmomp/FMompOptions.h"
#include "tracker/fmomp/GrowBuffer.h"

// F-MOMP channel estimation for one ego array (paper Sec. III-A, Algorithm 1), and the
// coarse-to-fine search of the full dictionaries that replaces the prior when there is none
// (initial acquisition, re-acquisition, path birth). docs/fmomp.md has the equations.
//
// Measurements (eq. receive_mat), m = 1..M, q = 1..Q:
//   breve y_m[q] = sum_l alpha_l [zeta^S_q(j_1)^T zeta^F_m(j_2, j_3)] zeta^W_m(j_4, j_5) + noise,
//   zeta^S_q(j_1)     = sqrt(P_t) [s[q], s[q-1], ..., s[q-N_d+1]] p(t_{j_1})   (N_s),
//   zeta^F_m(j_2,j_3) = F_m^T conj(a_t(v_{j_2}, u_{j_3}))                     (N_s),
//   zeta^W_m(j_4,j_5) = breve W_m^H a_r(v_{j_4}, u_{j_5})                      (N_s),
// so the column of Upsilon Psi of support j is (eq. mult_element, Alg. 1 line 18)
//   xi_j = vec((Xi^S_{j_1} Xi^F_{j_2,j_3}) (.) Xi^W_{j_4,j_5}),
//   Xi^S = [zeta^S_1^T; ...; zeta^S_Q^T] (Q x N_s), Xi^F = [zeta^F_1, ..., zeta^F_M] (N_s x M),
//   Xi^W = [zeta^W_1, ..., zeta^W_M] (N_s x M), (.) the Khatri-Rao product,
// laid out here as an N_s x (M Q) matrix whose column m Q + q - 1 is the block of (q, m), the
// layout of ArrayMeasurements::y_whitened.
namespace canyon::tracker {

/// Initialisation of one path slot: Alg. 1 line 5 (j-hat^(tau_n) <- j-hat^(tau_{n-1})) when
/// valid; otherwise the slot is filled by the full-dictionary search.
struct PathPrior {
  Support support{};
  bool valid = false;
};

/// Work done by the last estimate() (for tests, benchmarks and the docs' operation counts).
struct FMompStats {
  int rounds = 0;       ///< alternating-maximisation rounds (all slots)
  int sweeps = 0;       ///< one-dimension sweeps
  int line_fills = 0;   ///< zeta^F / zeta^W table lines computed
  int searches = 0;     ///< full-dictionary searches (acquisition / birth slots)
  int refinements = 0;  ///< refined search candidates
};

class FMomp {
 public:
  /// `options` and `radio` must be valid (asserted). The shapes are the BS and ego URAs.
  FMomp(const FMompOptions& options, const radio::RadioOptions& radio,
        const radio::UraShape& bs_shape = radio::BsArray{}.shape,
        const radio::UraShape& ego_shape = radio::EgoArrayLayout{}.shape);

  const FMompOptions& options() const { return options_; }
  const FMompGrid& grid() const { return grid_; }
  const radio::UraShape& bsShape() const { return bs_shape_; }
  const radio::UraShape& egoShape() const { return ego_shape_; }
  int numStreams() const { return ns_; }
  int numPilots() const { return nq_; }
  int numTaps() const { return nd_; }

  /// Algorithm 1 on one array's measurements: slot n = 0..N_est-1 is initialised from
  /// priors[n] when it exists and is valid (reduced dictionaries of 2 g_k + 1 atoms about it,
  /// N_iter rounds of alternating maximisation), otherwise found by the coarse-to-fine search;
  /// after each slot, least squares on all selected atoms and residual update. Writes the N_est
  /// paths into `out`. Once warmed up by a call with measurements of the same sizes (and, for
  /// the search, a call that searched), a call does not allocate.
  FMompStatus estimate(const radio::ArrayMeasurements& measurements, double sqrt_tx_power,
                       double noise_variance_w, std::span<const PathPrior> priors,
                       ArrayChannelEstimate* out);
  /// No prior: every slot from the search (initial acquisition).
  FMompStatus acquire(const radio::ArrayMeasurements& measurements, double sqrt_tx_power,
                      double noise_variance_w, ArrayChannelEstimate* out) {
    return estimate(measurements, sqrt_tx_power, noise_variance_w, {}, out);
  }

  /// xi_j (Alg. 1 line 18) of support `j` on `measurements`, N_s x (M Q) as described above,
  /// computed through the factors zeta^S, zeta^F, zeta^W. False on bad input.
  bool xi(const radio::ArrayMeasurements& measurements, double sqrt_tx_power, const Support& j,
          Eigen::MatrixXcd* out);

  const FMompStats& lastStats() const { return stats_; }

  /// p(t_{j_1}) = [f_p(d T_s - t_{j_1})]_{d=0..N_d-1}, the delay atom (column of A_d).
  void delayAtom(int j1, Eigen::Ref<Eigen::VectorXd> out) const;

  /// Sizes of the coarse acquisition grids: BS horizontal, BS vertical, ego horizontal, ego
  /// vertical (spatial-frequency cells over the sector, spaced 2 / (N oversampling)).
  std::array<int, 4> coarseGridSizes() const;

 private:
  static constexpr int kMaxWindow = 2 * kMaxNeighbours + 1;
  static constexpr int kMaxSearchCandidates = 64;

  struct SearchCandidate {
    Support support{};
    double score = 0.0;
  };
  struct Slot {
    Support support{};
    double score = 0.0;
    double energy = 0.0;  ///< |<b_n, gamma>|^2 of its orthonormalised atom
    int basis = -1;       ///< index in the orthonormal basis, -1 when left out
    bool duplicate = false;
    PathOrigin origin = PathOrigin::kTracked;
    double delay_offset = 0.0;  ///< sub-grid delay, grid steps, [-0.5, 0.5]
  };

  bool load(const radio::ArrayMeasurements& measurements, double sqrt_tx_power);
  /// Xi^S, K and conj(K)^{-1} of fine delay atom d (index from the grid's first atom).
  Eigen::Map<const Eigen::MatrixXcd> xisOf(int d) const;
  Eigen::Map<const Eigen::MatrixXcd> kOf(int d) const;
  Eigen::Map<const Eigen::MatrixXcd> kicOf(int d) const;
  void setPower(double sqrt_tx_power);

  // Reduced dictionaries: candidates j_k = centre_k + stride_k i, |i| <= half_k, in the grid.
  void setWindows(const Support& centre, const std::array<int, kNumDims>& stride,
                  const std::array<int, kNumDims>& half);
  bool onWindowEdge() const;
  /// Alternating maximisation (Alg. 1 lines 15-21) from the window centres; returns the best
  /// normalised correlation and leaves the optimum in *j.
  double alternate(Support* j, int max_rounds);
  int sweep(int dim, double* best_score);
  template <int NS>
  int sweepNs(int dim, double* best_score);
  // Sweeps of one dimension, templated on N_s (fixed-size inner products for N_s = 2, 4).
  template <int NS>
  int sweepDelay(double* best_score);
  /// Sub-grid offset of the last delay sweep's optimum, grid steps (0 without both neighbours).
  double last_delay_offset_ = 0.0;
  template <int NS>
  int sweepAod(int dim, double* best_score);
  template <int NS>
  int sweepAoa(int dim, double* best_score);
  bool excluded(const Support& j) const;

  // Factor tables of the current windows (Alg. 1 lines 12-14), filled lazily by lines.
  const std::complex<double>* zfEntry(int p2, int p3) const;
  const std::complex<double>* zwEntry(int p4, int p5) const;
  const double* zwSqEntry(int p4, int p5) const;  ///< ||zeta^W_m||^2, m = 1..M
  void storeZwNorms(int entry);
  /// Fills the table entries of window atom p of angle dimension `dim` with every window atom
  /// of the other dimension of its side (one "line" of zeta^F or zeta^W).
  void ensureLine(int dim, int p);
  // Separable beams (ArrayMeasurements' Kronecker factors): zeta^F_mn(v, u) = h_mn(v) v_mn(u)
  // with h(v) = F_h^T conj(a(v)), v(u) = F_v^T conj(a(u)), and zeta^W_m(v, u) = L_m^{-1}
  // (W_h^H a(v) .* W_v^H a(u))_m: O(N^x + N^y) per entry instead of O(N_x N_y).
  /// 1-D responses (M N_s) of window atom p of angle dimension `dim`, computed once per window.
  const std::complex<double>* response1d(int dim, int p);
  void separableZf(int p2, int p3);  ///< table entry (p2, p3) from the 1-D responses
  void separableZw(int p4, int p5);
  /// out_m = L_m^{-1} x_m for every m (x and out M N_s; may alias).
  void whiten(const std::complex<double>* x, std::complex<double>* out) const;
  template <int NS>
  void computeUt(const std::complex<double>* zw);  // ut = [R_m^T conj(zeta^W_m)]_m, Q x M

  // Direct factors of one support (for xi and the least squares).
  void zetaF(int j2, int j3, std::complex<double>* out);  // M N_s
  void zetaW(int j4, int j5, std::complex<double>* out);  // M N_s
  /// xi_j into `out` (N_s x M Q), from the given zeta^F / zeta^W entries or computed directly.
  void buildXi(const Support& j, std::complex<double>* out,
               const std::complex<double>* zf_table_entry = nullptr,
               const std::complex<double>* zw_table_entry = nullptr);
  template <int NS>
  void buildXiT(int j1, const std::complex<double>* zf, const std::complex<double>* zw,
                std::complex<double>* out);

  // Least squares by modified Gram-Schmidt on the selected atoms (Alg. 1 lines 25-26).
  /// `from_tables`: j is the optimum of the current windows (its factors are tabulated).
  bool addAtom(const Support& j, Slot* slot, bool from_tables = false);
  void solveGains(std::array<std::complex<double>, kMaxFMompPaths>* gains) const;

  // Full-dictionary search (acquisition and birth).
  void ensureCoarseTables();
  int searchCandidates(std::array<SearchCandidate, kMaxSearchCandidates>* out);
  template <int NS>
  int searchCandidatesT(std::array<SearchCandidate, kMaxSearchCandidates>* out);
  /// Alternating maximisation about *j with angle atoms every `angle_stride` fine steps,
  /// re-centred while the optimum is on the window's edge.
  double refine(Support* j, int angle_stride);

  void writeOutput(const radio::ArrayMeasurements& measurements, double noise_variance_w,
                   ArrayChannelEstimate* out);

  FMompOptions options_;
  FMompGrid grid_;
  radio::UraShape bs_shape_;
  radio::UraShape ego_shape_;
  int ns_;
  int nq_;
  int nd_;
  int nt_;
  int nr_;
  int num_delays_;
  radio::RaisedCosinePulse pulse_;
  radio::Pilots pilots_;

  // Xi^S of every fine delay atom (Q x N_s each), K = Xi^S^H Xi^S and conj(K)^{-1}, first
  // without sqrt(P_t), then scaled for the current measurements.
  Eigen::MatrixXcd xis_unit_;
  Eigen::MatrixXcd k_unit_;
  Eigen::MatrixXcd kic_unit_;
  Eigen::MatrixXcd xis_;
  Eigen::MatrixXcd k_;
  Eigen::MatrixXcd kic_;
  double scaled_sqrt_pt_ = -1.0;
  // Coarse delay grid of the search and [conj(Xi^S_{j_1}), ...] over it (Q x N_s n).
  std::vector<int> coarse_delays_;
  Eigen::MatrixXcd xis_coarse_conj_unit_;
  Eigen::MatrixXcd xis_coarse_conj_;

  // Coarse grids (spatial frequencies) and their steering matrices.
  std::vector<double> coarse_bs_v_;
  std::vector<double> coarse_bs_u_;
  std::vector<double> coarse_ego_v_;
  std::vector<double> coarse_ego_u_;
  Eigen::MatrixXcd coarse_bs_v_conj_;    ///< cols_t x n: conj(a(v))
  Eigen::MatrixXcd coarse_bs_u_conj_;    ///< rows_t x n: conj(a(u))
  Eigen::MatrixXcd coarse_ego_v_steer_;  ///< cols_r x n: a(v)
  Eigen::MatrixXcd coarse_ego_u_steer_;  ///< rows_r x n: a(u)
  Eigen::MatrixXcd coarse_ego_u_conj_;   ///< rows_r x n: conj(a(u))

  // Current measurements.
  int m_ = 0;
  int mns_ = 0;
  int mq_ = 0;
  const std::complex<double>* f_ = nullptr;      ///< [F_1..F_M], N_t x M N_s
  const std::complex<double>* w_ = nullptr;      ///< [breve W_1..], N_r x M N_s
  const std::complex<double>* gamma_ = nullptr;  ///< breve Y, N_s x M Q
  // Kronecker factors (null when the measurements have none): F_h, F_v, W_h, W_v, M N_s
  // columns each, and [L_1^{-1}, ..., L_M^{-1}].
  bool separable_ = false;
  const std::complex<double>* fh_ = nullptr;
  const std::complex<double>* fv_ = nullptr;
  const std::complex<double>* wh_ = nullptr;
  const std::complex<double>* wv_ = nullptr;
  const std::complex<double>* l_inv_ = nullptr;
  GrowBuffer<std::complex<double>> ft_;   ///< F permuted: (c, (mn, r))
  GrowBuffer<std::complex<double>> wt_;   ///< breve W permuted
  GrowBuffer<std::complex<double>> res_;  ///< gamma_res, N_s x M Q

  // Windows of the current path.
  std::array<std::array<int, kMaxWindow>, kNumDims> cand_{};
  std::array<int, kNumDims> ncand_{};
  std::array<int, kNumDims> pos_{};
  std::array<int, kNumDims> centre_pos_{};
  std::array<int, kNumDims> stride_{};
  GrowBuffer<std::complex<double>> steer_[kNumDims];  ///< window steering matrices
  GrowBuffer<std::complex<double>> zf_table_;         ///< (p3 n2 + p2) -> zeta^F, M N_s each
  GrowBuffer<std::complex<double>> zw_table_;         ///< (p5 n4 + p4) -> zeta^W
  std::array<bool, kMaxWindow * kMaxWindow> zf_valid_{};
  std::array<bool, kMaxWindow * kMaxWindow> zw_valid_{};
  GrowBuffer<std::complex<double>> resp1d_[kNumDims];  ///< window atom p at p M N_s
  std::array<std::array<bool, kMaxWindow>, kNumDims> resp1d_valid_{};
  GrowBuffer<std::complex<double>> resp_tmp_;  ///< M N_s
  GrowBuffer<double> zw_sq_table_;             ///< per zeta^W entry: ||zeta^W_m||^2 (M)
  GrowBuffer<double> zf_q_table_;              ///< per zeta^F entry: zeta^F_m^H K zeta^F_m (M) ...
  std::array<int, kMaxWindow * kMaxWindow> zf_q_key_{};  ///< ... for this j_1 (-1: none)
  GrowBuffer<std::complex<double>> line_;
  GrowBuffer<std::complex<double>> entries_;
  Eigen::VectorXcd steer_1d_;

  // Sweep workspaces.
  GrowBuffer<std::complex<double>> ut_;   ///< Q x M
  GrowBuffer<std::complex<double>> e_;    ///< Q x N_s
  GrowBuffer<std::complex<double>> wtm_;  ///< N_s x M
  GrowBuffer<std::complex<double>> c_;    ///< Q x M
  GrowBuffer<std::complex<double>> cx_;   ///< Q x M (buildXi)
  GrowBuffer<std::complex<double>> h_;    ///< N_s x M
  GrowBuffer<std::complex<double>> kz_;   ///< N_s x M
  GrowBuffer<std::complex<double>> zb_;   ///< N_s x M
  GrowBuffer<double> beta_;               ///< M
  GrowBuffer<double> kappa_;              ///< M
  // Quantities shared by the sweeps of a round, valid while their key (the generation, bumped
  // by new windows and residual updates, and the indices they depend on) is unchanged.
  int generation_ = 0;
  std::array<int, 3> ut_key_{-1, 0, 0};
  std::array<int, 4> wt_key_{-1, 0, 0, 0};
  std::array<int, 4> aoa_key_{-1, 0, 0, 0};

  // Selected supports and the Gram-Schmidt basis.
  std::array<Support, kMaxFMompPaths> selected_{};
  int num_selected_ = 0;
  GrowBuffer<std::complex<double>> basis_;  ///< N_s x M Q per basis vector
  GrowBuffer<std::complex<double>> xi_;     ///< N_s x M Q
  GrowBuffer<std::complex<double>> zf_direct_;
  GrowBuffer<std::complex<double>> zw_direct_;
  Eigen::VectorXcd a_t_;
  Eigen::VectorXcd a_r_;
  int num_basis_ = 0;
  Eigen::Matrix<std::complex<double>, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxFMompPaths,
                kMaxFMompPaths>
      r_;  ///< Gram-Schmidt R: xi_n = sum_k r_(k, n) b_k
  std::array<std::complex<double>, kMaxFMompPaths> y_{};  ///< <b_k, gamma>
  std::array<Slot, kMaxFMompPaths> slots_{};
  FMompStats stats_;

  // Search workspaces.
  bool coarse_ready_ = false;
  GrowBuffer<std::complex<double>> zfc_;       ///< M N_s x n_tx coarse
  GrowBuffer<std::complex<double>> coarse_h_;  ///< M N_s x n_v: 1-D responses (separable)
  GrowBuffer<std::complex<double>> coarse_v_;  ///< M N_s x n_u
  GrowBuffer<std::complex<double>> zwc_;       ///< M N_s x n_rx coarse
  GrowBuffer<double> zwc_sq_;                  ///< M x n_rx: ||zeta^W_m||^2
  GrowBuffer<std::complex<double>> rp_;        ///< (N_s M) x Q: rows (m, n) of the residual
  GrowBuffer<std::complex<double>> g_;     ///< (N_s M) x (N_s n_delays): G_m of every coarse delay
  GrowBuffer<std::complex<double>> gk_;    ///< (N_s M) x N_s
  GrowBuffer<std::complex<double>> hh_;    ///< M N_s x n_tx: h_m(t) = G_m conj(zeta^F_m(t))
  GrowBuffer<double> kap_;                 ///< M x n_tx: ||Xi^S zeta^F_m(t)||^2
  GrowBuffer<std::complex<double>> corr_;  ///< n_rx x n_tx
  GrowBuffer<std::complex<double>> wtr_;   ///< breve W^T, M N_s x N_r
  GrowBuffer<std::complex<double>> gg_;    ///< N_r x n_tx: g(t) = breve W h(t)
  GrowBuffer<std::complex<double>> t1_;    ///< cols_r x n_u
  GrowBuffer<double> nrm_;                 ///< n_rx x n_tx
  std::vector<double> delay_scores_;
  std::vector<double> pair_scores_;
};

}  // namespace canyon::tracker
