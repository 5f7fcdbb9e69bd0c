#pragma once

#include <ns3/phased-array-model.h>
#include <ns3/uniform-planar-array.h>

#include "adapters/ns3/LinkTypes.h"

// cosim's arrays as ns-3 UniformPlanarArrays (half-wavelength spacing, isotropic elements: the
// element patterns are in the path gains), and beam weights in ns-3's convention.
//
// cosim's steering vector is [a(v)]_n = exp(-j pi (n - 1) v) at both ends, and its channel
// H = sum_n g_n a_r,n a_t,n^H (channel/radio/Ura.h). With ns-3's physical convention (an element
// at d responds exp(+j 2 pi r-hat . d)), a_t^H is the response of elements at +(n - 1)/2
// wavelengths along the BS array's left axis (and up), and a_r that of elements at -(n - 1)/2,
// i.e. along the car array's right axis (and down). The car arrays are therefore UPAs turned by
// 180 deg about their boresight (bearing + 180 deg, downtilt 180 deg: the same boresight, columns
// running right and rows running down), which keeps every path's phase at cosim's reference
// element and makes ns-3's multipath sum equal cosim's, not only its single-path gains.
namespace canyon::ns3adapter {

/// The BS's array: columns x rows, boresight azimuth (world, rad), no tilt.
ns3::Ptr<ns3::UniformPlanarArray> MakeBsArray(int columns, int rows, double boresight_az_rad);
/// A car roof array: columns x rows, oriented by OrientCarArray().
ns3::Ptr<ns3::UniformPlanarArray> MakeCarArray(int columns, int rows, double boresight_az_rad);
/// Points a car array's boresight at `boresight_az_rad` (world): bearing + pi, downtilt pi.
void OrientCarArray(ns3::UniformPlanarArray& array, double boresight_az_rad);

/// Weights that point `array` at `direction` (world), ns-3's convention (the 3GPP example's):
/// w_k = exp(-j 2 pi r-hat . d_k) / sqrt(N), applied without a conjugate by
/// ThreeGppSpectrumPropagationLossModel. (ns-3.37's GetBeamformingVector(Angles) returns the
/// conjugate, exp(+j 2 pi r-hat . d_k) / sqrt(N), which does not combine.)
ns3::PhasedArrayModel::ComplexVector BeamWeights(const ns3::PhasedArrayModel& array,
                                                 const WorldDirection& direction);

}  // namespace canyon::ns3adapter
