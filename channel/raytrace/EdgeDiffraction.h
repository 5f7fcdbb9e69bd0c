#pragma once

#include <complex>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "channel/Path.h"
#include "channel/radio/ArrayLayout.h"
#include "channel/raytrace/ElementPattern.h"
#include "channel/raytrace/Material.h"
#include "channel/raytrace/Scene.h"

// First-order edge diffraction by the uniform theory of diffraction (UTD): R. G. Kouyoumjian,
// P. H. Pathak, "A uniform geometrical theory of diffraction for an edge in a perfectly
// conducting surface", Proc. IEEE 62(11), 1974, with R. J. Luebbers' heuristic for lossy wedges
// ("Finite conductivity uniform GTD versus knife edge diffraction in prediction of propagation
// path loss", IEEE Trans. Antennas Propag. 32(1), 1984): the reflection-boundary terms are
// weighted by the faces' Fresnel coefficients.
//
// Edges: the vertical edges at the convex corners of every building and vehicle box, and the
// edges between their walls and roofs. A path BS -> Q -> array diffracts at the point Q of the
// edge on the Keller cone (the ray leaves at the angle to the edge it arrived at: Fermat's
// shortest path over the edge's line), both segments tested for blockage. Its gain:
//   gain = lambda / (4 pi) P exp(-j k (s' + s)) / sqrt(s' s (s' + s)) sqrt(G_bs G_rx),
// i.e. the incident field at Q, 1/s', times the UTD coefficient and the spherical-wave spreading
// factor sqrt(s' / (s (s' + s))); P = e_d . e_rx with the diffracted field
// e_d = D_s (e_i . b') b + D_h (e_i . p') p in the ray-fixed (edge-plane) bases b', p' = s' x b'
// and b, p = s x b, and the vertical polarisations e_i at the BS and e_rx at the array.
namespace canyon::channel {

/// The UTD transition function F(x) = 2 j sqrt(x) exp(j x) integral_{sqrt x}^inf exp(-j t^2) dt,
/// x >= 0 (Kouyoumjian and Pathak 1974, eq. 25); F -> 1 for large x.
std::complex<double> utdTransition(double x);

/// Fresnel integrals C(x) = int_0^x cos(pi t^2 / 2) dt and S(x) = int_0^x sin(pi t^2 / 2) dt.
void fresnelIntegrals(double x, double* c, double* s);

struct UtdCoefficients {
  std::complex<double> soft;  ///< D_s: the field component in the edge-fixed plane (E_beta)
  std::complex<double> hard;  ///< D_h: the component normal to it (E_phi)
};

/// Wedge geometry and materials for one diffraction.
struct WedgeDiffraction {
  double n = 2.0;          ///< exterior wedge angle / pi (2: half-plane, 1.5: right-angle corner)
  double phi_rad = 0.0;    ///< diffraction direction, from face 0 through the exterior, (0, n pi)
  double phi_p_rad = 0.0;  ///< incidence direction (toward the source), same convention
  double sin_beta0 = 1.0;  ///< sine of the angle between the incident ray and the edge
  double distance_param_m = 1.0;  ///< L = s s' sin^2(beta0) / (s + s') (spherical wave)
  double wavenumber_rpm = 1.0;    ///< k = 2 pi / lambda
  /// Fresnel coefficients of face 0 at grazing angle phi' and of face n at grazing angle
  /// n pi - phi (Luebbers); a perfect conductor is {te = -1, tm = +1}.
  FresnelCoefficients face0{};
  FresnelCoefficients facen{};
};

/// D_s, D_h = D1 + D2 + R_n D3 + R_0 D4 (R = Gamma_TE for soft, Gamma_TM for hard), with
/// D_i = -exp(-j pi/4) / (2 n sqrt(2 pi k) sin beta0) cot((pi +- beta) / (2n)) F(k L a+-(beta)),
/// beta = phi -+ phi', a+-(beta) = 2 cos^2((2 n pi N+- - beta) / 2) (N+- the integers nearest
/// to solving 2 pi n N - beta = +-pi).
UtdCoefficients utdWedgeCoefficients(const WedgeDiffraction& w);

/// Parameter t along the line a + t e (e unit) of the point where the path s -> line -> r is
/// shortest, i.e. the Keller-cone point: equal angles between the edge and both segments.
double kellerPointParameter(const Eigen::Vector3d& s, const Eigen::Vector3d& r,
                            const Eigen::Vector3d& a, const Eigen::Vector3d& e);

struct DiffractionSettings {
  double wavelength_m = 0.0;
  bool building_edges = true;
  bool vehicle_edges = true;
  ElementPattern bs_pattern = ElementPattern::k3gpp38901;
  ElementPattern ego_pattern = ElementPattern::k3gpp38901;
  double min_power_linear = 0.0;  ///< paths with |gain|^2 below this are dropped
  int max_paths = 16;             ///< strongest diffracted paths kept per array
};

class EdgeDiffractor {
 public:
  /// Fresnel coefficients of a face at an incidence cosine.
  using FresnelOfFace = std::function<FresnelCoefficients(const Face& face, double cos_incidence)>;

  /// Collects the edges of the static part of `scene` (its buildings).
  EdgeDiffractor(const Scene& scene, const radio::BsArray& bs, DiffractionSettings settings,
                 FresnelOfFace fresnel);

  /// Collects the vehicles' edges (after Scene::setVehicles).
  void beginStep(const Scene& scene);

  /// Appends the diffracted paths of one array (at most max_paths, strongest first). May run
  /// concurrently for different arrays.
  void addPaths(const Scene& scene, int array, const Eigen::Vector3d& rx_world_m,
                double rx_boresight_az_rad, std::vector<Path>* out);

  struct Edge {
    Eigen::Vector3d start_m;
    Eigen::Vector3d dir;  ///< unit, along the edge
    double length_m = 0.0;
    Eigen::Vector3d t0;  ///< unit, normal to the edge, from the edge into face 0
    Eigen::Vector3d n0;  ///< face 0's outward normal
    double n = 1.5;      ///< exterior angle / pi
    int face0 = -1, facen = -1;
  };
  int numStaticEdges() const { return num_static_edges_; }
  const std::vector<Edge>& edges() const { return edges_; }

  /// The diffracted path BS -> edge -> rx if the Keller point lies on the edge and both ends
  /// are outside the wedge (no blockage test); false otherwise.
  bool diffract(const Scene& scene, const Edge& edge, const Eigen::Vector3d& rx,
                double rx_boresight_az_rad, Path* path) const;

 private:
  void addChain(const Scene& scene, const std::vector<int>& walls, int roof);

  const radio::BsArray bs_;
  const DiffractionSettings settings_;
  const FresnelOfFace fresnel_;
  std::vector<Edge> edges_;
  int num_static_edges_ = 0;
  std::vector<int> chain_;  // scratch
  std::array<std::vector<Path>, radio::kNumEgoArrays> found_;
};

}  // namespace canyon::channel
