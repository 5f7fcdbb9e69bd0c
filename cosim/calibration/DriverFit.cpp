#include "cosim/calibration/DriverFit.h"

#include <nlopt.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "tracker/common/OptionCheck.h"

namespace canyon::cosim {
namespace {

// The fit's coordinates: log(control_noise_sd), corr time, lag. The steering-rate spread is the
// paper's (sigma_w = 0.17 rad/s, Sec. IV-A), not free.
constexpr int kDims = 3;
using Point = std::array<double, kDims>;

driver::LookaheadDriverOptions withPoint(driver::LookaheadDriverOptions o, const Point& x) {
  o.control_noise_sd = std::exp(x[0]);
  o.control_noise_corr_time_s = x[1];
  o.neuromuscular_lag_s = x[2];
  return o;
}

struct Problem {
  const MotionStatistics* target;
  const driver::LookaheadDriverOptions* start;
  const DriverSimulationOptions* options;
  int evaluations = 0;

  double cost(const Point& x) {
    ++evaluations;
    const driver::LookaheadDriverOptions o = withPoint(*start, x);
    std::string why;
    if (!o.IsValid(&why)) return 1e6;  // e.g. a lag past the loop's stability limit
    return motionMismatch(motionStatistics(simulateDriver(o, *options)), *target);
  }
};

double nloptCost(unsigned n, const double* x, double* /*grad*/, void* data) {
  Point p;
  std::copy(x, x + n, p.begin());
  return static_cast<Problem*>(data)->cost(p);
}

double logRatio(double a, double b) {
  return a > 0.0 && b > 0.0 ? std::log(a / b) : 10.0;
}

}  // namespace

bool DriverSimulationOptions::IsValid(std::string* why) const {
  const char* type = "DriverSimulationOptions";
  if (!tracker::detail::positiveFinite(speed_mps))
    return tracker::detail::failOption(why, type, "speed_mps", speed_mps, "finite and > 0 (m/s)");
  if (!tracker::detail::positiveFinite(dt_s))
    return tracker::detail::failOption(why, type, "dt_s", dt_s, "finite and > 0 (s)");
  if (steps < 3) return tracker::detail::failOption(why, type, "steps", steps, ">= 3");
  if (seeds < 1) return tracker::detail::failOption(why, type, "seeds", seeds, ">= 1");
  if (first_seed < 0)
    return tracker::detail::failOption(why, type, "first_seed", first_seed, ">= 0");
  if (!(std::isfinite(burn_in_s) && burn_in_s >= 0.0))
    return tracker::detail::failOption(why, type, "burn_in_s", burn_in_s, "finite and >= 0 (s)");
  return true;
}

std::vector<MotionTrace> simulateDriver(const driver::LookaheadDriverOptions& driver,
                                        const DriverSimulationOptions& options) {
  tracker::detail::requireValid(options, "simulateDriver");
  const int burn_in = static_cast<int>(std::lround(options.burn_in_s / options.dt_s));
  const double length_m = (burn_in + options.steps + 10) * options.dt_s * options.speed_mps;
  const driver::LanePolyline lane =
      driver::LanePolyline::straight({0.0, 0.0}, {length_m + 100.0, 0.0});
  std::vector<MotionTrace> traces;
  for (int seed = options.first_seed; seed < options.first_seed + options.seeds; ++seed) {
    driver::LookaheadDriver d(driver, lane, static_cast<std::uint64_t>(seed), {{0.0, 0.0}, 0.0});
    for (int k = 0; k < burn_in; ++k) d.step(options.speed_mps, options.dt_s);
    MotionTrace t;
    t.name = "seed " + std::to_string(seed);
    t.dt_s = options.dt_s;
    for (int k = 0; k < options.steps; ++k) {
      const driver::VehiclePose2& p = d.step(options.speed_mps, options.dt_s);
      t.heading_rad.push_back(p.heading_rad);
      t.lateral_m.push_back(p.position_m.y());
    }
    traces.push_back(std::move(t));
  }
  return traces;
}

double motionMismatch(const MotionStatistics& s, const MotionStatistics& t) {
  const double r[] = {
      logRatio(s.heading_change_p50_deg, t.heading_change_p50_deg),
      logRatio(s.heading_deviation_p50_deg, t.heading_deviation_p50_deg),
      logRatio(s.heading_deviation_p95_deg, t.heading_deviation_p95_deg),
      logRatio(s.lateral_deviation_p95_m, t.lateral_deviation_p95_m),
      0.5 * logRatio(s.band_low_deg2, t.band_low_deg2),
      0.5 * logRatio(s.band_mid_deg2, t.band_mid_deg2),
      0.5 * logRatio(s.band_high_deg2, t.band_high_deg2),
      (s.heading_change_acf1 - t.heading_change_acf1) / 0.1,
  };
  double sum = 0.0;
  for (double v : r) sum += v * v;
  return sum;
}

DriverFitResult fitDriver(const MotionStatistics& target,
                          const driver::LookaheadDriverOptions& start,
                          const DriverSimulationOptions& options) {
  tracker::detail::requireValid(options, "fitDriver");
  Problem problem{&target, &start, &options};
  const Point lower{std::log(0.005), 0.0, 0.0};
  const Point upper{std::log(1.0), 1.0, 0.3};

  // Coarse grid: the objective has a valley along noise level x correlation time (both raise
  // the wander); the grid finds the right valley, Sbplx its floor.
  Point best{};
  double best_cost = std::numeric_limits<double>::infinity();
  for (double sd : {0.01, 0.03, 0.1, 0.3})
    for (double corr : {0.0, 0.05, 0.2, 0.5})
      for (double lag : {0.0, 0.05, 0.15}) {
        const Point x{std::log(sd), corr, lag};
        const double c = problem.cost(x);
        if (c < best_cost) {
          best_cost = c;
          best = x;
        }
      }

  nlopt_opt opt = nlopt_create(NLOPT_LN_SBPLX, kDims);
  if (opt == nullptr) throw std::runtime_error("fitDriver: NLopt could not create Sbplx");
  nlopt_set_lower_bounds(opt, lower.data());
  nlopt_set_upper_bounds(opt, upper.data());
  nlopt_set_min_objective(opt, nloptCost, &problem);
  nlopt_set_xtol_rel(opt, 1e-3);
  nlopt_set_maxeval(opt, 300);
  const double step[kDims] = {0.3, 0.05, 0.02};
  nlopt_set_initial_step(opt, step);
  Point x = best;
  double cost = best_cost;
  const nlopt_result rc = nlopt_optimize(opt, x.data(), &cost);
  nlopt_destroy(opt);
  if (rc < 0) throw std::runtime_error("fitDriver: NLopt failed (code " + std::to_string(rc) + ")");

  DriverFitResult r;
  r.fitted = withPoint(start, x);
  r.parameters = {
      {"driver.control_noise_sd", r.fitted.control_noise_sd, std::exp(lower[0]),
       std::exp(upper[0])},
      {"driver.control_noise_corr_time_s", x[1], lower[1], upper[1]},
      {"driver.neuromuscular_lag_s", x[2], lower[2], upper[2]},
  };
  r.simulated = motionStatistics(simulateDriver(r.fitted, options));
  r.mismatch = cost;
  r.evaluations = problem.evaluations;
  return r;
}

}  // namespace canyon::cosim
