#pragma once

#include <string>

#include <Eigen/Core>

// Prediction of the receiver clock's offset v_c t_off between position fixes, for the height
// rule and the clock gate of the single-shot localizer (WlsLocalizer.h).
//
// A two-state Kalman filter, x = [v_c t_off (m), d(v_c t_off)/dt (m/s)], of the usual
// oscillator model: the offset integrates the drift, the drift is a random walk,
//     x_k = F x_{k-1} + w,  F = [1 dt; 0 1],
//     Q = q [dt^3/3 dt^2/2; dt^2/2 dt],  q = drift_walk_mps_per_sqrt_s^2,
// measured by the fix's v_c t_off with variance fix_sd_m^2. The drift is kept within the
// oscillator's physical bound |drift| <= max_drift_mps. Unlike an alpha-beta predictor with
// alpha = 1, one wrong fix moves the prediction by its Kalman gain only, and cannot turn into a
// drift the clock cannot have.
namespace canyon::tracker {

struct ClockPredictorOptions {
  /// Standard deviation of one fix's v_c t_off, m, > 0. The WLS's clock error is 0.1-1 m
  /// (results/ds1-import: 0.3 m p50 on the authors' channels).
  double fix_sd_m = 0.5;
  /// Random walk of the drift: its standard deviation after 1 s, m/s, >= 0. A TCXO's frequency
  /// changes by far less than 0.01 ppm (3 m/s) within a second.
  double drift_walk_mps_per_sqrt_s = 1.0;
  /// Largest |drift|, m/s, > 0: the radio's oscillator tolerance, 0.05 ppm of v_c = 15 m/s.
  double max_drift_mps = 15.0;

  bool IsValid(std::string* why) const;
};

class ClockPredictor {
 public:
  explicit ClockPredictor(ClockPredictorOptions options = {});

  bool initialised() const { return initialised_; }
  /// Starts from one fix (drift 0 with the variance of a uniform drift within the bound).
  void initialise(double time_s, double c_t_off_m);
  /// Predicted v_c t_off at `time_s`, m (the last update's time or later).
  double predict_m(double time_s) const;
  /// Standard deviation of the prediction at `time_s`, m.
  double predictionSd_m(double time_s) const;
  /// Kalman update with a fix's v_c t_off at `time_s` (>= the last update's time).
  void update(double time_s, double c_t_off_m);
  double drift_mps() const { return x_(1); }
  double lastTime_s() const { return time_s_; }
  void reset() { initialised_ = false; }

 private:
  void propagate(double dt_s, Eigen::Vector2d* x, Eigen::Matrix2d* p) const;

  ClockPredictorOptions options_;
  bool initialised_ = false;
  double time_s_ = 0.0;
  Eigen::Vector2d x_ = Eigen::Vector2d::Zero();
  Eigen::Matrix2d p_ = Eigen::Matrix2d::Zero();
};

}  // namespace canyon::tracker
