// Over 600 lines on purpose: the one place where the records.h5 / dataset layout
// (docs/dataset.md) is written and read, so that writer and reader cannot drift apart.
#include "cosim/records/TrajectoryFile.h"

#include <H5Cpp.h>
#include <unistd.h>

#include <algorithm>
#include <cassert>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <stdexcept>
#include <system_error>

#include "cosim/records/OutputFile.h"
#include "cosim/records/Provenance.h"

// The layout is documented in docs/dataset.md; keep the two in step.
namespace canyon::cosim {
namespace {

constexpr const char* kFormat = "canyon-cosim trajectories";
constexpr int kFormatVersion = 1;
constexpr int kArrays = radio::kNumEgoArrays;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// Datasets of at least this many elements are chunked and gzip-compressed (with shuffle).
constexpr hsize_t kCompressMinElements = 256;
constexpr int kDeflateLevel = 4;

using Dims = std::vector<hsize_t>;

std::string dimsText(const Dims& d) {
  std::string s = "[";
  for (std::size_t i = 0; i < d.size(); ++i) s += (i ? " x " : "") + std::to_string(d[i]);
  return s + "]";
}

hsize_t numElements(const Dims& d) {
  hsize_t n = 1;
  for (hsize_t x : d) n *= x;
  return n;
}

/// The innermost message of HDF5's error stack (e.g. "truncated file: eof = ..."), which is
/// what says why; empty when the stack is empty. Must run before any other HDF5 call.
std::string hdf5Detail() {
  std::string innermost;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_DOWNWARD,
      [](unsigned, const H5E_error2_t* e, void* data) -> herr_t {
        if (e && e->desc && *e->desc) *static_cast<std::string*>(data) = e->desc;
        return 0;
      },
      &innermost);
  return innermost;
}

/// Runs one HDF5 call; an H5::Exception becomes std::runtime_error("<file>: <what>: <why>").
template <class F>
auto h5call(const std::string& file, const std::string& what, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const H5::Exception& e) {
    std::string why = hdf5Detail();
    if (why.empty()) why = e.getDetailMsg();
    throw std::runtime_error(file + ": " + what + ": " + why);
  }
}

template <class T>
const H5::PredType& predType();
template <>
const H5::PredType& predType<double>() {
  return H5::PredType::NATIVE_DOUBLE;
}
template <>
const H5::PredType& predType<std::uint8_t>() {
  return H5::PredType::NATIVE_UINT8;
}
template <>
const H5::PredType& predType<std::int8_t>() {
  return H5::PredType::NATIVE_INT8;
}
template <>
const H5::PredType& predType<std::int32_t>() {
  return H5::PredType::NATIVE_INT32;
}

H5::StrType stringType() {
  H5::StrType t(H5::PredType::C_S1, H5T_VARIABLE);
  t.setCset(H5T_CSET_UTF8);
  return t;
}

// ----------------------------------------------------------------------------- writing

template <class T>
void writeAttr(H5::H5Object& obj, const char* name, const T& value) {
  H5::Attribute a = obj.createAttribute(name, predType<T>(), H5::DataSpace(H5S_SCALAR));
  a.write(predType<T>(), &value);
}

void writeAttrU64(H5::H5Object& obj, const char* name, std::uint64_t value) {
  H5::Attribute a =
      obj.createAttribute(name, H5::PredType::NATIVE_UINT64, H5::DataSpace(H5S_SCALAR));
  a.write(H5::PredType::NATIVE_UINT64, &value);
}

void writeAttrString(H5::H5Object& obj, const char* name, const std::string& value) {
  const H5::StrType t = stringType();
  H5::Attribute a = obj.createAttribute(name, t, H5::DataSpace(H5S_SCALAR));
  a.write(t, value);
}

template <class T>
void writeDataset(H5::Group& group, const char* name, const Dims& dims,
                  const std::vector<T>& data) {
  assert(numElements(dims) == data.size());
  H5::DataSpace space(static_cast<int>(dims.size()), dims.data());
  H5::DSetCreatPropList props;
  H5Pset_obj_track_times(props.getId(), false);
  const hsize_t n = numElements(dims);
  if (n >= kCompressMinElements && H5Zfilter_avail(H5Z_FILTER_DEFLATE) > 0) {
    // Chunks of whole steps, about 64 KiB each.
    Dims chunk = dims;
    const hsize_t per_step = n / dims[0];
    chunk[0] = std::clamp<hsize_t>(65536 / (per_step * sizeof(T)), 1, dims[0]);
    props.setChunk(static_cast<int>(chunk.size()), chunk.data());
    props.setShuffle();
    props.setDeflate(kDeflateLevel);
  }
  H5::DataSet ds = group.createDataSet(name, predType<T>(), space, props);
  if (n > 0) ds.write(data.data(), predType<T>());
}

/// A group without object timestamps (records of the same run are byte-identical at any time).
H5::Group createGroup(const H5::H5Location& parent, const std::string& name) {
  const hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
  H5Pset_obj_track_times(gcpl, false);
  const hid_t id = H5Gcreate2(parent.getId(), name.c_str(), H5P_DEFAULT, gcpl, H5P_DEFAULT);
  H5Pclose(gcpl);
  if (id < 0) throw H5::GroupIException("H5Gcreate2", "cannot create group " + name);
  H5::Group group(id);  // takes its own reference
  H5Idec_ref(id);
  return group;
}

std::string groupName(int index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%04d", index);
  return buf;
}

/// The group crlb/ (metrics.crlb), when some step has a bound: per step the pose bound and per
/// array the bound of its reference path (docs/dataset.md).
void writeCrlb(H5::Group& g, const TrajectoryRecord& r) {
  if (std::none_of(r.steps.begin(), r.steps.end(),
                   [](const TrajectoryStep& s) { return s.crlb.computed; }))
    return;
  const hsize_t T = r.steps.size(), A = kArrays;
  std::vector<std::uint8_t> computed(T), path_los(T * A);
  std::vector<double> position(T), heading(T), clock(T), known(T);
  std::vector<std::int32_t> los_paths(T), reflection_paths(T);
  std::vector<std::int8_t> path_index(T * A);
  std::vector<double> delay(T * A), aoa_az(T * A), aoa_el(T * A), aod_az(T * A), aod_el(T * A);
  for (hsize_t t = 0; t < T; ++t) {
    const bounds::StepBound& b = r.steps[t].crlb;
    computed[t] = b.computed;
    position[t] = b.pose.position_m;
    heading[t] = b.pose.heading_rad;
    clock[t] = b.pose.clock_s;
    known[t] = b.pose.position_known_heading_m;
    los_paths[t] = b.pose.los_paths;
    reflection_paths[t] = b.pose.reflection_paths;
    for (hsize_t a = 0; a < A; ++a) {
      const bounds::PathBound& p = b.reference_path[a];
      const hsize_t i = t * A + a;
      path_index[i] = b.reference_path_index[a];
      path_los[i] = b.reference_path_los[a];
      delay[i] = p.delay_s;
      aoa_az[i] = p.aoa_az_rad;
      aoa_el[i] = p.aoa_el_rad;
      aod_az[i] = p.aod_az_rad;
      aod_el[i] = p.aod_el_rad;
    }
  }
  H5::Group c = createGroup(g, "crlb");
  const Dims t1{T}, ta{T, A};
  writeDataset(c, "computed", t1, computed);
  writeDataset(c, "position_m", t1, position);
  writeDataset(c, "heading_rad", t1, heading);
  writeDataset(c, "clock_s", t1, clock);
  writeDataset(c, "position_known_heading_m", t1, known);
  writeDataset(c, "los_paths", t1, los_paths);
  writeDataset(c, "reflection_paths", t1, reflection_paths);
  writeDataset(c, "path_index", ta, path_index);
  writeDataset(c, "path_los", ta, path_los);
  writeDataset(c, "path_delay_s", ta, delay);
  writeDataset(c, "path_aoa_az_rad", ta, aoa_az);
  writeDataset(c, "path_aoa_el_rad", ta, aoa_el);
  writeDataset(c, "path_aod_az_rad", ta, aod_az);
  writeDataset(c, "path_aod_el_rad", ta, aod_el);
}

/// The group mcrb/ (metrics.mcrb_every_steps with our receiver): per step the pose LB and
/// MCRB and per array its reference path's delay LB and MCRB, NaN off the computed steps
/// (docs/dataset.md).
void writeMcrb(H5::Group& g, const TrajectoryRecord& r) {
  if (!r.mcrb) return;
  const hsize_t T = r.steps.size(), A = kArrays;
  std::vector<std::uint8_t> computed(T);
  std::vector<double> lb(T), mcrb(T), lb_delay(T * A), mcrb_delay(T * A);
  for (hsize_t t = 0; t < T; ++t) {
    const StepMisspecifiedBound& b = r.steps[t].mcrb;
    computed[t] = b.computed;
    lb[t] = b.lb_position_m;
    mcrb[t] = b.mcrb_position_m;
    for (hsize_t a = 0; a < A; ++a) {
      lb_delay[t * A + a] = b.lb_delay_s[a];
      mcrb_delay[t * A + a] = b.mcrb_delay_s[a];
    }
  }
  H5::Group c = createGroup(g, "mcrb");
  const Dims t1{T}, ta{T, A};
  writeDataset(c, "computed", t1, computed);
  writeDataset(c, "lb_position_m", t1, lb);
  writeDataset(c, "mcrb_position_m", t1, mcrb);
  writeDataset(c, "path_lb_delay_s", ta, lb_delay);
  writeDataset(c, "path_mcrb_delay_s", ta, mcrb_delay);
}

void writeRecord(H5::Group& parent, const TrajectoryRecord& r) {
  const hsize_t T = r.steps.size();
  const int N = r.num_paths;
  const hsize_t A = kArrays;
  hsize_t P = 0;
  for (const TrajectoryStep& s : r.steps)
    for (const std::vector<channel::Path>& paths : s.true_paths)
      P = std::max<hsize_t>(P, paths.size());
  for (const TrajectoryStep& s : r.steps)
    for (int a = 0; a < kArrays; ++a)
      if (s.z[a].rows() != N || static_cast<int>(s.z_detected[a].size()) != N)
        throw std::invalid_argument("trajectory " + std::to_string(r.index) + " step " +
                                    std::to_string(s.step) + " array " + std::to_string(a) +
                                    ": z has " + std::to_string(s.z[a].rows()) + " rows and " +
                                    std::to_string(s.z_detected[a].size()) +
                                    " detection flags, expected num_paths = " + std::to_string(N));

  H5::Group g = createGroup(parent, groupName(r.index));
  writeAttr<std::int32_t>(g, "index", r.index);
  writeAttrU64(g, "seed", r.seed);
  writeAttr<double>(g, "start_x_m", r.start_x_m);
  writeAttr<std::int32_t>(g, "lane", r.lane);
  writeAttrString(g, "end", r.end);
  writeAttrString(g, "config_ini", r.config_ini);
  writeAttr<std::int32_t>(g, "num_paths", N);
  writeAttr<double>(g, "dt_s", r.dt_s);
  writeAttr<std::int32_t>(g, "num_steps", static_cast<std::int32_t>(T));
  if (!r.split.empty()) writeAttrString(g, "split", r.split);

  // Per-step scalars and vectors.
  std::vector<std::int32_t> step(T);
  std::vector<double> time_s(T), heading(T), speed(T), clock(T), comp(T), wls_clock(T);
  std::vector<double> true_xy(T * 2), wls_xy(T * 2), ekf_xy(T * 2), ukf_xy(T * 2), vp_xy(T * 2);
  std::vector<double> vo_heading(T), odo_speed(T), odo_yaw(T);
  std::vector<std::uint8_t> los(T * A), wls_ok(T), ekf_ok(T), ukf_ok(T), vp_ok(T), vo_ok(T);
  std::vector<std::int8_t> selected(T);
  std::vector<std::int32_t> count(T * A);
  std::vector<double> gain_re(T * A * P, kNaN), gain_im(T * A * P, kNaN), delay(T * A * P, kNaN),
      aod_az(T * A * P, kNaN), aod_el(T * A * P, kNaN), aoa_az(T * A * P, kNaN),
      aoa_el(T * A * P, kNaN);
  std::vector<std::int8_t> order(T * A * P, -1);
  // Interaction kinds (channel::InteractionKind, -1: none), written only when some path has a
  // diffuse or diffracting interaction: files of specular-only runs stay as before, and a
  // reader finding no dataset takes every interaction as a reflection.
  constexpr hsize_t K = channel::kMaxReflectionOrder;
  std::vector<std::int8_t> kinds(T * A * P * K, -1);
  bool any_kind = false;
  std::vector<double> z(T * A * N * tracker::kZColumns);
  std::vector<std::uint8_t> z_det(T * A * N);
  auto xy = [](std::vector<double>& v, hsize_t t, const Eigen::Vector2d& p) {
    v[2 * t] = p.x();
    v[2 * t + 1] = p.y();
  };
  for (hsize_t t = 0; t < T; ++t) {
    const TrajectoryStep& s = r.steps[t];
    step[t] = s.step;
    time_s[t] = s.time_s;
    xy(true_xy, t, s.true_xy_m);
    heading[t] = s.true_heading_rad;
    speed[t] = s.true_speed_mps;
    clock[t] = s.true_clock_error_s;
    selected[t] = static_cast<std::int8_t>(s.selected_array);
    comp[t] = s.compensation_heading_rad;
    wls_ok[t] = s.wls.valid;
    xy(wls_xy, t, s.wls.xy_m);
    wls_clock[t] = s.wls_clock_error_s;
    ekf_ok[t] = s.ekf.valid;
    xy(ekf_xy, t, s.ekf.xy_m);
    ukf_ok[t] = s.ukf.valid;
    xy(ukf_xy, t, s.ukf.xy_m);
    vp_ok[t] = s.vpchat.valid;
    xy(vp_xy, t, s.vpchat.xy_m);
    vo_ok[t] = s.vochat_valid;
    vo_heading[t] = s.vochat_heading_rad;
    odo_speed[t] = s.odometry_speed_mps;
    odo_yaw[t] = s.odometry_yaw_rate_rps;
    for (hsize_t a = 0; a < A; ++a) {
      los[t * A + a] = s.los[a];
      const std::vector<channel::Path>& paths = s.true_paths[a];
      count[t * A + a] = static_cast<std::int32_t>(paths.size());
      for (hsize_t p = 0; p < paths.size(); ++p) {
        const hsize_t i = (t * A + a) * P + p;
        gain_re[i] = paths[p].gain.real();
        gain_im[i] = paths[p].gain.imag();
        delay[i] = paths[p].delay_s;
        aod_az[i] = paths[p].aod_az_rad;
        aod_el[i] = paths[p].aod_el_rad;
        aoa_az[i] = paths[p].aoa_az_rad;
        aoa_el[i] = paths[p].aoa_el_rad;
        order[i] = static_cast<std::int8_t>(paths[p].order);
        for (int j = 0; j < paths[p].order && j < static_cast<int>(K); ++j) {
          const channel::InteractionKind m =
              paths[p].interactions[static_cast<std::size_t>(j)].mechanism;
          kinds[i * K + static_cast<hsize_t>(j)] = static_cast<std::int8_t>(m);
          any_kind = any_kind || m != channel::InteractionKind::kReflection;
        }
      }
      for (int k = 0; k < N; ++k) {
        const hsize_t row = (t * A + a) * N + k;
        z_det[row] = s.z_detected[a][k] ? 1 : 0;
        for (int c = 0; c < tracker::kZColumns; ++c) z[row * tracker::kZColumns + c] = s.z[a](k, c);
      }
    }
  }
  const Dims t1{T}, t2{T, 2}, ta{T, A}, tap{T, A, P};
  writeDataset(g, "step", t1, step);
  writeDataset(g, "time_s", t1, time_s);
  writeDataset(g, "true_xy_m", t2, true_xy);
  writeDataset(g, "true_heading_rad", t1, heading);
  writeDataset(g, "true_speed_mps", t1, speed);
  writeDataset(g, "true_clock_error_s", t1, clock);
  writeDataset(g, "los", ta, los);
  H5::Group tp = createGroup(g, "true_paths");
  writeDataset(tp, "count", ta, count);
  writeDataset(tp, "gain_re", tap, gain_re);
  writeDataset(tp, "gain_im", tap, gain_im);
  writeDataset(tp, "delay_s", tap, delay);
  writeDataset(tp, "aod_az_rad", tap, aod_az);
  writeDataset(tp, "aod_el_rad", tap, aod_el);
  writeDataset(tp, "aoa_az_rad", tap, aoa_az);
  writeDataset(tp, "aoa_el_rad", tap, aoa_el);
  writeDataset(tp, "order", tap, order);
  if (any_kind) writeDataset(tp, "interaction_kinds", Dims{T, A, P, K}, kinds);
  writeDataset(g, "z", Dims{T, A, static_cast<hsize_t>(N), tracker::kZColumns}, z);
  writeDataset(g, "z_detected", Dims{T, A, static_cast<hsize_t>(N)}, z_det);
  writeDataset(g, "selected_array", t1, selected);
  writeDataset(g, "compensation_heading_rad", t1, comp);
  writeDataset(g, "wls_valid", t1, wls_ok);
  writeDataset(g, "wls_xy_m", t2, wls_xy);
  writeDataset(g, "wls_clock_error_s", t1, wls_clock);
  writeDataset(g, "ekf_valid", t1, ekf_ok);
  writeDataset(g, "ekf_xy_m", t2, ekf_xy);
  writeDataset(g, "ukf_valid", t1, ukf_ok);
  writeDataset(g, "ukf_xy_m", t2, ukf_xy);
  writeDataset(g, "vpchat_valid", t1, vp_ok);
  writeDataset(g, "vpchat_xy_m", t2, vp_xy);
  writeDataset(g, "vochat_valid", t1, vo_ok);
  writeDataset(g, "vochat_heading_rad", t1, vo_heading);
  writeDataset(g, "odometry_speed_mps", t1, odo_speed);
  writeDataset(g, "odometry_yaw_rate_rps", t1, odo_yaw);
  writeCrlb(g, r);
  writeMcrb(g, r);
  if (r.fused) {
    std::vector<std::uint8_t> fused_ok(T);
    std::vector<double> fused_xy(T * 2), fused_heading(T);
    for (hsize_t t = 0; t < T; ++t) {
      fused_ok[t] = r.steps[t].fused.valid;
      xy(fused_xy, t, r.steps[t].fused.xy_m);
      fused_heading[t] = r.steps[t].fused_heading_rad;
    }
    writeDataset(g, "fused_valid", t1, fused_ok);
    writeDataset(g, "fused_xy_m", t2, fused_xy);
    writeDataset(g, "fused_heading_rad", t1, fused_heading);
  }
}

// ----------------------------------------------------------------------------- reading

/// Reads one object of the file; every failure names the file and the object's path.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& object, const std::string& why) const {
    throw std::runtime_error(file_ + ": " + object + ": " + why);
  }

  H5::Group group(const H5::Group& parent, const std::string& parent_path,
                  const std::string& name) const {
    const std::string path = parent_path + "/" + name;
    if (!h5call(file_, path, [&] { return parent.nameExists(name); })) fail(path, "missing group");
    if (h5call(file_, path, [&] { return parent.childObjType(name); }) != H5O_TYPE_GROUP)
      fail(path, "not a group");
    return h5call(file_, path, [&] { return parent.openGroup(name); });
  }

  H5::Attribute attribute(const H5::H5Object& obj, const std::string& path, const std::string& name,
                          H5T_class_t want) const {
    const std::string where = path + " attribute '" + name + "'";
    if (!h5call(file_, where, [&] { return obj.attrExists(name); })) fail(where, "missing");
    H5::Attribute a = h5call(file_, where, [&] { return obj.openAttribute(name); });
    const H5T_class_t cls = h5call(file_, where, [&] { return a.getTypeClass(); });
    const bool numeric_ok =
        want != H5T_STRING && (cls == H5T_INTEGER || (cls == H5T_FLOAT && want == H5T_FLOAT));
    if (!(cls == want || numeric_ok))
      fail(where, want == H5T_STRING ? "not a string" : "not a number");
    if (h5call(file_, where, [&] { return a.getSpace().getSimpleExtentNpoints(); }) != 1)
      fail(where, "not a scalar");
    return a;
  }

  std::string attrString(const H5::H5Object& obj, const std::string& path,
                         const std::string& name) const {
    H5::Attribute a = attribute(obj, path, name, H5T_STRING);
    std::string value;
    h5call(file_, path + " attribute '" + name + "'", [&] {
      const H5::StrType t = a.getStrType();
      a.read(t, value);
    });
    // Fixed-length strings (other writers) may carry NUL padding.
    value.erase(std::find(value.begin(), value.end(), '\0'), value.end());
    return value;
  }

  double attrDouble(const H5::H5Object& obj, const std::string& path,
                    const std::string& name) const {
    H5::Attribute a = attribute(obj, path, name, H5T_FLOAT);
    double v = 0;
    h5call(file_, path + " attribute '" + name + "'",
           [&] { a.read(H5::PredType::NATIVE_DOUBLE, &v); });
    return v;
  }

  std::int64_t attrInt(const H5::H5Object& obj, const std::string& path,
                       const std::string& name) const {
    H5::Attribute a = attribute(obj, path, name, H5T_INTEGER);
    std::int64_t v = 0;
    h5call(file_, path + " attribute '" + name + "'",
           [&] { a.read(H5::PredType::NATIVE_INT64, &v); });
    return v;
  }

  std::uint64_t attrU64(const H5::H5Object& obj, const std::string& path,
                        const std::string& name) const {
    H5::Attribute a = attribute(obj, path, name, H5T_INTEGER);
    std::uint64_t v = 0;
    h5call(file_, path + " attribute '" + name + "'",
           [&] { a.read(H5::PredType::NATIVE_UINT64, &v); });
    return v;
  }

  /// The dims of dataset `name` (must exist, numeric, of rank `rank`).
  Dims dims(const H5::Group& g, const std::string& path, const std::string& name, int rank) const {
    const std::string where = path + "/" + name;
    if (!h5call(file_, where, [&] { return g.nameExists(name); })) fail(where, "missing dataset");
    if (h5call(file_, where, [&] { return g.childObjType(name); }) != H5O_TYPE_DATASET)
      fail(where, "not a dataset");
    H5::DataSet ds = h5call(file_, where, [&] { return g.openDataSet(name); });
    const H5T_class_t cls = h5call(file_, where, [&] { return ds.getTypeClass(); });
    if (cls != H5T_INTEGER && cls != H5T_FLOAT) fail(where, "not numeric");
    H5::DataSpace space = h5call(file_, where, [&] { return ds.getSpace(); });
    const int n = h5call(file_, where, [&] { return space.getSimpleExtentNdims(); });
    Dims d(std::max(n, 0));
    if (n > 0) h5call(file_, where, [&] { return space.getSimpleExtentDims(d.data()); });
    if (n != rank)
      fail(where,
           "rank " + std::to_string(n) + " " + dimsText(d) + ", expected " + std::to_string(rank));
    return d;
  }

  /// Reads dataset `name`, which must have exactly `expected` dims.
  template <class T>
  std::vector<T> read(const H5::Group& g, const std::string& path, const std::string& name,
                      const Dims& expected) const {
    const std::string where = path + "/" + name;
    const Dims d = dims(g, path, name, static_cast<int>(expected.size()));
    if (d != expected) fail(where, "shape " + dimsText(d) + ", expected " + dimsText(expected));
    std::vector<T> data(numElements(d));
    if (!data.empty())
      h5call(file_, where + " (truncated or corrupt data)", [&] {
        H5::DataSet ds = g.openDataSet(name);
        ds.read(data.data(), predType<T>());
      });
    return data;
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

/// crlb/ of a record, when present (written by runs with metrics.crlb).
void readCrlb(const Reader& in, const H5::Group& g, const std::string& path, TrajectoryRecord* r) {
  if (!h5call(in.file(), path, [&] { return g.nameExists("crlb"); })) return;
  const std::string c_path = path + "/crlb";
  const H5::Group c = in.group(g, path, "crlb");
  const hsize_t T = r->steps.size(), A = kArrays;
  const Dims t1{T}, ta{T, A};
  const auto computed = in.read<std::uint8_t>(c, c_path, "computed", t1);
  const auto position = in.read<double>(c, c_path, "position_m", t1);
  const auto heading = in.read<double>(c, c_path, "heading_rad", t1);
  const auto clock = in.read<double>(c, c_path, "clock_s", t1);
  const auto known = in.read<double>(c, c_path, "position_known_heading_m", t1);
  const auto los_paths = in.read<std::int32_t>(c, c_path, "los_paths", t1);
  const auto reflection_paths = in.read<std::int32_t>(c, c_path, "reflection_paths", t1);
  const auto path_index = in.read<std::int8_t>(c, c_path, "path_index", ta);
  const auto path_los = in.read<std::uint8_t>(c, c_path, "path_los", ta);
  const auto delay = in.read<double>(c, c_path, "path_delay_s", ta);
  const auto aoa_az = in.read<double>(c, c_path, "path_aoa_az_rad", ta);
  const auto aoa_el = in.read<double>(c, c_path, "path_aoa_el_rad", ta);
  const auto aod_az = in.read<double>(c, c_path, "path_aod_az_rad", ta);
  const auto aod_el = in.read<double>(c, c_path, "path_aod_el_rad", ta);
  for (hsize_t t = 0; t < T; ++t) {
    bounds::StepBound& b = r->steps[t].crlb;
    b.computed = computed[t] != 0;
    b.pose.position_m = position[t];
    b.pose.heading_rad = heading[t];
    b.pose.clock_s = clock[t];
    b.pose.position_known_heading_m = known[t];
    b.pose.valid = std::isfinite(position[t]);
    b.pose.los_paths = los_paths[t];
    b.pose.reflection_paths = reflection_paths[t];
    for (hsize_t a = 0; a < A; ++a) {
      const hsize_t i = t * A + a;
      bounds::PathBound& p = b.reference_path[a];
      b.reference_path_index[a] = path_index[i];
      b.reference_path_los[a] = path_los[i] != 0;
      p.delay_s = delay[i];
      p.aoa_az_rad = aoa_az[i];
      p.aoa_el_rad = aoa_el[i];
      p.aod_az_rad = aod_az[i];
      p.aod_el_rad = aod_el[i];
      p.valid = path_index[i] >= 0 && std::isfinite(delay[i]);
    }
  }
}

/// mcrb/ of a record, when present (written by runs with metrics.mcrb_every_steps > 0).
void readMcrb(const Reader& in, const H5::Group& g, const std::string& path, TrajectoryRecord* r) {
  if (!h5call(in.file(), path, [&] { return g.nameExists("mcrb"); })) return;
  r->mcrb = true;
  const std::string c_path = path + "/mcrb";
  const H5::Group c = in.group(g, path, "mcrb");
  const hsize_t T = r->steps.size(), A = kArrays;
  const Dims t1{T}, ta{T, A};
  const auto computed = in.read<std::uint8_t>(c, c_path, "computed", t1);
  const auto lb = in.read<double>(c, c_path, "lb_position_m", t1);
  const auto mcrb = in.read<double>(c, c_path, "mcrb_position_m", t1);
  const auto lb_delay = in.read<double>(c, c_path, "path_lb_delay_s", ta);
  const auto mcrb_delay = in.read<double>(c, c_path, "path_mcrb_delay_s", ta);
  for (hsize_t t = 0; t < T; ++t) {
    StepMisspecifiedBound& b = r->steps[t].mcrb;
    b.computed = computed[t] != 0;
    b.lb_position_m = lb[t];
    b.mcrb_position_m = mcrb[t];
    for (hsize_t a = 0; a < A; ++a) {
      b.lb_delay_s[a] = lb_delay[t * A + a];
      b.mcrb_delay_s[a] = mcrb_delay[t * A + a];
    }
  }
}

TrajectoryRecord readRecord(const Reader& in, const H5::Group& g, const std::string& path) {
  TrajectoryRecord r;
  r.index = static_cast<int>(in.attrInt(g, path, "index"));
  r.seed = in.attrU64(g, path, "seed");
  r.start_x_m = in.attrDouble(g, path, "start_x_m");
  r.lane = static_cast<int>(in.attrInt(g, path, "lane"));
  r.end = in.attrString(g, path, "end");
  r.config_ini = in.attrString(g, path, "config_ini");
  const std::int64_t num_paths = in.attrInt(g, path, "num_paths");
  if (num_paths < 0 || num_paths > 1000)
    in.fail(path, "attribute num_paths = " + std::to_string(num_paths) + " outside [0, 1000]");
  r.num_paths = static_cast<int>(num_paths);
  r.dt_s = in.attrDouble(g, path, "dt_s");
  const std::int64_t num_steps = in.attrInt(g, path, "num_steps");
  if (num_steps < 0) in.fail(path, "attribute num_steps < 0");
  if (h5call(in.file(), path, [&] { return g.attrExists("split"); }))
    r.split = in.attrString(g, path, "split");

  const hsize_t T = static_cast<hsize_t>(num_steps), A = kArrays;
  const hsize_t N = static_cast<hsize_t>(r.num_paths), C = tracker::kZColumns;
  const Dims t1{T}, t2{T, 2}, ta{T, A};
  const auto step = in.read<std::int32_t>(g, path, "step", t1);
  const auto time_s = in.read<double>(g, path, "time_s", t1);
  const auto true_xy = in.read<double>(g, path, "true_xy_m", t2);
  const auto heading = in.read<double>(g, path, "true_heading_rad", t1);
  const auto speed = in.read<double>(g, path, "true_speed_mps", t1);
  const auto clock = in.read<double>(g, path, "true_clock_error_s", t1);
  const auto los = in.read<std::uint8_t>(g, path, "los", ta);

  const std::string tp_path = path + "/true_paths";
  const H5::Group tp = in.group(g, path, "true_paths");
  const auto count = in.read<std::int32_t>(tp, tp_path, "count", ta);
  const Dims gd = in.dims(tp, tp_path, "gain_re", 3);
  const hsize_t P = gd.size() == 3 ? gd[2] : 0;
  const Dims tap{T, A, P};
  const auto gain_re = in.read<double>(tp, tp_path, "gain_re", tap);
  const auto gain_im = in.read<double>(tp, tp_path, "gain_im", tap);
  const auto delay = in.read<double>(tp, tp_path, "delay_s", tap);
  const auto aod_az = in.read<double>(tp, tp_path, "aod_az_rad", tap);
  const auto aod_el = in.read<double>(tp, tp_path, "aod_el_rad", tap);
  const auto aoa_az = in.read<double>(tp, tp_path, "aoa_az_rad", tap);
  const auto aoa_el = in.read<double>(tp, tp_path, "aoa_el_rad", tap);
  const auto order = in.read<std::int8_t>(tp, tp_path, "order", tap);
  // Optional (absent in files of specular-only runs and older files): all reflections.
  constexpr hsize_t K = channel::kMaxReflectionOrder;
  std::vector<std::int8_t> kinds;
  if (h5call(in.file(), tp_path, [&] { return tp.nameExists("interaction_kinds"); }))
    kinds = in.read<std::int8_t>(tp, tp_path, "interaction_kinds", Dims{T, A, P, K});

  const auto z = in.read<double>(g, path, "z", Dims{T, A, N, C});
  const auto z_det = in.read<std::uint8_t>(g, path, "z_detected", Dims{T, A, N});
  const auto selected = in.read<std::int8_t>(g, path, "selected_array", t1);
  const auto comp = in.read<double>(g, path, "compensation_heading_rad", t1);
  const auto wls_ok = in.read<std::uint8_t>(g, path, "wls_valid", t1);
  const auto wls_xy = in.read<double>(g, path, "wls_xy_m", t2);
  const auto wls_clock = in.read<double>(g, path, "wls_clock_error_s", t1);
  const auto ekf_ok = in.read<std::uint8_t>(g, path, "ekf_valid", t1);
  const auto ekf_xy = in.read<double>(g, path, "ekf_xy_m", t2);
  const auto ukf_ok = in.read<std::uint8_t>(g, path, "ukf_valid", t1);
  const auto ukf_xy = in.read<double>(g, path, "ukf_xy_m", t2);
  const auto vp_ok = in.read<std::uint8_t>(g, path, "vpchat_valid", t1);
  const auto vp_xy = in.read<double>(g, path, "vpchat_xy_m", t2);
  const auto vo_ok = in.read<std::uint8_t>(g, path, "vochat_valid", t1);
  const auto vo_heading = in.read<double>(g, path, "vochat_heading_rad", t1);
  const auto odo_speed = in.read<double>(g, path, "odometry_speed_mps", t1);
  const auto odo_yaw = in.read<double>(g, path, "odometry_yaw_rate_rps", t1);

  auto xy = [](const std::vector<double>& v, hsize_t t) {
    return Eigen::Vector2d(v[2 * t], v[2 * t + 1]);
  };
  r.steps.resize(T);
  for (hsize_t t = 0; t < T; ++t) {
    TrajectoryStep& s = r.steps[t];
    s.step = step[t];
    s.time_s = time_s[t];
    s.true_xy_m = xy(true_xy, t);
    s.true_heading_rad = heading[t];
    s.true_speed_mps = speed[t];
    s.true_clock_error_s = clock[t];
    s.selected_array = selected[t];
    s.compensation_heading_rad = comp[t];
    s.wls = {wls_ok[t] != 0, xy(wls_xy, t)};
    s.wls_clock_error_s = wls_clock[t];
    s.ekf = {ekf_ok[t] != 0, xy(ekf_xy, t)};
    s.ukf = {ukf_ok[t] != 0, xy(ukf_xy, t)};
    s.vpchat = {vp_ok[t] != 0, xy(vp_xy, t)};
    s.vochat_valid = vo_ok[t] != 0;
    s.vochat_heading_rad = vo_heading[t];
    s.odometry_speed_mps = odo_speed[t];
    s.odometry_yaw_rate_rps = odo_yaw[t];
    for (hsize_t a = 0; a < A; ++a) {
      s.los[a] = los[t * A + a] != 0;
      const std::int32_t n = count[t * A + a];
      if (n < 0 || static_cast<hsize_t>(n) > P)
        in.fail(tp_path + "/count", "step " + std::to_string(t) + " array " + std::to_string(a) +
                                        ": count " + std::to_string(n) + " outside [0, " +
                                        std::to_string(P) + "]");
      std::vector<channel::Path>& paths = s.true_paths[a];
      paths.resize(n);
      for (std::int32_t p = 0; p < n; ++p) {
        const hsize_t i = (t * A + a) * P + p;
        paths[p].gain = {gain_re[i], gain_im[i]};
        paths[p].delay_s = delay[i];
        paths[p].aod_az_rad = aod_az[i];
        paths[p].aod_el_rad = aod_el[i];
        paths[p].aoa_az_rad = aoa_az[i];
        paths[p].aoa_el_rad = aoa_el[i];
        paths[p].order = order[i];
        for (hsize_t j = 0; j < K && !kinds.empty(); ++j) {
          const std::int8_t m = kinds[i * K + j];
          if (m < -1 || m > 2)
            in.fail(tp_path + "/interaction_kinds",
                    "value " + std::to_string(m) + " outside [-1, 2] (-1 none, 0 reflection, " +
                        "1 diffraction, 2 diffuse)");
          if (m >= 0) paths[p].interactions[j].mechanism = static_cast<channel::InteractionKind>(m);
        }
      }
      s.z[a].resize(static_cast<Eigen::Index>(N), tracker::kZColumns);
      s.z_detected[a].resize(N);
      for (hsize_t k = 0; k < N; ++k) {
        const hsize_t row = (t * A + a) * N + k;
        s.z_detected[a][k] = z_det[row];
        for (hsize_t c = 0; c < C; ++c)
          s.z[a](static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(c)) = z[row * C + c];
      }
    }
  }
  readCrlb(in, g, path, &r);
  readMcrb(in, g, path, &r);
  // The fused estimate (tracker.fused), when present (records before it have none).
  if (h5call(in.file(), path, [&] { return g.nameExists("fused_valid"); })) {
    r.fused = true;
    const auto fused_ok = in.read<std::uint8_t>(g, path, "fused_valid", t1);
    const auto fused_xy = in.read<double>(g, path, "fused_xy_m", t2);
    const auto fused_heading = in.read<double>(g, path, "fused_heading_rad", t1);
    for (hsize_t t = 0; t < T; ++t) {
      r.steps[t].fused = {fused_ok[t] != 0, xy(fused_xy, t)};
      r.steps[t].fused_heading_rad = fused_heading[t];
    }
  }
  return r;
}

}  // namespace

// ----------------------------------------------------------------------------- writer

struct TrajectoryFileWriter::Impl {
  std::filesystem::path path;
  H5::H5File file;  // in memory (core driver without a backing store)
  H5::Group trajectories;
  std::map<int, bool> indices;
  bool open = false;

  ~Impl() {
    if (!open) return;
    // Never finished: nothing reached the disk.
    try {
      trajectories.close();
      file.close();
    } catch (const H5::Exception&) {
    }
  }
};

TrajectoryFileWriter::TrajectoryFileWriter(const std::filesystem::path& path,
                                           const std::string& config_ini)
    : impl_(new Impl) {
  H5::Exception::dontPrint();
  impl_->path = path;
  const std::string name = path.string();
  // The file is written at close(); a directory that cannot take it is an error now.
  const std::filesystem::path parent = std::filesystem::absolute(path).parent_path();
  if (::access(parent.c_str(), W_OK) != 0) {
    const int e = errno;
    delete impl_;
    impl_ = nullptr;
    throw WriteError(path,
                     "cannot create the file in " + parent.string() + ": " + std::strerror(e));
  }
  try {
    impl_->file = h5call(name, "cannot create the file", [&] {
      // The file is built in memory and written by close() through a checked writer: HDF5's
      // own disk errors (a full disk) would otherwise surface late, or crash at close.
      H5::FileCreatPropList fcpl;
      H5Pset_obj_track_times(fcpl.getId(), false);  // the root group
      H5::FileAccPropList fapl;
      H5Pset_fapl_core(fapl.getId(), std::size_t{1} << 20, /*backing_store=*/false);
      return H5::H5File(name, H5F_ACC_TRUNC, fcpl, fapl);
    });
    impl_->open = true;
    h5call(name, "root attributes", [&] {
      writeAttrString(impl_->file, "format", kFormat);
      writeAttr<std::int32_t>(impl_->file, "format_version", kFormatVersion);
      writeAttrString(impl_->file, "config_ini", config_ini);
      // The build that wrote the file (fixed per build: records stay byte-identical per build).
      for (const auto& [key, value] : buildProvenance().fields())
        writeAttrString(impl_->file, ("provenance_" + key).c_str(), value);
      impl_->trajectories = createGroup(impl_->file, "trajectories");
    });
  } catch (...) {
    delete impl_;
    impl_ = nullptr;
    throw;
  }
}

TrajectoryFileWriter::~TrajectoryFileWriter() {
  delete impl_;
}

void TrajectoryFileWriter::write(const TrajectoryRecord& record) {
  if (!impl_ || !impl_->open) throw std::logic_error("TrajectoryFileWriter::write after close()");
  const std::string name = impl_->path.string();
  if (impl_->indices.count(record.index))
    throw std::invalid_argument(name + ": trajectory index " + std::to_string(record.index) +
                                " written twice");
  h5call(name, "/trajectories/" + groupName(record.index),
         [&] { writeRecord(impl_->trajectories, record); });
  impl_->indices[record.index] = true;
}

void TrajectoryFileWriter::close() {
  if (!impl_ || !impl_->open) throw std::logic_error("TrajectoryFileWriter::close twice");
  const std::string name = impl_->path.string();
  std::string image;
  h5call(name, "closing", [&] {
    writeAttr<std::int32_t>(impl_->file, "num_trajectories",
                            static_cast<std::int32_t>(impl_->indices.size()));
    impl_->trajectories.close();
    impl_->file.flush(H5F_SCOPE_GLOBAL);
    const ssize_t size = H5Fget_file_image(impl_->file.getId(), nullptr, 0);
    if (size < 0) throw H5::FileIException("H5Fget_file_image", "cannot size the file image");
    image.resize(static_cast<std::size_t>(size));
    if (H5Fget_file_image(impl_->file.getId(), image.data(), image.size()) != size)
      throw H5::FileIException("H5Fget_file_image", "cannot copy the file image");
    impl_->file.close();
  });
  impl_->open = false;
  writeFileAtomically(impl_->path, image);
}

// ----------------------------------------------------------------------------- reader

std::vector<TrajectoryRecord> readTrajectoryFile(const std::filesystem::path& path) {
  H5::Exception::dontPrint();
  const std::string name = path.string();
  if (!std::filesystem::is_regular_file(path)) throw std::runtime_error(name + ": no such file");
  const Reader in(name);
  // Opening fails for a non-HDF5 file and for a truncated one (its end-of-file check).
  H5::H5File file =
      h5call(name, "cannot open as an HDF5 file", [&] { return H5::H5File(name, H5F_ACC_RDONLY); });
  const H5::Group root = h5call(name, "/", [&] { return file.openGroup("/"); });
  const std::string format = in.attrString(root, "/", "format");
  if (format != kFormat)
    in.fail("/ attribute 'format'", "'" + format + "', expected '" + kFormat + "'");
  const std::int64_t version = in.attrInt(root, "/", "format_version");
  if (version != kFormatVersion)
    in.fail("/ attribute 'format_version'",
            std::to_string(version) + ", this reader reads " + std::to_string(kFormatVersion));
  const std::int64_t declared = in.attrInt(root, "/", "num_trajectories");
  const H5::Group trajectories = in.group(root, "", "trajectories");
  const hsize_t n = h5call(name, "/trajectories", [&] { return trajectories.getNumObjs(); });
  if (static_cast<std::int64_t>(n) != declared)
    in.fail("/trajectories",
            std::to_string(n) + " groups, but num_trajectories = " + std::to_string(declared));
  std::vector<TrajectoryRecord> records;
  for (hsize_t i = 0; i < n; ++i) {
    const std::string child =
        h5call(name, "/trajectories", [&] { return trajectories.getObjnameByIdx(i); });
    const std::string group_path = "/trajectories/" + child;
    const H5::Group g = in.group(trajectories, "/trajectories", child);
    records.push_back(readRecord(in, g, group_path));
  }
  std::sort(records.begin(), records.end(),
            [](const TrajectoryRecord& a, const TrajectoryRecord& b) { return a.index < b.index; });
  for (std::size_t i = 1; i < records.size(); ++i)
    if (records[i].index == records[i - 1].index)
      in.fail("/trajectories", "two groups with index " + std::to_string(records[i].index));
  return records;
}

}  // namespace canyon::cosim
