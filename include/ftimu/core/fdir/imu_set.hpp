// A set of IMUs (0-based indexes below kMaxImus): which ones an automaton isolated,
// which are usable, healthy or vouched for. Why a type and not a byte: the monitor
// combines a dozen such sets per step, and `m & ~(1u << i)` by hand, thirty times,
// hid which set was which and invited the wrong shift or a bit beyond the last IMU.
#pragma once

#include <bit>
#include <cstdint>

namespace ftimu {

inline constexpr int kMaxImus = 3;

class ImuSet {
 public:
  constexpr ImuSet() = default;
  static constexpr ImuSet of(int imu) { return from_bits(static_cast<std::uint8_t>(1u << imu)); }
  // Bit i is IMU i (the wire's faulty_mask, docs/PROTOCOL.md); bits beyond the last
  // IMU are dropped.
  static constexpr ImuSet from_bits(unsigned bits) {
    ImuSet s;
    s.bits_ = static_cast<std::uint8_t>(bits & kAll);
    return s;
  }
  static constexpr ImuSet first(int n) { return from_bits((1u << n) - 1u); }

  constexpr std::uint8_t bits() const { return bits_; }
  constexpr bool contains(int imu) const { return (bits_ >> imu & 1u) != 0; }
  constexpr bool empty() const { return bits_ == 0; }
  constexpr int size() const { return std::popcount(bits_); }
  // The lowest IMU of a non-empty set (the one a fault state names on the wire).
  constexpr int lowest() const { return std::countr_zero(bits_); }

  constexpr void insert(int imu) { bits_ = static_cast<std::uint8_t>(bits_ | 1u << imu); }
  constexpr void erase(int imu) { bits_ = static_cast<std::uint8_t>(bits_ & ~(1u << imu)); }

  friend constexpr ImuSet operator|(ImuSet a, ImuSet b) { return from_bits(a.bits_ | b.bits_); }
  friend constexpr ImuSet operator&(ImuSet a, ImuSet b) { return from_bits(a.bits_ & b.bits_); }
  // Difference: the IMUs of `a` that are not in `b`.
  friend constexpr ImuSet operator-(ImuSet a, ImuSet b) {
    return from_bits(a.bits_ & ~static_cast<unsigned>(b.bits_));
  }
  constexpr ImuSet& operator|=(ImuSet o) { return *this = *this | o; }
  constexpr ImuSet& operator&=(ImuSet o) { return *this = *this & o; }
  constexpr ImuSet& operator-=(ImuSet o) { return *this = *this - o; }
  friend constexpr bool operator==(ImuSet, ImuSet) = default;

 private:
  static constexpr unsigned kAll = (1u << kMaxImus) - 1u;
  std::uint8_t bits_ = 0;
};

}  // namespace ftimu
