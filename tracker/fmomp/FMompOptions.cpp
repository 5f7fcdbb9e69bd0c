#include "tracker/fmomp/FMompOptions.h"

#include <cmath>

#include "tracker/common/OptionCheck.h"

namespace canyon::tracker {
namespace {

bool fail(std::string* why, const char* field, double value, const char* range) {
  return detail::failOption(why, "FMompOptions", field, value, range);
}

}  // namespace

bool FMompOptions::IsValid(std::string* why) const {
  if (num_paths < 1 || num_paths > kMaxFMompPaths)
    return fail(why, "num_paths", num_paths, "in [1, 16]");
  if (num_iterations < 1) return fail(why, "num_iterations", num_iterations, ">= 1");
  if (delay_neighbours < 1 || delay_neighbours > kMaxNeighbours)
    return fail(why, "delay_neighbours", delay_neighbours, "in [1, 24]");
  if (angle_neighbours < 1 || angle_neighbours > kMaxNeighbours)
    return fail(why, "angle_neighbours", angle_neighbours, "in [1, 24]");
  if (!(std::isfinite(delay_step_s) && delay_step_s > 0.0))
    return fail(why, "delay_step_s", delay_step_s, "finite and > 0 (s)");
  if (!(std::isfinite(angle_step_rad) && angle_step_rad > 0.0 && angle_step_rad <= degToRad(5.0)))
    return fail(why, "angle_step_rad", angle_step_rad, "in (0, 5 deg] (rad)");
  if (!std::isfinite(delay_min_s)) return fail(why, "delay_min_s", delay_min_s, "finite (s)");
  if (!(std::isfinite(delay_max_s) && (delay_max_s < 0.0 || delay_max_s > delay_min_s)))
    return fail(why, "delay_max_s", delay_max_s, "< 0 (auto) or > delay_min_s (s)");
  std::string sector_why;
  if (!sector.IsValid(&sector_why)) {
    if (why != nullptr) *why = "FMompOptions::sector: " + sector_why;
    return false;
  }
  if (!(std::isfinite(dictionary_margin_rad) && dictionary_margin_rad >= 0.0))
    return fail(why, "dictionary_margin_rad", dictionary_margin_rad, "finite and >= 0 (rad)");
  if (!(std::isfinite(aoa_el_dictionary_margin_rad) && aoa_el_dictionary_margin_rad >= 0.0))
    return fail(why, "aoa_el_dictionary_margin_rad", aoa_el_dictionary_margin_rad,
                "finite and >= 0 (rad)");
  if (acquisition_measurements < 0)
    return fail(why, "acquisition_measurements", acquisition_measurements, ">= 0 (0: radio)");
  if (tracking_measurements < 0)
    return fail(why, "tracking_measurements", tracking_measurements, ">= 0 (0: radio)");
  const double ratio = acquisition_delay_step_s / delay_step_s;
  if (!(std::isfinite(ratio) && ratio >= 0.999 && std::abs(ratio - std::round(ratio)) < 1e-6))
    return fail(why, "acquisition_delay_step_s", acquisition_delay_step_s,
                "a positive multiple of delay_step_s (s)");
  if (!(std::isfinite(acquisition_oversampling) && acquisition_oversampling >= 1.0))
    return fail(why, "acquisition_oversampling", acquisition_oversampling, ">= 1");
  if (acquisition_delay_candidates < 1 || acquisition_delay_candidates > 8)
    return fail(why, "acquisition_delay_candidates", acquisition_delay_candidates, "in [1, 8]");
  if (acquisition_aod_candidates < 1 || acquisition_aod_candidates > 8)
    return fail(why, "acquisition_aod_candidates", acquisition_aod_candidates, "in [1, 8]");
  if (acquisition_refine_stride < 1)
    return fail(why, "acquisition_refine_stride", acquisition_refine_stride, ">= 1");
  if (acquisition_refine_neighbours < 1 || acquisition_refine_neighbours > kMaxNeighbours)
    return fail(why, "acquisition_refine_neighbours", acquisition_refine_neighbours, "in [1, 24]");
  if (acquisition_iterations < 1)
    return fail(why, "acquisition_iterations", acquisition_iterations, ">= 1");
  if (acquisition_recentre_rounds < 0)
    return fail(why, "acquisition_recentre_rounds", acquisition_recentre_rounds, ">= 0");
  if (!std::isfinite(detection_snr_db))
    return fail(why, "detection_snr_db", detection_snr_db, "finite (dB)");
  if (!(max_atom_coherence > 0.0 && max_atom_coherence < 1.0))
    return fail(why, "max_atom_coherence", max_atom_coherence, "in (0, 1)");
  if (!(ghost_coherence > 0.0 && ghost_coherence < 1.0))
    return fail(why, "ghost_coherence", ghost_coherence, "in (0, 1)");
  if (!(std::isfinite(ghost_relative_db) && ghost_relative_db >= 0.0))
    return fail(why, "ghost_relative_db", ghost_relative_db, "finite and >= 0 (dB)");
  if (!(std::isfinite(dynamic_range_db) && dynamic_range_db > 0.0))
    return fail(why, "dynamic_range_db", dynamic_range_db, "finite and > 0 (dB)");
  return true;
}

}  // namespace canyon::tracker
