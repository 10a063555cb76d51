#include "common/nn/init.h"

#include <Eigen/Core>

namespace uavloc::nn {

template <typename S>
void OrthogonalInit(MutRef<S> w, double gain, std::mt19937_64* rng) {
  const Eigen::Index rows = w.rows(), cols = w.cols();
  if (rows == 0 || cols == 0) return;
  // Orthonormalise the columns of the tall orientation by classical
  // Gram-Schmidt applied twice (CGS2, orthogonal to machine precision). Its R
  // has a positive diagonal, which is torch's sign convention.
  const bool tall = rows >= cols;
  const Eigen::Index m = tall ? rows : cols, n = tall ? cols : rows;
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd q(m, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < m; ++i) q(i, j) = normal(*rng);
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    for (int pass = 0; pass < 2; ++pass) {
      const Eigen::VectorXd proj = q.leftCols(j).transpose() * q.col(j);
      q.col(j) -= q.leftCols(j) * proj;
    }
    q.col(j).normalize();
  }
  q *= gain;
  if (tall) {
    w = q.cast<S>();
  } else {
    w = q.transpose().cast<S>();
  }
}

template void OrthogonalInit<float>(MutRef<float>, double, std::mt19937_64*);
template void OrthogonalInit<double>(MutRef<double>, double, std::mt19937_64*);

}  // namespace uavloc::nn
