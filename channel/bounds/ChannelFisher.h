#pragma once

#include <complex>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "channel/Path.h"
#include "channel/bounds/CrlbTypes.h"
#include "channel/bounds/FisherAlgebra.h"
#include "channel/radio/ArrayLayout.h"
#include "channel/radio/Measurements.h"
#include "channel/radio/RadioOptions.h"
#include "channel/radio/RaisedCosinePulse.h"
#include "channel/radio/Ura.h"

// Fisher information of one array's whitened pilot measurements about its paths (truth side:
// it takes the true paths). The model is the synthesizer's (eq. receive_mat, path domain):
//   breve Y_m = sum_l c_l r_{m,l} (t_{m,l} Z_l) + breve N_m,   c_l = sqrt(P_t) alpha_l,
//   r_{m,l} = L_m^{-1} W_m^H a_r(aoa_l),  t_{m,l} = a_t(aod_l)^H F_m,
//   Z_l = sum_d f_p(d T_s - tau_l) S_d,   breve N_m ~ CN(0, sigma^2 I)  (whitened),
// so by Slepian-Bangs J = (2 / sigma^2) Re{(d mu / d theta)^H (d mu / d theta)}, theta per path
// = [tau, aoa_az, aoa_el, aod_az, aod_el, Re alpha, Im alpha]. Every derivative of mu_m is an
// outer product x y^T of a receive-side N_s-vector (r or its angle derivatives) and a Q-row
// (t Z, t dZ/dtau, or the AoD derivatives of t times Z), so the Gram matrix is a sum over m of
// products of small inner products; the N_r x N_t x N_d taps are never formed.
namespace canyon::bounds {

/// One path as the measurement model takes it: local angles, delay from the window start.
struct LocalPath {
  std::complex<double> gain{0.0, 0.0};
  double delay_in_window_s = 0.0;
  radio::Direction aoa_local;  ///< at the ego array
  radio::Direction aod_local;  ///< at the BS array
};

struct ChannelFisherOptions {
  /// Paths whose noise-free energy in the whitened measurements, sum |c r t Z|^2 / sigma^2, is
  /// below this are left out of the Fisher information (they cannot be estimated; their bound
  /// is reported as none), >= 0. Default 1 (0 dB over a whole step's M N_s Q samples).
  double min_path_energy_snr = 1.0;
  /// Paths whose energy is more than this below the array's strongest path's are left out too,
  /// dB, > 0 (inf: none). Their information and their coupling to the others scale with their
  /// energy; leaving a path out treats it as known, so the bound stays a lower bound. Default
  /// 40 dB (the cost of the information grows with the square of the paths kept).
  double max_below_strongest_db = 40.0;
  /// At most this many paths (the most energetic) per array enter the information, >= 0 (0: no
  /// limit). Leaving the others out treats them as known, so the bound stays a lower bound.
  /// Default 12, the authors' export's paths per array: with diffuse scattering and
  /// diffraction our tracer gives 20-25 paths per array within 40 dB, and the cost grows with
  /// the cube of the paths kept (16 ms per step for the bound alone in the default run).
  int max_paths = 12;
  /// How the informations are inverted (FisherAlgebra.h). Default Cholesky, with the spectrum
  /// only for nearly singular ones: the same bounds to rounding as kSpectral, in a fifth of the
  /// time (the eigenvectors of the 60 x 60 equivalent information were most of the bound's cost).
  FisherInverse inverse = FisherInverse::kCholesky;

  bool IsValid(std::string* why) const;
};

class ChannelFisher {
 public:
  /// Throws std::invalid_argument naming the field for invalid options.
  ChannelFisher(const radio::RadioOptions& radio, const ChannelFisherOptions& options = {});

  const ChannelFisherOptions& options() const { return options_; }

  /// The true paths of `array` as the model takes them: AoA local by heading and array yaw,
  /// AoD by the BS boresight, delay from t_off_s (true time of tap 0: window start on the
  /// receiver's clock minus the clock error).
  static std::vector<LocalPath> localPaths(const std::vector<channel::Path>& paths, int array,
                                           double heading_rad, double t_off_s,
                                           const radio::BsArray& bs,
                                           const radio::EgoArrayLayout& layout);

  /// Full Fisher information of every path in `paths` (7 per path, in the order [delay_s,
  /// aoa_az, aoa_el, aod_az, aod_el, Re alpha, Im alpha]; s and rad) from the array's
  /// measurements `m` (their beams, whitening) and the common part of `all` (S, sqrt(P_t),
  /// sigma^2). `m` must carry the Kronecker factors of its beams.
  Eigen::MatrixXd fullInformation(const std::vector<LocalPath>& paths,
                                  const radio::ArrayMeasurements& m,
                                  const radio::Measurements& all) const;

  /// Scratch of the information's per-pair products (a few MB at M = 40 and 12 paths), grown to
  /// the largest size seen: a caller that passes the same one every step does not allocate
  /// (allocations of that size were page-faulted afresh on every call). One per concurrent
  /// caller.
  struct Workspace {
    Eigen::VectorXcd rx, tx, x_gram, y_gram, k_all, t_atom, ku;
  };

  /// Noise-free whitened measurements of `paths` (N_s x M Q, as ArrayMeasurements::y_whitened).
  Eigen::MatrixXcd mean(const std::vector<LocalPath>& paths, const radio::ArrayMeasurements& m,
                        const radio::Measurements& all) const;

  /// The paths with enough energy, their equivalent information (gains as nuisance) and the
  /// per-path bounds. An array that was not measured (M = 0) gives empty information.
  ArrayChannelFisher compute(const std::vector<LocalPath>& paths, const radio::ArrayMeasurements& m,
                             const radio::Measurements& all, Workspace* workspace = nullptr) const;

 private:
  /// The factors of every derivative, for the paths `use` (P of them):
  ///   rx ((3P) x (M N_s)): per pair the whitened r, dr/daz, dr/del (N_s each),
  ///   tx ((3P) x (M N_s)): per pair the rows t = a_t^H F_m, dt/daz, dt/del,
  ///   z ((2P N_s) x Q): Z_l and dZ_l / d(tau / T_s).
  struct Atoms {
    Eigen::MatrixXcd rx, tx, z;
  };
  /// Without `derivatives` only r, t and Z are filled (the rest stays zero).
  Atoms atoms(const std::vector<LocalPath>& paths, const std::vector<int>& use,
              const radio::ArrayMeasurements& m, const radio::Measurements& all,
              bool derivatives) const;
  Eigen::MatrixXd information(const std::vector<LocalPath>& paths, const std::vector<int>& use,
                              const Atoms& atoms, const radio::ArrayMeasurements& m,
                              const radio::Measurements& all, Workspace* workspace) const;

  ChannelFisherOptions options_;
  radio::RaisedCosinePulse pulse_;
  int num_taps_;
};

}  // namespace canyon::bounds
