// How noisy a clean blob centroid is, as a group's triangulations tell it. With n views a
// marker's fit absorbs 3 of its 2n pixel coordinates' noise, so its RMS reprojection error is
// the centroid noise x root((2n - 3) / 2n). Units: pixels (distorted image). Pure; no failure:
// a marker with fewer than 2 views, or a group with no such marker, gives the floor.
#pragma once

#include "server/frame3d.h"

namespace mocap {

// The centroid noise marker's own reprojection error says, or 0 with fewer than 2 views.
double CentroidNoisePx(const Marker3D& marker);

// The median of CentroidNoisePx over the group's triangulated markers, at least min_noise_px.
double TypicalCentroidNoisePx(const Frame3D& frame, double min_noise_px);

}  // namespace mocap
