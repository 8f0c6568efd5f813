#pragma once
// The distance colour scale of every humanfit picture and coloured file (error.ply,
// residuals.ply, preview.png): blue at 0, through purple, red at the red distance and
// beyond, linear in each channel.

#include <Eigen/Core>

#include "humanfit/core/mesh.h"
#include "humanfit/render/image.h"

namespace humanfit {

// The colour of `fraction` of the red distance: (255 t, 0, 255 (1 - t)) rounded, with t
// the fraction clamped to [0, 1] (a NaN counts as 1).
Rgb blueToRed(double fraction);

// blueToRed(distance / red_distance) per distance, as #D by 3 colours.
// Throws humanfit::Error when red_distance is not positive.
Colors distanceColors(const Eigen::VectorXd& distances, double red_distance);

}  // namespace humanfit
