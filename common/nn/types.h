// Eigen aliases shared by the network and PPO maths, templated on the scalar
// type: float in production, double for the finite-difference gradient checks.
//
// Layout convention (all of common/nn): batch matrices are column-major with one
// ROW PER SAMPLE (N x features), so a time step of a time-major sequence batch
// (rows t*n_seq + s) is the contiguous row block middleRows(t*n_seq, n_seq).
// A dense weight that maps `in` to `out` features is stored as a column-major
// (in x out) matrix, so a layer is `Y = X * W + b`; its memory is identical to a
// row-major torch weight of shape [out, in].
#pragma once

#include <Eigen/Core>
#include <type_traits>

namespace uavloc::nn {

template <typename S>
using MatX = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
template <typename S>
using RowMajorMatX = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
template <typename S>
using VecX = Eigen::Matrix<S, Eigen::Dynamic, 1>;
template <typename S>
using RowVecX = Eigen::Matrix<S, 1, Eigen::Dynamic>;

// Read-only / writable views that bind to whole matrices and to row or column
// blocks of them without a copy (inner stride 1, any outer stride).
template <typename S>
using ConstRef = Eigen::Ref<const MatX<S>>;
template <typename S>
using MutRef = Eigen::Ref<MatX<S>>;
template <typename S>
using ConstVecRef = Eigen::Ref<const VecX<S>>;

// Map over a parameter or gradient block: read-only when T is const.
template <typename T, typename Plain>
using MapOf = Eigen::Map<std::conditional_t<std::is_const_v<T>, const Plain, Plain>>;

// Resizes only when the shape differs; Eigen keeps the buffer when the total
// size is unchanged, so steady-state calls never allocate.
template <typename Derived>
inline void EnsureShape(Eigen::PlainObjectBase<Derived>* m, Eigen::Index rows, Eigen::Index cols) {
  if (m->rows() != rows || m->cols() != cols) m->resize(rows, cols);
}

}  // namespace uavloc::nn
