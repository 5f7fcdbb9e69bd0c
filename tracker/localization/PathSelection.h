#pragma once

#include <limits>
#include <string>
#include <vector>

#include "tracker/localization/LocalizationTypes.h"

// LOS / first-order path selection of Sec. III-C, before the WLS of eq. (loc_WLS).
//
// Height rule. With the array height known, [r_v]_3 = h_v, the z row of eq. (geo_formu),
//     h_v + d^theta_l [theta_l]_3 = [r_B]_3 + d^phi_l [phi_l]_3,
// and eq. (time_formu), d^theta_l + d^phi_l = R_l, give
//     d^theta_l = ([phi_l]_3 R_l + [r_B]_3 - h_v) / ([phi_l]_3 + [theta_l]_3) =: N_l / D_l.
// R_l = v_c (t-hat_l + t-hat_off) is the path length. In this product's terms (LocalizationTypes.h)
// t-hat_l = delay_rx and t_off = -e (receiver clock error), so
//     R_l = v_c delay_rx + v_c t-hat_off = pseudo_range_m + c_t_off_m.
// The paper uses the initial-access offset t-hat_off^(tau_0) and discards path l when
// d^theta_l <= [r_B]_3; it also discards |alpha_l| <= |alpha_th|.
//
// D_l vanishes for every path that stays in a vertical plane (LOS, reflections off vertical
// walls: theta^el = -phi^el), and then N_l = 0 too if the path is consistent: the ratio is 0/0 and
// the paper's bound is meaningless. HeightRule::kConsistency (default) therefore tests the z
// equation itself: the path is kept when some scatter distance d in [d_min, R_l] satisfies it
// to within `height_tolerance_m`,
//     min_{d in [d_min, R_l]} | d D_l - N_l | <= height_tolerance_m,
// which equals the paper's rule (d-hat = N/D > d_min, plus d-hat <= R_l) when D_l is well away
// from 0 and the tolerance is 0, and for D_l -> 0 becomes the delay-elevation consistency
// |N_l| = |[phi_l]_3 R_l - (h_v - [r_B]_3)| <= tol (the BS elevation must match the path length).
// HeightRule::kPaper is the literal rule, with the paper's pseudo scattering point d = R_l / 2
// when |D_l| < degenerate_denominator. docs/localization.md discusses which paths each rejects.
namespace canyon::tracker {

struct ArrayChannelEstimate;  // tracker/fmomp/ChannelEstimate.h

enum class HeightRule {
  kOff,          ///< no height rule
  kPaper,        ///< discard when d-hat = N/D <= d_min (Sec. III-C, literal)
  kConsistency,  ///< discard when the z equation has no solution d in [d_min, R] within tol
};

const char* toString(HeightRule rule);

struct PathSelectionOptions {
  /// |alpha_th|: paths with |alpha-hat| <= this are discarded; linear amplitude, >= 0
  /// (0 keeps every path).
  double min_gain_abs = 0.0;
  /// Paths more than this below the strongest path (of all arrays) are discarded, dB, > 0;
  /// infinity keeps all.
  double max_below_strongest_db = std::numeric_limits<double>::infinity();
  HeightRule height_rule = HeightRule::kConsistency;
  /// d_min, the smallest accepted distance from the ego array to the scatterer, m; < 0 means
  /// the paper's bound [r_B]_3.
  double min_scatter_distance_m = -1.0;
  /// kConsistency: largest accepted |d D - N|, the z-equation residual, m, >= 0.
  double height_tolerance_m = 1.0;
  /// kPaper: |D| below which the path is taken as LOS-like and d-hat = R / 2, > 0.
  double degenerate_denominator = 0.02;

  bool IsValid(std::string* why) const;
};

/// The height rule's quantities for one path.
struct HeightRuleEvaluation {
  double range_m = 0.0;      ///< R_l = pseudo range + v_c t_off, m
  double numerator_m = 0.0;  ///< N_l = [phi]_3 R_l + [r_B]_3 - h_v, m
  double denominator = 0.0;  ///< D_l = [phi]_3 + [theta]_3
  bool degenerate = false;   ///< |D_l| small: vertical-plane path, d-hat undetermined
  double d_theta_m = 0.0;    ///< d-hat^theta_l (N/D, or the kPaper pseudo point R/2), m
  double residual_m = 0.0;   ///< kConsistency residual min |d D - N| over [d_min, R], m
  bool pass = true;
};

HeightRuleEvaluation evaluateHeightRule(const GlobalPath& path, double c_t_off_m,
                                        const LocalizationGeometry& geometry,
                                        const PathSelectionOptions& options);

enum class PathRejection {
  kSelected,            ///< kept
  kBelowGainThreshold,  ///< |alpha| <= |alpha_th|
  kBelowStrongest,      ///< more than max_below_strongest_db below the strongest path
  kHeightRule,          ///< failed the height rule
};

const char* toString(PathRejection reason);

struct PathDecision {
  int source_index = -1;
  PathRejection reason = PathRejection::kSelected;
  HeightRuleEvaluation height;  ///< evaluated when the height rule ran
};

struct PathSelection {
  std::vector<GlobalPath> selected;     ///< the set L of eq. (loc_WLS), input order
  std::vector<PathDecision> decisions;  ///< one per input path, input order
  bool height_rule_applied = false;     ///< false when off or when c_t_off_m was not finite
};

/// Selects LOS / first-order candidates among `paths`. `c_t_off_m` is the v_c t-hat_off the
/// height rule uses (the paper's initial-access value; SingleShotLocalizer passes the current
/// prediction); a non-finite value skips the height rule (initial access).
PathSelection selectPaths(const std::vector<GlobalPath>& paths, double c_t_off_m,
                          const LocalizationGeometry& geometry,
                          const PathSelectionOptions& options);

/// Adapter from F-MOMP's per-array output: one LocalizationPath per path of `estimate`
/// (only the `detected` ones unless detected_only is false; never a zero-gain path).
std::vector<LocalizationPath> localizationPathsFromEstimate(const ArrayChannelEstimate& estimate,
                                                            int array, bool detected_only = true);

/// Appends the paths of all arrays (estimates[i] is array i).
std::vector<LocalizationPath> localizationPathsFromEstimates(
    const std::vector<ArrayChannelEstimate>& estimates, bool detected_only = true);

}  // namespace canyon::tracker
