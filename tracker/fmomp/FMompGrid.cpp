#include "tracker/fmomp/FMompGrid.h"

#include <algorithm>
#include <cmath>

namespace canyon::tracker {
namespace {

int roundToInt(double x) {
  return static_cast<int>(std::lround(x));
}

}  // namespace

FMompGrid::FMompGrid(const FMompOptions& options, const radio::RadioOptions& radio)
    : delay_step_s_(options.delay_step_s), angle_step_rad_(options.angle_step_rad) {
  steps_per_sample_ = roundToInt(radio.sample_period_s / delay_step_s_);
  const double delay_max_s = options.delay_max_s >= 0.0
                                 ? options.delay_max_s
                                 : (radio.num_taps - 1) * radio.sample_period_s;
  lo_[kDelay] = roundToInt(options.delay_min_s / delay_step_s_);
  hi_[kDelay] = std::max(lo_[kDelay], roundToInt(delay_max_s / delay_step_s_));

  const double m = options.dictionary_margin_rad;
  const double half_pi = kPi / 2.0;
  const radio::InitialAccessBeamOptions& s = options.sector;
  // Horizontal grids symmetric about boresight, vertical grids over the sector's elevations,
  // each widened by the margin and kept inside [-90, 90] deg.
  const auto range = [&](int dim, double lo_rad, double hi_rad) {
    lo_[dim] = roundToInt(std::max(lo_rad, -half_pi) / angle_step_rad_);
    hi_[dim] = std::max(lo_[dim], roundToInt(std::min(hi_rad, half_pi) / angle_step_rad_));
  };
  range(kAodAz, -(s.bs_az_max_rad + m), s.bs_az_max_rad + m);
  range(kAodEl, s.bs_el_min_rad - m, s.bs_el_max_rad + m);
  range(kAoaAz, -(s.ego_az_max_rad + m), s.ego_az_max_rad + m);
  const double m_el = options.aoa_el_dictionary_margin_rad;
  range(kAoaEl, s.ego_el_min_rad - m_el, s.ego_el_max_rad + m_el);
}

bool FMompGrid::contains(const Support& j) const {
  for (int k = 0; k < kNumDims; ++k) {
    if (j[k] < lo_[k] || j[k] > hi_[k]) return false;
  }
  return true;
}

int FMompGrid::clampIndex(int dim, int j) const {
  return std::clamp(j, lo_[dim], hi_[dim]);
}

Support FMompGrid::clamp(const Support& j) const {
  Support out;
  for (int k = 0; k < kNumDims; ++k) out[k] = clampIndex(k, j[k]);
  return out;
}

double FMompGrid::spatialFrequency(int j) const {
  return std::sin(j * angle_step_rad_);
}

radio::Direction FMompGrid::aodDirection(const Support& j) const {
  return radio::directionFromSpatialFrequencies(spatialFrequency(j[kAodAz]),
                                                spatialFrequency(j[kAodEl]), {0.0, 0.0});
}

radio::Direction FMompGrid::aoaDirection(const Support& j) const {
  return radio::directionFromSpatialFrequencies(spatialFrequency(j[kAoaAz]),
                                                spatialFrequency(j[kAoaEl]), {0.0, 0.0});
}

int FMompGrid::nearestDelayIndex(double delay_s) const {
  return roundToInt(delay_s / delay_step_s_);
}

double FMompGrid::fractionalAngleIndex(double spatial_frequency) const {
  return std::asin(std::clamp(spatial_frequency, -1.0, 1.0)) / angle_step_rad_;
}

int FMompGrid::nearestAngleIndex(double spatial_frequency) const {
  return roundToInt(fractionalAngleIndex(spatial_frequency));
}

Support FMompGrid::nearestSupport(double delay_s, const radio::Direction& aod_local,
                                  const radio::Direction& aoa_local) const {
  Support j;
  j[kDelay] = nearestDelayIndex(delay_s);
  j[kAodAz] = nearestAngleIndex(radio::horizontalSpatialFrequency(aod_local));
  j[kAodEl] = nearestAngleIndex(radio::verticalSpatialFrequency(aod_local));
  j[kAoaAz] = nearestAngleIndex(radio::horizontalSpatialFrequency(aoa_local));
  j[kAoaEl] = nearestAngleIndex(radio::verticalSpatialFrequency(aoa_local));
  return clamp(j);
}

}  // namespace canyon::tracker
