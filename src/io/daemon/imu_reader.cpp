#include "ftimu/io/daemon/imu_reader.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>

#include "ftimu/core/fdir/imu_filter_set.hpp"
#include "ftimu/io/common/clock.hpp"
#include "ftimu/io/daemon/thread_setup.hpp"

namespace ftimu::io {

MavlinkImuFilter mavlink_filter(const DaemonDeviceConfig& d) {
  MavlinkImuFilter f;
  if (d.sysid >= 0) f.sysid = static_cast<std::uint8_t>(d.sysid);
  if (d.compid >= 0) f.compid = static_cast<std::uint8_t>(d.compid);
  f.kinds = 0;
  for (const std::string& m : d.messages) {
    if (m == "highres") f.kinds |= 1u << static_cast<unsigned>(MavImuKind::highres);
    if (m == "scaled") f.kinds |= 1u << static_cast<unsigned>(MavImuKind::scaled);
    if (m == "scaled2") f.kinds |= 1u << static_cast<unsigned>(MavImuKind::scaled2);
    if (m == "scaled3") f.kinds |= 1u << static_cast<unsigned>(MavImuKind::scaled3);
  }
  return f;
}

ImuReader::ImuReader(const ImuReaderSetup& setup, FrameRing& ring, RtLogChannel& log,
                     int wake_voter, int stop, FeedExchange& feeds)
    : setup_(setup),
      ring_(ring),
      log_(log),
      wake_voter_(wake_voter),
      stop_(stop),
      mavlink_(mavlink_filter(setup.device)),
      filter_(setup.filter),
      gate_(setup.filter.ingress),
      exchange_(feeds) {
  frame_.imu = static_cast<std::uint8_t>(setup.index);
  resume_pending_ = setup.resume_valid && setup.resume_max_age > 0.0;
}

// The warm restart: the filter goes on from the state the stopped daemon saved, if the
// first sample comes soon enough after it (its attitude is as old as the gap); else it
// levels itself on this sample, as at any cold start. Once, on the first sample.
void ImuReader::resume_filter(std::int64_t t_ns) {
  resume_pending_ = false;
  const std::int64_t last = t_ns - seconds_to_ns(1.0 / setup_.sample_rate);
  const std::int64_t age = last - setup_.resume.last_t_ns;
  const bool fresh = age >= 0 && age <= seconds_to_ns(setup_.resume_max_age);
  const bool resumed = fresh && filter_.resume(setup_.resume, last);
  log_.post(resumed ? RtLogCode::kFilterResumed : RtLogCode::kFilterNotResumed, RtLogLevel::kInfo,
            frame_.imu, age / 1'000'000);
}

// The voter's feeds for this filter, when they changed, and the newest readings of the
// IMUs they name (two atomic loads and a few words per such IMU: wait-free).
const FeedInput* ImuReader::take_feeds() {
  const int i = setup_.index;
  if (exchange_.take_feeds(i, feeds_version_, feeds_, max_source_age_s_))
    apply_seed(filter_, feeds_.seed, seeded_);  // a restarted filter starts aligned
  if (feeds_.accel.own() && feeds_.mag.own()) return nullptr;
  for (const SensorFeed* f : {&feeds_.accel, &feeds_.mag})
    if (f->from >= 0 && f->from < kMaxImus && f->from != i)
      exchange_.read_source(f->from, sources_[static_cast<std::size_t>(f->from)]);
  feed_input_ = {&feeds_, std::span<const SourceSample>(sources_), &feeder_, max_source_age_s_};
  return &feed_input_;
}

bool ImuReader::wait(std::int64_t ns) {
  const std::int64_t until = monotonic_ns() + ns;
  for (std::int64_t left = ns; left > 0; left = until - monotonic_ns()) {
    if (wait_readable(stop_, std::min(left, kMaxSleepNs))) return false;
    beat();
  }
  return true;
}

void ImuReader::beat() {
  health_.beat();
  ReaderTuning t;
  if (!take_newest(tunings_, t)) return;
  filter_.set_config(t.filter);  // state kept; new tunings from the next sample
  gate_.set_config(t.filter.ingress);
  setup_.filter = t.filter;
  health_.tuning_generation.store(t.generation, std::memory_order_release);
  log_.post(RtLogCode::kTuningApplied, RtLogLevel::kDebug, frame_.imu,
            static_cast<std::int64_t>(t.generation));
}

// The gate's verdict into the link's counters and, for the 1st, 2nd, 4th ... refusal,
// one log line with the reason (a flood of bad samples cannot flood the log ring).
void ImuReader::note_ingress(const IngressCounters& before) {
  const IngressCounters& now = gate_.counters();
  const auto rel = std::memory_order_relaxed;
  auto note = [&](std::uint64_t was, std::uint64_t is, std::atomic<std::uint64_t>& counter,
                  SampleVerdict why) {
    if (is == was) return;
    counter.fetch_add(is - was, rel);
    const std::uint64_t n = status_.rejected() + status_.mag_dropped.load(rel);
    if (log_occurrence(n))
      log_.post(RtLogCode::kSampleRejected, RtLogLevel::kWarn, frame_.imu,
                static_cast<std::int64_t>(why), static_cast<std::int64_t>(n));
  };
  note(before.not_finite, now.not_finite, status_.rejected_not_finite, SampleVerdict::kNotFinite);
  note(before.out_of_range, now.out_of_range, status_.rejected_range, SampleVerdict::kOutOfRange);
  note(before.gyro_step, now.gyro_step, status_.rejected_gyro_step, SampleVerdict::kGyroStep);
  note(before.mag_dropped, now.mag_dropped, status_.mag_dropped, SampleVerdict::kAccepted);
}

void ImuReader::reset_parsers() {
  gate_.restart();  // a new connection: no last sample to compare the gyro with
  const MavlinkCounters& m = mavlink_.counters();
  mav_base_.frames_ok += m.frames_ok;
  mav_base_.crc_errors += m.crc_errors;
  mav_base_.header_errors += m.header_errors;
  mav_base_.resync_bytes += m.resync_bytes;
  mav_base_.sequence_gaps += m.sequence_gaps;
  mav_base_.frames_lost += m.frames_lost;
  filtered_base_ += mavlink_.filtered_out();
  const NativeCounters& n = native_.counters();
  nat_base_.frames_ok += n.frames_ok;
  nat_base_.crc_errors += n.crc_errors;
  nat_base_.format_errors += n.format_errors + n.unknown_messages;
  nat_base_.resync_bytes += n.resync_bytes;
  nat_base_.sequence_gaps += n.sequence_gaps;
  nat_base_.frames_lost += n.frames_lost;
  // A half-received frame of the old connection must not be glued to new bytes.
  mavlink_ = MavlinkImuStream(mavlink_filter(setup_.device));
  native_ = NativeFrameDecoder();
}

void ImuReader::publish_counters() {
  const auto r = std::memory_order_relaxed;
  if (setup_.device.protocol == ImuProtocol::kMavlink) {
    const MavlinkCounters& m = mavlink_.counters();
    status_.frames.store(mav_base_.frames_ok + m.frames_ok, r);
    status_.crc_errors.store(mav_base_.crc_errors + m.crc_errors, r);
    status_.format_errors.store(mav_base_.header_errors + m.header_errors, r);
    status_.resync_bytes.store(mav_base_.resync_bytes + m.resync_bytes, r);
    status_.sequence_gaps.store(mav_base_.sequence_gaps + m.sequence_gaps, r);
    status_.frames_lost.store(mav_base_.frames_lost + m.frames_lost, r);
    status_.filtered_out.store(filtered_base_ + mavlink_.filtered_out(), r);
  } else {
    const NativeCounters& n = native_.counters();
    status_.frames.store(nat_base_.frames_ok + n.frames_ok, r);
    status_.crc_errors.store(nat_base_.crc_errors + n.crc_errors, r);
    status_.format_errors.store(nat_base_.format_errors + n.format_errors + n.unknown_messages, r);
    status_.resync_bytes.store(nat_base_.resync_bytes + n.resync_bytes, r);
    status_.sequence_gaps.store(nat_base_.sequence_gaps + n.sequence_gaps, r);
    status_.frames_lost.store(nat_base_.frames_lost + n.frames_lost, r);
  }
}

// The samples of one read are collected, stamped together (stamp_read: device time
// plus the board-to-host offset of the least-delayed reads), then stepped.
void ImuReader::collect(const ImuSample& sample, std::uint64_t device_time_us,
                        std::int64_t read_ns) {
  if (chunk_size_ == chunk_.size()) flush_chunk(read_ns);
  chunk_[chunk_size_++] = {sample, device_time_us};
}

void ImuReader::flush_chunk(std::int64_t read_ns) {
  const std::span<ReadSample> chunk(chunk_.data(), chunk_size_);
  const ReadStamps st = stamp_read(chunk, read_ns, clock_);
  const auto rel = std::memory_order_relaxed;
  if (st.clamped > 0) {
    const std::uint64_t n = status_.stamps_clamped.fetch_add(st.clamped, rel) + st.clamped;
    if (log_occurrence(n))
      log_.post(RtLogCode::kStampClamped, RtLogLevel::kInfo, frame_.imu,
                static_cast<std::int64_t>(n));
  }
  // The stamps absorb a board clock that went back (they only increase); the log says.
  if (st.clock_jumped) {
    const std::uint64_t n = status_.clock_jumps.fetch_add(1, rel) + 1;
    if (log_occurrence(n))
      log_.post(RtLogCode::kClockJumped, RtLogLevel::kWarn, frame_.imu,
                static_cast<std::int64_t>(n));
  }
  for (const ReadSample& s : chunk) on_sample(s.sample, read_ns);
  chunk_size_ = 0;
}

void ImuReader::on_sample(const ImuSample& s, std::int64_t read_ns) {
  if (resume_pending_) resume_filter(s.t_ns);
  const std::uint32_t resets_before = filter_.counters().initialisations;
  const IngressCounters before = gate_.counters();
  const bool accepted = step_frame(gate_, filter_, s, frame_, take_feeds());
  note_ingress(before);
  if (!accepted) {
    // The frame arrived (the link is not silent); its sample is missing to the voter.
    status_.last_frame_ns.store(read_ns, std::memory_order_relaxed);
    return;
  }
  if (frame_.filter_resets != resets_before) {
    status_.filter_resets.store(frame_.filter_resets, std::memory_order_relaxed);
    log_.post(RtLogCode::kFilterReset, RtLogLevel::kInfo, frame_.imu, frame_.filter_resets);
  }
  status_.last_frame_ns.store(read_ns, std::memory_order_relaxed);
  exchange_.publish_source(setup_.index, frame_.sample);
  if (setup_.warm != nullptr && s.t_ns >= next_warm_ns_ && filter_.initialized()) {
    setup_.warm->publish_filter(setup_.index, filter_.state());  // ~1 KB copy, 5 Hz
    next_warm_ns_ = s.t_ns + seconds_to_ns(setup_.warm_period);
  }
  if (!ring_.push(frame_)) {
    const auto n = status_.ring_full.fetch_add(1, std::memory_order_relaxed) + 1;
    // Power-of-two counts only: a stuck voter must not flood the log ring.
    if (log_occurrence(n))
      log_.post(RtLogCode::kFrameRingFull, RtLogLevel::kWarn, frame_.imu,
                static_cast<std::int64_t>(n));
  }
}

void ImuReader::process(std::span<const std::uint8_t> bytes, std::int64_t t_ns) {
  if (setup_.device.protocol == ImuProtocol::kMavlink) {
    mavlink_.feed(bytes, t_ns,
                  [&](const MavlinkImuReading& r) { collect(r.sample, r.device_time_us, t_ns); });
  } else {
    native_.feed(bytes, t_ns,
                 [&](const NativeImuFrame& f) { collect(f.sample, f.device_time_us, t_ns); });
  }
  flush_chunk(t_ns);
}

void ImuReader::run() {
  if (const int e = apply_thread_setup(setup_.thread); e != 0)
    log_.post(RtLogCode::kRealtimeFailed, RtLogLevel::kWarn, frame_.imu, e, 1);
  log_.post(RtLogCode::kThreadStarted, RtLogLevel::kDebug, frame_.imu, 1);
  const std::uint64_t kWake = 1;
  std::array<std::uint8_t, 1024> buf{};
  const std::int64_t backoff_min = seconds_to_ns(setup_.backoff_min);
  const std::int64_t backoff_max = seconds_to_ns(setup_.backoff_max);
  const std::int64_t timeout = seconds_to_ns(setup_.link_timeout);
  std::int64_t backoff = backoff_min;
  bool failed_before = false;
  for (;;) {
    beat();
    if (!port_.is_open()) {
      if (const std::error_code e = port_.open(setup_.device.path, setup_.device.baud)) {
        // Log the first failure of a series and then only when the wait grows.
        if (!failed_before || backoff < backoff_max)
          log_.post(RtLogCode::kLinkOpenFailed,
                    failed_before ? RtLogLevel::kDebug : RtLogLevel::kWarn, frame_.imu, e.value(),
                    backoff / 1'000'000);
        failed_before = true;
        if (!wait(backoff)) break;
        backoff = std::min(backoff * 2, backoff_max);
        continue;
      }
      failed_before = false;
      backoff = backoff_min;
      reset_parsers();
      clock_.locked = false;  // a replugged board may have restarted its clock
      opened_ns_ = monotonic_ns();
      silent_ = false;
      status_.open.store(true, std::memory_order_relaxed);
      status_.opens.fetch_add(1, std::memory_order_relaxed);
      log_.post(RtLogCode::kLinkOpened, RtLogLevel::kInfo, frame_.imu);
      (void)::write(wake_voter_, &kWake, sizeof kWake);
    }
    const SerialPort::ReadResult r = port_.read(buf, std::min(timeout, kMaxSleepNs), stop_);
    if (r.status == SerialPort::ReadStatus::kWoken) break;
    if (r.status == SerialPort::ReadStatus::kLost) {
      port_.close();
      status_.open.store(false, std::memory_order_relaxed);
      status_.losses.fetch_add(1, std::memory_order_relaxed);
      log_.post(RtLogCode::kLinkLost, RtLogLevel::kError, frame_.imu, r.error);
      (void)::write(wake_voter_, &kWake, sizeof kWake);
      if (!wait(backoff_min)) break;
      continue;
    }
    const std::int64_t now = monotonic_ns();
    if (r.status == SerialPort::ReadStatus::kData) {
      status_.bytes.fetch_add(r.bytes, std::memory_order_relaxed);
      const std::uint64_t before = status_.frames.load(std::memory_order_relaxed);
      process({buf.data(), r.bytes}, now);
      publish_counters();
      if (status_.frames.load(std::memory_order_relaxed) != before) {
        (void)::write(wake_voter_, &kWake, sizeof kWake);
        if (silent_) log_.post(RtLogCode::kLinkResumed, RtLogLevel::kInfo, frame_.imu);
        silent_ = false;
      }
    }
    const std::int64_t last = status_.last_frame_ns.load(std::memory_order_relaxed);
    const std::int64_t since = now - std::max(last, opened_ns_);
    if (!silent_ && since > timeout) {
      silent_ = true;
      status_.silences.fetch_add(1, std::memory_order_relaxed);
      log_.post(RtLogCode::kLinkSilent, RtLogLevel::kWarn, frame_.imu, since / 1'000'000);
    }
  }
  port_.close();
  status_.open.store(false, std::memory_order_relaxed);
}

}  // namespace ftimu::io
