#include "humanfit/fitting/lms_plane_fit.h"

#include "humanfit/core/error.h"

namespace humanfit {

LmsPlaneFit fitLmsPlane(const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>& local,
                        const Eigen::Ref<const Eigen::VectorXd>& weights, const LmsPlaneOptions& options,
                        std::mt19937& random) {
  throw Error("LMS/forward-search normals are not implemented yet; use the pca or robust method");
}

}  // namespace humanfit
