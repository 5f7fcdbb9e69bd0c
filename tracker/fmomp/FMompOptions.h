#pragma once

#include <string>

#include "channel/radio/BeamPlan.h"
#include "channel/radio/Constants.h"

// Options of the F-MOMP channel estimator (paper Sec. III-A, Algorithm 1) and of its
// ground-truth-free initial acquisition (docs/fmomp.md). Defaults are the paper's Sec. IV-A.
namespace canyon::tracker {

/// Largest N_est the preallocated workspaces support.
inline constexpr int kMaxFMompPaths = 16;
/// Largest g_k (neighbours per side of a reduced dictionary) the workspaces support.
inline constexpr int kMaxNeighbours = 24;

struct FMompOptions {
  // --- Algorithm 1 -----------------------------------------------------------------------
  int num_paths = 5;         ///< N_est, paths estimated per array and step, [1, kMaxFMompPaths]
  int num_iterations = 4;    ///< N_iter, alternating-maximisation rounds per path, >= 1
  int delay_neighbours = 8;  ///< g_1: the reduced delay dictionary has 2 g_1 + 1 atoms, [1, 24]
  int angle_neighbours = 8;  ///< g_2..g_5 of the four angle dictionaries, [1, 24]

  // --- Full dictionaries (grids) ---------------------------------------------------------
  /// Delay grid step, s, > 0; T_s must be an integer multiple of it (window moves are whole
  /// samples, so supports shift by whole grid steps).
  double delay_step_s = 0.25e-9;
  /// Angle grid step, rad, in (0, 5 deg]. Atom j of a vertical dictionary has spatial
  /// frequency sin(j step) (elevation j step); atom j of a horizontal dictionary has spatial
  /// frequency sin(j step) (the azimuth j step seen at elevation 0).
  double angle_step_rad = degToRad(0.25);
  double delay_min_s = 0.0;  ///< first delay atom, from the window start, s, >= -(N_d-1) T_s
  /// Last delay atom, s; < 0 means (N_d - 1) T_s. Must exceed delay_min_s.
  double delay_max_s = -1.0;
  /// BS sector and ego field of view: the acquisition's coarse grids cover exactly these, the
  /// full fine dictionaries these widened by `dictionary_margin_rad`. Also the initial-access
  /// beams' sector, so beams and dictionaries agree.
  radio::InitialAccessBeamOptions sector;
  double dictionary_margin_rad = degToRad(5.0);  ///< widening of the full dictionaries, rad, >= 0
  /// Widening of the AoA elevation dictionary instead, rad, >= 0: the sector's +-30 deg widened
  /// to +-65 deg. Scatterers near the car (the ground next to it, facades above it) arrive
  /// outside the initial-access field of view: in the authors' ds1, 3.2 % of the true paths
  /// within 20 dB of an array's strongest lie below -35 deg and 5.9 % above +35 deg, 0.04 %
  /// beyond +-65 deg. With the 5 deg margin they were estimated pinned at the dictionary's
  /// edge, 10 deg off. The searches (acquisition, births) still scan the sector only; tracking
  /// windows follow a path beyond it.
  double aoa_el_dictionary_margin_rad = degToRad(35.0);

  // --- Acquisition (no prior) --------------------------------------------------------------
  /// M of the initial-access plan the tracker asks for; 0: RadioOptions::
  /// num_measurements_acquisition. >= 0.
  int acquisition_measurements = 0;
  /// M of the tracking plans; 0: RadioOptions::num_measurements. >= 0.
  int tracking_measurements = 0;
  /// Coarse delay grid step, s: a multiple of delay_step_s, > 0.
  double acquisition_delay_step_s = 0.5e-9;
  /// Coarse angle grids are spaced 2 / (N * oversampling) in spatial frequency (N elements of
  /// the array dimension), over the sector; >= 1.
  double acquisition_oversampling = 2.0;
  int acquisition_delay_candidates = 1;  ///< coarse delays kept per path, [1, 8]
  /// Coarse AoD x AoA pairs kept (refined) per coarse delay, [1, 8].
  int acquisition_aod_candidates = 2;
  /// Stride of the first refinement level, in fine grid steps (the second level has stride
  /// 1), >= 1.
  int acquisition_refine_stride = 4;
  int acquisition_refine_neighbours = 8;  ///< g of both refinement levels, [1, 24]
  int acquisition_iterations = 4;         ///< alternating-maximisation rounds per level, >= 1
  /// Re-centrings of a refinement level whose optimum fell on the window's edge, >= 0.
  int acquisition_recentre_rounds = 3;

  /// Report each path's delay off the grid: the vertex of the parabola through the
  /// correlation |xi^H gamma_res|^2 / ||xi||^2 at the selected delay atom and its two
  /// neighbours (last delay sweep), within half a grid step. The supports (and so the priors
  /// and the least squares) stay on the grid; only delay_in_window_s / delay_rx_s move. With a
  /// 0.25 ns grid the on-grid error alone is uniform in +-0.125 ns: 0.1 ns at p80. Noise free,
  /// one path: within 0.055 steps; several paths: the later (weaker) paths, still in the
  /// residual when a slot's delay is swept, tilt its parabola (up to 0.15 steps in
  /// FMompTest.NoiseFreeOnGridPathsRecoveredExactly).
  bool subgrid_delay = true;

  // --- Detection -----------------------------------------------------------------------------
  /// A path is detected when the energy it explains (its orthogonalised atom's share of the
  /// measurements, Alg. 1 line 26) is at least this far above sigma^2, dB, finite.
  double detection_snr_db = 14.0;
  /// A selected atom whose cosine with the span of the atoms already selected exceeds this is a
  /// duplicate of them: left out of the least squares and not detected, (0, 1).
  double max_atom_coherence = 0.95;
  /// Modelling residue: an off-grid path leaves a residual (mostly in the delay dimension,
  /// -12 dB at half a delay step) that later atoms pick up as weak ghosts next to it. A path
  /// whose atom's cosine with a stronger path's atom is at least `ghost_coherence` and that
  /// explains at least `ghost_relative_db` less energy than it is such a ghost: not detected.
  double ghost_coherence = 0.03;    ///< (0, 1)
  double ghost_relative_db = 15.0;  ///< dB, >= 0
  /// Paths explaining this much less energy than the strongest are not detected, dB, > 0.
  double dynamic_range_db = 35.0;

  /// True when every field is in range; otherwise false and, when `why` is not null, a message
  /// naming the first bad field, its value and its allowed range.
  bool IsValid(std::string* why) const;
};

}  // namespace canyon::tracker
