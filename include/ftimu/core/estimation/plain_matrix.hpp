// Fixed-size vectors, matrices and quaternions kept as plain arrays of doubles.
//
// Why: Eigen 3.4's fixed-size types have user-provided copy constructors, so a struct
// holding them is not trivially copyable, and a filter's state must be: it is saved to a
// file and restored after a restart byte for byte (issue 19), and copied without any
// code running. These types hold the numbers; view() lends them to Eigen as a Map, an
// expression over the same doubles that compiles to the same arithmetic as a Matrix
// (explicit SIMD is off, CMakeLists.txt, so alignment plays no part either).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <cstring>

namespace ftimu {

// A bool copied in from a file may hold any byte, and only 0 and 1 are values of it;
// its byte is copied out and judged, never the bool loaded (a load of a bool holding
// another byte is undefined, and UBSan stops on it; std::bit_cast loads it).
inline bool plain_bool(const bool& b) {
  unsigned char byte;
  static_assert(sizeof b == sizeof byte);
  std::memcpy(&byte, &b, sizeof byte);
  return byte <= 1;
}

template <std::size_t K>
bool all_finite(const double (&v)[K]) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

template <int R, int C = 1>
struct PlainMatrix {
  using Matrix = Eigen::Matrix<double, R, C>;
  double v[R * C] = {};  // column-major, Eigen's order

  Eigen::Map<Matrix> view() { return Eigen::Map<Matrix>(v); }
  Eigen::Map<const Matrix> view() const { return Eigen::Map<const Matrix>(v); }

  static constexpr PlainMatrix identity() {
    PlainMatrix m;
    for (int i = 0; i < R && i < C; ++i) m.v[i * R + i] = 1.0;
    return m;
  }
  template <class Derived>
  static PlainMatrix of(const Eigen::MatrixBase<Derived>& value) {
    PlainMatrix m;
    m.view() = value;
    return m;
  }
  bool all_finite() const { return ftimu::all_finite(v); }
};

using PlainVec3 = PlainMatrix<3>;

struct PlainQuat {
  using Quaternion = Eigen::Quaterniond;
  double v[4] = {0.0, 0.0, 0.0, 1.0};  // x, y, z, w: Eigen's coefficient order; identity

  Eigen::Map<Quaternion> view() { return Eigen::Map<Quaternion>(v); }
  Eigen::Map<const Quaternion> view() const { return Eigen::Map<const Quaternion>(v); }

  static PlainQuat of(const Quaternion& q) {
    PlainQuat p;
    p.view() = q;
    return p;
  }
  bool all_finite() const { return ftimu::all_finite(v); }
};

}  // namespace ftimu
