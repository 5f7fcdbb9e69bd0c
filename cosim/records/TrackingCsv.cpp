#include "cosim/records/TrackingCsv.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "channel/radio/Constants.h"

namespace canyon::cosim {

EstimateErrors estimateErrors(const tracker::ReceiverOutput& r, const Eigen::Vector2d& true_xy_m) {
  EstimateErrors e;
  if (r.wls_ok) e.wls_m = (r.wls_m - true_xy_m).norm();
  if (r.ekf_valid) e.ekf_m = (r.ekf_m - true_xy_m).norm();
  if (r.ukf_valid) e.ukf_m = (r.ukf_m - true_xy_m).norm();
  if (r.vpchat_valid) e.vpchat_m = (r.vpchat_m - true_xy_m).norm();
  if (r.fused_valid) e.fused_m = (r.fused_m - true_xy_m).norm();
  return e;
}

std::string trackingCsvHeader(bool crlb, bool fused, bool mcrb) {
  return std::string(
             "step,selected_array,detected_paths,wls_ok,wls_x_m,wls_y_m,wls_error_m,clock_error_"
             "est_s,"
             "clock_error_true_s,ekf_x_m,ekf_y_m,ekf_error_m,ukf_x_m,ukf_y_m,ukf_error_m,vochat_"
             "heading_deg,vpchat_x_m,vpchat_y_m,vpchat_error_m,wls_reason") +
         (crlb ? ",crlb_position_m,crlb_heading_deg,crlb_clock_ns,crlb_position_known_heading_m"
               : "") +
         (mcrb ? ",lb_position_m,mcrb_position_m,lb_delay_ns_front,lb_delay_ns_back,lb_delay_ns_"
                 "right,lb_delay_ns_left,mcrb_delay_ns_front,mcrb_delay_ns_back,mcrb_delay_ns_"
                 "right,mcrb_delay_ns_left"
               : "") +
         (fused ? ",fused_x_m,fused_y_m,fused_error_m,fused_heading_deg\n" : "\n");
}

std::string trackingCsvRow(int step, const tracker::ReceiverOutput& r,
                           const Eigen::Vector2d& true_xy_m, double true_clock_error_s,
                           const bounds::StepBound* crlb, bool fused,
                           const StepMisspecifiedBound* mcrb) {
  const EstimateErrors e = estimateErrors(r, true_xy_m);
  std::string reason = r.wls_reason;  // a free text: keep the row's columns
  std::replace(reason.begin(), reason.end(), ',', ';');
  const double vochat_deg = r.vochat_valid ? r.vochat_heading_rad * 180.0 / kPi : std::nan("");
  char numbers[8192];  // 19 numbers; "%.4f" of any double fits in 320 characters
  const int n = std::snprintf(
      numbers, sizeof numbers,
      "%d,%d,%d,%d,%.4f,%.4f,%.4f,%.12e,%.12e,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,",
      step, r.selected_array, r.detected_paths, r.wls_ok ? 1 : 0, r.wls_m.x(), r.wls_m.y(), e.wls_m,
      r.clock_error_s, true_clock_error_s, r.ekf_m.x(), r.ekf_m.y(), e.ekf_m, r.ukf_m.x(),
      r.ukf_m.y(), e.ukf_m, vochat_deg, r.vpchat_m.x(), r.vpchat_m.y(), e.vpchat_m);
  if (n < 0 || n >= static_cast<int>(sizeof numbers))
    throw std::length_error("tracking.csv: a row's numbers do not fit 8192 characters");
  std::string row = std::string(numbers, static_cast<std::size_t>(n)) + reason;
  if (crlb != nullptr) {
    // Bounds are millimetres and below: six significant digits, not four decimals.
    const bounds::PoseBound& b = crlb->pose;
    char text[256];
    std::snprintf(text, sizeof text, ",%.6g,%.6g,%.6g,%.6g", b.position_m,
                  b.heading_rad * 180.0 / kPi, b.clock_s * 1e9, b.position_known_heading_m);
    row += text;
  }
  if (mcrb != nullptr) {
    // As mcrb.csv: six significant digits (NaN "nan" where not computed).
    char text[256];
    for (double x : {mcrb->lb_position_m, mcrb->mcrb_position_m}) {
      std::snprintf(text, sizeof text, ",%.6g", x);
      row += text;
    }
    for (const StepMisspecifiedBound::PerArray* v : {&mcrb->lb_delay_s, &mcrb->mcrb_delay_s})
      for (double x : *v) {
        std::snprintf(text, sizeof text, ",%.6g", x * 1e9);
        row += text;
      }
  }
  if (fused) {
    const double heading_deg = r.fused_valid ? r.fused_heading_rad * 180.0 / kPi : std::nan("");
    char text[1400];  // 4 numbers of "%.4f"
    std::snprintf(text, sizeof text, ",%.4f,%.4f,%.4f,%.4f", r.fused_m.x(), r.fused_m.y(),
                  e.fused_m, heading_deg);
    row += text;
  }
  return row + "\n";
}

}  // namespace canyon::cosim
