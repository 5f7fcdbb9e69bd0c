#include "channel/bounds/StepBound.h"

#include <cstdint>

#include "channel/bounds/PoseFisher.h"

namespace canyon::bounds {

StepBoundCalculator::StepBoundCalculator(const radio::RadioOptions& radio, const radio::BsArray& bs,
                                         const radio::EgoArrayLayout& layout,
                                         const ChannelFisherOptions& options)
    : fisher_(radio, options), bs_(bs), layout_(layout) {}

StepBound StepBoundCalculator::compute(const radio::Measurements& measurements,
                                       const channel::PathSet& paths,
                                       const Eigen::Vector2d& center_m, double heading_rad,
                                       double clock_error_s, int num_threads) const {
  StepBound out;
  out.computed = true;
  // The arrays are independent: each thread fills its own channels_[a].
#pragma omp parallel for schedule(static, 1) num_threads(num_threads) if (num_threads > 1)
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    const std::size_t ai = static_cast<std::size_t>(a);
    const radio::ArrayMeasurements& m = measurements.arrays[ai];
    // True time of tap 0 (eq. chan_mod): the window start on the receiver clock minus its error.
    const double t_off_s = m.window_start_rx_s - clock_error_s;
    channels_[ai] =
        fisher_.compute(ChannelFisher::localPaths(paths[ai], a, heading_rad, t_off_s, bs_, layout_),
                        m, measurements, &workspaces_[ai]);
  }
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    const std::size_t ai = static_cast<std::size_t>(a);
    // Reference path: the LOS when it has a bound, else the path with the most energy.
    const ArrayChannelFisher& ch = channels_[ai];
    int best = -1;
    for (int k : ch.paths) {
      const std::size_t ki = static_cast<std::size_t>(k);
      if (!ch.bounds[ki].valid) continue;
      const bool los = paths[ai][ki].order == 0;
      const bool best_los = best >= 0 && paths[ai][static_cast<std::size_t>(best)].order == 0;
      if (best < 0 || (los && !best_los) ||
          (los == best_los && ch.energy_snr[ki] > ch.energy_snr[static_cast<std::size_t>(best)]))
        best = k;
    }
    if (best >= 0) {
      out.reference_path[ai] = ch.bounds[static_cast<std::size_t>(best)];
      out.reference_path_index[ai] = static_cast<std::int8_t>(best);
      out.reference_path_los[ai] = paths[ai][static_cast<std::size_t>(best)].order == 0;
    }
  }
  out.pose =
      poseBound(channels_, paths, center_m, heading_rad, bs_, layout_, fisher_.options().inverse);
  return out;
}

}  // namespace canyon::bounds
