#include "ftimu/core/protocol/native_frame.hpp"

#include "ftimu/core/protocol/crc.hpp"

namespace ftimu {

std::optional<std::size_t> cobs_encode(std::span<const std::uint8_t> in,
                                       std::span<std::uint8_t> out) {
  // Each block is a code byte (distance to the next zero, 0xFF = 254 data
  // bytes and no zero) followed by its non-zero bytes.
  const std::size_t need = in.size() + in.size() / 254 + 1;
  if (out.size() < need) return std::nullopt;
  std::size_t code_at = 0;
  std::size_t o = 1;
  std::uint8_t code = 1;
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (in[i] != 0) {
      out[o++] = in[i];
      ++code;
    }
    if (in[i] == 0 || code == 0xFF) {
      out[code_at] = code;
      code = 1;
      code_at = o;
      // A full block at the very end needs no further code byte.
      if (in[i] == 0 || i + 1 < in.size()) ++o;
    }
  }
  out[code_at] = code;
  return o;
}

std::optional<std::size_t> cobs_decode(std::span<const std::uint8_t> in,
                                       std::span<std::uint8_t> out) {
  std::size_t i = 0;
  std::size_t o = 0;
  while (i < in.size()) {
    const std::uint8_t code = in[i++];
    if (code == 0) return std::nullopt;
    for (std::uint8_t k = 1; k < code; ++k) {
      if (i >= in.size() || in[i] == 0 || o >= out.size()) return std::nullopt;
      out[o++] = in[i++];
    }
    // The zero that ended the block, unless the block was full or last.
    if (code != 0xFF && i < in.size()) {
      if (o >= out.size()) return std::nullopt;
      out[o++] = 0;
    }
  }
  return o;
}

void native_encode(const NativeImuFrame& f, std::span<std::uint8_t, kNativeWireSize> out) {
  std::array<std::uint8_t, kNativePayloadSize> p{};
  p[0] = kNativeMagicVersion;
  p[1] = kNativeTypeImu;
  le::put_u16(&p[2], f.seq);
  le::put_u64(&p[4], f.device_time_us);
  for (int i = 0; i < 3; ++i) {
    le::put_f32(&p[12 + 4 * i], static_cast<float>(f.sample.accel[i]));
    le::put_f32(&p[24 + 4 * i], static_cast<float>(f.sample.gyro[i]));
    le::put_f32(&p[36 + 4 * i], static_cast<float>(f.sample.mag[i]));
  }
  p[48] = f.sample.mag_valid ? kNativeFlagMagValid : 0;
  le::put_u16(&p[49], crc16_ccitt_false(std::span<const std::uint8_t>(p.data(), 49)));
  // 51 bytes always encode to exactly 52 (no 254-byte run is possible).
  (void)cobs_encode(p, out.first(kNativeEncodedSize));
  out[kNativeEncodedSize] = 0x00;
}

std::optional<NativeImuFrame> NativeFrameDecoder::push(std::uint8_t byte, std::int64_t t_ns) {
  if (byte == 0x00) {
    // Back-to-back delimiters are idle filler, not empty packets.
    if (n_ == 0) return std::nullopt;
    return close_packet(t_ns);
  }
  if (n_ < window_.size()) {
    window_[(start_ + n_) % window_.size()] = byte;
    ++n_;
  } else {
    // Overlong run: the oldest byte can no longer be part of a frame.
    window_[start_] = byte;
    start_ = (start_ + 1) % window_.size();
    ++counters_.resync_bytes;
  }
  return std::nullopt;
}

std::optional<NativeImuFrame> NativeFrameDecoder::close_packet(std::int64_t t_ns) {
  std::array<std::uint8_t, kNativeEncodedSize> enc{};
  const std::size_t n = n_;
  for (std::size_t i = 0; i < n; ++i) enc[i] = window_[(start_ + i) % window_.size()];
  n_ = 0;
  start_ = 0;

  auto reject = [&](std::uint64_t& counter) -> std::optional<NativeImuFrame> {
    ++counter;
    counters_.resync_bytes += n;
    return std::nullopt;
  };

  std::array<std::uint8_t, kNativePayloadSize> p{};
  const auto len = cobs_decode(std::span<const std::uint8_t>(enc.data(), n), p);
  if (n != kNativeEncodedSize || !len || *len != kNativePayloadSize) {
    return reject(counters_.format_errors);
  }
  if (le::get_u16(&p[49]) != crc16_ccitt_false(std::span<const std::uint8_t>(p.data(), 49))) {
    return reject(counters_.crc_errors);
  }
  if (p[0] != kNativeMagicVersion) return reject(counters_.format_errors);
  if (p[1] != kNativeTypeImu) return reject(counters_.unknown_messages);

  NativeImuFrame f;
  f.seq = le::get_u16(&p[2]);
  f.device_time_us = le::get_u64(&p[4]);
  f.sample.t_ns = t_ns;
  for (int i = 0; i < 3; ++i) {
    f.sample.accel[i] = le::get_f32(&p[12 + 4 * i]);
    f.sample.gyro[i] = le::get_f32(&p[24 + 4 * i]);
    f.sample.mag[i] = le::get_f32(&p[36 + 4 * i]);
  }
  // A flagged reading that is not finite is no reading: the voter trusts
  // mag_valid (stuck detection, mag voting), and the MAVLink parser already
  // clears it for non-finite fields (found by fuzz_native_frame's invariant).
  f.sample.mag_valid = (p[48] & kNativeFlagMagValid) != 0 && f.sample.mag.allFinite();

  if (have_seq_) {
    const auto skipped =
        static_cast<std::uint16_t>(f.seq - static_cast<std::uint16_t>(last_seq_ + 1));
    if (skipped != 0) {
      ++counters_.sequence_gaps;
      counters_.frames_lost += skipped;
    }
  }
  have_seq_ = true;
  last_seq_ = f.seq;
  ++counters_.frames_ok;
  return f;
}

}  // namespace ftimu
