#include "channel/radio/RadioOptions.h"

#include <cmath>
#include <sstream>

#include "channel/radio/Constants.h"

namespace canyon::radio {
namespace {

bool fail(std::string* why, const std::string& message) {
  if (why != nullptr) *why = message;
  return false;
}

template <typename T>
std::string describe(const char* field, T value, const char* range) {
  std::ostringstream os;
  os.precision(17);
  os << "RadioOptions::" << field << " = " << value << " must be " << range;
  return os.str();
}

bool isPowerOfTwo(int n) {
  return n > 0 && (n & (n - 1)) == 0;
}

/// Largest power of two dividing n (n > 0).
int lowestPowerOfTwoFactor(int n) {
  return n & (-n);
}

}  // namespace

bool RadioOptions::IsValid(std::string* why) const {
  if (!(std::isfinite(carrier_hz) && carrier_hz > 0.0))
    return fail(why, describe("carrier_hz", carrier_hz, "finite and > 0 (Hz)"));
  if (!(std::isfinite(bandwidth_hz) && bandwidth_hz > 0.0))
    return fail(why, describe("bandwidth_hz", bandwidth_hz, "finite and > 0 (Hz)"));
  if (!(std::isfinite(sample_period_s) && sample_period_s > 0.0))
    return fail(why, describe("sample_period_s", sample_period_s, "finite and > 0 (s)"));
  if (num_streams < 1) return fail(why, describe("num_streams", num_streams, ">= 1"));
  if (!isPowerOfTwo(hadamard_order))
    return fail(why, describe("hadamard_order", hadamard_order, "a power of 2"));
  if (num_pilots < 1 || num_pilots > hadamard_order)
    return fail(why, describe("num_pilots", num_pilots, "in [1, hadamard_order]"));
  if (static_cast<int>(pilot_hadamard_rows.size()) != num_streams)
    return fail(why, describe("pilot_hadamard_rows.size()", pilot_hadamard_rows.size(),
                              "equal to num_streams"));
  const int modulus = lowestPowerOfTwoFactor(num_pilots);
  for (std::size_t i = 0; i < pilot_hadamard_rows.size(); ++i) {
    const int row = pilot_hadamard_rows[i];
    if (row < 0 || row >= hadamard_order)
      return fail(why, describe("pilot_hadamard_rows[]", row, "in [0, hadamard_order)"));
    for (std::size_t j = 0; j < i; ++j) {
      if (pilot_hadamard_rows[j] % modulus == row % modulus) {
        std::ostringstream os;
        os << "RadioOptions::pilot_hadamard_rows: rows " << pilot_hadamard_rows[j] << " and " << row
           << " must differ modulo " << modulus
           << " (the largest power of 2 dividing num_pilots) for the streams to be "
              "orthogonal over the first num_pilots columns";
        return fail(why, os.str());
      }
    }
  }
  if (num_taps < 1) return fail(why, describe("num_taps", num_taps, ">= 1"));
  if (!(rolloff >= 0.0 && rolloff <= 1.0))
    return fail(why, describe("rolloff", rolloff, "in [0, 1]"));
  if (!std::isfinite(tx_power_dbm))
    return fail(why, describe("tx_power_dbm", tx_power_dbm, "finite (dBm)"));
  if (!(std::isfinite(noise_temperature_k) && noise_temperature_k > 0.0))
    return fail(why, describe("noise_temperature_k", noise_temperature_k, "finite and > 0 (K)"));
  if (!(std::isfinite(noise_figure_db) && noise_figure_db >= 0.0))
    return fail(why, describe("noise_figure_db", noise_figure_db, "finite and >= 0 (dB)"));
  if (num_measurements < 1)
    return fail(why, describe("num_measurements", num_measurements, ">= 1"));
  if (num_measurements_acquisition < 1)
    return fail(why,
                describe("num_measurements_acquisition", num_measurements_acquisition, ">= 1"));
  if (!(std::isfinite(clock_offset_initial_sd_s) && clock_offset_initial_sd_s >= 0.0))
    return fail(why, describe("clock_offset_initial_sd_s", clock_offset_initial_sd_s,
                              "finite and >= 0 (s)"));
  if (!(std::isfinite(clock_drift_ppm) && clock_drift_ppm >= 0.0))
    return fail(why, describe("clock_drift_ppm", clock_drift_ppm, "finite and >= 0 (ppm)"));
  const double max_guard_s = (num_taps - 1) * sample_period_s;
  if (!(timing_guard_s >= 0.0 && timing_guard_s <= max_guard_s))
    return fail(why, describe("timing_guard_s", timing_guard_s,
                              "in [0, (num_taps - 1) * sample_period_s] (s)"));
  if (acquisition_timing != AcquisitionTiming::kDetected &&
      acquisition_timing != AcquisitionTiming::kTrueForEvaluation)
    return fail(why, describe("acquisition_timing", static_cast<int>(acquisition_timing),
                              "detected (0) or true_for_evaluation (1)"));
  if (!std::isfinite(acquisition_search_start_s))
    return fail(why,
                describe("acquisition_search_start_s", acquisition_search_start_s, "finite (s)"));
  if (acquisition_search_lags < 1)
    return fail(why, describe("acquisition_search_lags", acquisition_search_lags, ">= 1"));
  if (!(acquisition_false_alarm_probability > 0.0 && acquisition_false_alarm_probability < 1.0))
    return fail(why, describe("acquisition_false_alarm_probability",
                              acquisition_false_alarm_probability, "in (0, 1)"));
  if (!(std::isfinite(acquisition_search_back_s) && acquisition_search_back_s >= 0.0))
    return fail(why, describe("acquisition_search_back_s", acquisition_search_back_s,
                              "finite and >= 0 (s)"));
  return true;
}

double RadioOptions::txPowerW() const {
  return std::pow(10.0, (tx_power_dbm - 30.0) / 10.0);
}

double RadioOptions::noiseVarianceW() const {
  return kBoltzmann_JpK * noise_temperature_k * bandwidth_hz *
         std::pow(10.0, noise_figure_db / 10.0);
}

double RadioOptions::wavelength_m() const {
  return kSpeedOfLight_mps / carrier_hz;
}

}  // namespace canyon::radio
