#include "ftimu/io/daemon/voter_loop.hpp"

#include <poll.h>
#include <unistd.h>

#include <algorithm>

#include "ftimu/io/common/clock.hpp"
#include "ftimu/io/daemon/thread_setup.hpp"

namespace ftimu::io {

namespace {
bool is_normal_or_alert(MonitorState s) {
  return s == MonitorState::kNormal || s == MonitorState::kAlert;
}

// The wire mirrors the core's state codes (monitor_state.hpp, docs/PROTOCOL.md).
using Wire = Datagram::AutomatonState;
static_assert(static_cast<std::uint8_t>(Wire::normal) == state_code(MonitorState::kNormal, {}));
static_assert(static_cast<std::uint8_t>(Wire::alert) == state_code(MonitorState::kAlert, {}));
static_assert(static_cast<std::uint8_t>(Wire::fault_on_imu_1) ==
              state_code(MonitorState::kFault, ImuSet::of(0)));
static_assert(static_cast<std::uint8_t>(Wire::fault_on_imu_2) ==
              state_code(MonitorState::kFault, ImuSet::of(1) | ImuSet::of(2)));  // the lowest
static_assert(static_cast<std::uint8_t>(Wire::fault_on_imu_3) ==
              state_code(MonitorState::kFault, ImuSet::of(2)));
static_assert(static_cast<std::uint8_t>(Wire::undecidable) ==
              state_code(MonitorState::kUndecidable, {}));
static_assert(Datagram::kMaxImus == static_cast<std::size_t>(kMaxImus));

Wire wire_state(const AutomatonReport& r) {
  return static_cast<Wire>(state_code(r));
}
}  // namespace

VoterLoop::VoterLoop(const VoterSetup& setup, std::span<FrameRing* const> rings,
                     std::span<const ImuLinkStatus* const> links, UdpPublisher& out,
                     RtLogChannel& log, int wake, int stop, FeedExchange& feeds,
                     UdpPublisher* mavlink_out)
    : setup_(setup),
      out_(out),
      log_(log),
      wake_(wake),
      stop_(stop),
      pairer_(setup.imu_count, setup.pairing, 1.0 / setup.sample_rate),
      voter_(setup.imu_count, setup.mode, setup.fdir),
      feeds_(feeds),
      mavlink_out_(mavlink_out),
      mavlink_(setup.mavlink) {
  for (std::size_t i = 0; i < rings.size() && i < kMaxImus; ++i) rings_[i] = rings[i];
  for (std::size_t i = 0; i < links.size() && i < kMaxImus; ++i) links_[i] = links[i];
  datagram_.imu_count = static_cast<std::uint8_t>(setup.imu_count);
  datagram_.condition.no_output_since_ns = 0;  // no valid output from the start on
  for (int i = 0; i < setup.imu_count; ++i) {
    const AlignmentSnapshot& a = setup.restored_alignment[static_cast<std::size_t>(i)];
    if (a.valid) voter_.restore_alignment(i, a.align.view());
  }
  if (setup.restored_learning.valid) (void)voter_.restore_learning(setup.restored_learning.bytes);
}

void VoterLoop::publish_warm(std::int64_t t_ns) {
  if (setup_.warm == nullptr || t_ns < next_warm_ns_) return;
  next_warm_ns_ = t_ns + seconds_to_ns(setup_.warm_period);
  for (int i = 0; i < setup_.imu_count; ++i) {
    AlignmentSnapshot a;
    Quat q;
    a.valid = voter_.alignment(i, q);
    if (a.valid) a.align = PlainQuat::of(q);
    setup_.warm->publish_alignment(i, a);
  }
  learning_.valid = voter_.save_learning(learning_.bytes);
  setup_.warm->publish_learning(learning_);
}

void VoterLoop::fill_health(std::int64_t now) {
  const auto r = std::memory_order_relaxed;
  const std::int64_t timeout = seconds_to_ns(setup_.link_timeout);
  for (int i = 0; i < setup_.imu_count; ++i) {
    const ImuLinkStatus& s = *links_[static_cast<std::size_t>(i)];
    DatagramImuHealth& h = datagram_.imu[static_cast<std::size_t>(i)];
    const std::int64_t last = s.last_frame_ns.load(r);
    h.present = s.open.load(r);
    h.last_sample_age_ns = last < 0 ? -1 : std::max<std::int64_t>(now - last, 0);
    h.healthy = h.present && last >= 0 && h.last_sample_age_ns <= timeout &&
                (datagram_.faulty_mask & (1u << i)) == 0;
    // The wire fields are u32 and wrap, as docs/PROTOCOL.md says.
    h.frames = static_cast<std::uint32_t>(s.frames.load(r));
    h.crc_errors = static_cast<std::uint32_t>(s.crc_errors.load(r));
    h.resync_bytes = static_cast<std::uint32_t>(s.resync_bytes.load(r));
    h.sequence_gaps = static_cast<std::uint32_t>(s.sequence_gaps.load(r));
    h.rejected = static_cast<std::uint16_t>(s.rejected());
  }
}

// publish() casts the voter's status and source onto the datagram's: the wire
// values (docs/PROTOCOL.md) are the core's, value for value, as these prove.
namespace {
template <class Wire, class Core>
constexpr bool same_value(Wire wire, Core core) {
  return static_cast<int>(wire) == static_cast<int>(core);
}
}  // namespace
static_assert(same_value(Datagram::SystemStatus::ok, OutputStatus::kOk));
static_assert(same_value(Datagram::SystemStatus::degraded, OutputStatus::kDegraded));
static_assert(same_value(Datagram::SystemStatus::no_valid_output, OutputStatus::kNoValidOutput));
static_assert(same_value(Datagram::Source::none, OutputSource::kNone));
static_assert(same_value(Datagram::Source::imu1, OutputSource::kImu1));
static_assert(same_value(Datagram::Source::imu2, OutputSource::kImu2));
static_assert(same_value(Datagram::Source::imu3, OutputSource::kImu3));
static_assert(same_value(Datagram::Source::blend, OutputSource::kBlend));

// Version 2's block (docs/PROTOCOL.md §1.8) from the voter's output.
void VoterLoop::fill_condition(const VotedAttitude& v) {
  DatagramCondition& c = datagram_.condition;
  auto source = [](std::int8_t from) {
    return static_cast<std::uint8_t>(from == SensorFeed::kOwn    ? DatagramCondition::kOwn
                                     : from == SensorFeed::kNone ? DatagramCondition::kNone
                                                                 : from + 1);
  };
  for (std::size_t k = 0; k < kMaxImus; ++k) {
    const bool configured = static_cast<int>(k) < setup_.imu_count;
    c.accel_source[k] = configured ? source(v.feeds[k].accel.from) : DatagramCondition::kOwn;
    c.mag_source[k] = configured ? source(v.feeds[k].mag.from) : DatagramCondition::kOwn;
  }
  c.heading_unaided = !v.heading_aided;
  c.heading_unaided_since_ns = v.heading_unaided_since_ns;
  c.no_output_since_ns = v.no_output_since_ns;
  c.aligning = v.aligning;
  c.aligning_since_ns = v.aligning_since_ns;
  c.mag_disturbed = v.mag_disturbed;
}

void VoterLoop::publish(const VotedAttitude* v, std::int64_t now) {
  Datagram& d = datagram_;
  if (v != nullptr) {
    d.status = static_cast<Datagram::SystemStatus>(v->status);
    d.source = static_cast<Datagram::Source>(v->source);
    d.faulty_mask = v->faulty.bits();
    d.sample_time_ns = v->t_ns;
    d.q = {v->q.w(), v->q.x(), v->q.y(), v->q.z()};
    d.euler = {v->euler.x(), v->euler.y(), v->euler.z()};
    d.rates = {v->rate.x(), v->rate.y(), v->rate.z()};
    d.specific_force = {v->specific_force.x(), v->specific_force.y(), v->specific_force.z()};
    d.accel_state = wire_state(v->automata[0]);
    d.gyro_state = wire_state(v->automata[1]);
    d.mag_state = wire_state(v->automata[2]);
    d.link_state = wire_state(v->automata[3]);
    d.reset_counter = v->reset_counter;
    d.delta_q_reset = {v->delta_q_reset.w(), v->delta_q_reset.x(), v->delta_q_reset.y(),
                       v->delta_q_reset.z()};
    fill_condition(*v);
  } else {
    // No sample from any IMU: the last attitude stays in the fields but the
    // status tells the controller not to use it.
    if (d.status != Datagram::SystemStatus::no_valid_output)
      d.condition.no_output_since_ns = d.sample_time_ns;
    d.status = Datagram::SystemStatus::no_valid_output;
    d.source = Datagram::Source::none;
  }
  fill_health(now);
  d.publish_time_ns = monotonic_ns();
  encode(d, wire_);
  if (out_.wants_version(2)) encode(d, 2, wire2_);
  const UdpPublisher::SendResult r = out_.send(wire_, wire2_);
  ++d.sequence;
  last_publish_ns_ = now;
  const auto rel = std::memory_order_relaxed;
  status_.datagrams.fetch_add(1, rel);
  if (v == nullptr) status_.idle_datagrams.fetch_add(1, rel);
  status_.faulty_mask.store(d.faulty_mask, rel);
  status_.status.store(static_cast<std::uint8_t>(d.status), rel);
  status_.source.store(static_cast<std::uint8_t>(d.source), rel);
  if (r.dropped > 0) {
    const auto n = status_.udp_dropped.fetch_add(static_cast<std::uint64_t>(r.dropped), rel) + 1;
    if (log_occurrence(n))
      log_.post(RtLogCode::kUdpDropped, RtLogLevel::kWarn, 0, 0, static_cast<std::int64_t>(n));
  }
  if (r.failed > 0) {
    const auto n = status_.udp_errors.fetch_add(static_cast<std::uint64_t>(r.failed), rel) + 1;
    if (log_occurrence(n)) {
      for (std::size_t i = 0; i < out_.size(); ++i) {
        const UdpEndpointStats s = out_.stats(i);
        if (s.errors > 0)
          log_.post(RtLogCode::kUdpError, RtLogLevel::kWarn, 0, static_cast<std::int64_t>(i),
                    s.last_error);
      }
    }
  }
  if (mavlink_out_ != nullptr) publish_mavlink(now);
}

// Each filter's feeds to its reader thread, and a log line for every change of source
// and every filter that comes back and waits to agree with the output, or rejoins it.
void VoterLoop::publish_feeds(const VotedAttitude& v) {
  feeds_.publish_feeds(v.feeds, voter_.config().reconfiguration.max_source_age);
  for (int i = 0; i < setup_.imu_count; ++i) {
    const FilterFeeds& now = v.feeds[static_cast<std::size_t>(i)];
    FilterFeeds& was = logged_feeds_[static_cast<std::size_t>(i)];
    if (now.accel.from != was.accel.from)
      log_.post(RtLogCode::kFeedChanged, RtLogLevel::kWarn, static_cast<std::uint8_t>(i), 0,
                now.accel.from);
    if (now.mag.from != was.mag.from)
      log_.post(RtLogCode::kFeedChanged, RtLogLevel::kWarn, static_cast<std::uint8_t>(i), 2,
                now.mag.from);
    was = now;
  }
  for (int i = 0; i < setup_.imu_count; ++i) {
    const bool waits = v.rejoining.contains(i), waited = logged_rejoining_.contains(i);
    if (waits == waited) continue;
    // Rejoined only if it is in the output now; else it left the candidates (isolated).
    if (waits || v.source == OutputSource::kBlend || static_cast<int>(v.source) == i + 1)
      log_.post(RtLogCode::kRejoin, RtLogLevel::kInfo, static_cast<std::uint8_t>(i), waits);
  }
  logged_rejoining_ = v.rejoining;
  if (v.mag_disturbed != logged_mag_disturbed_)
    log_.post(RtLogCode::kMagDisturbed, v.mag_disturbed ? RtLogLevel::kWarn : RtLogLevel::kInfo, 0,
              v.mag_disturbed);
  logged_mag_disturbed_ = v.mag_disturbed;
}

void VoterLoop::publish_mavlink(std::int64_t now) {
  const auto rel = std::memory_order_relaxed;
  mavlink_.step(datagram_, now, mavlink_frames_);
  for (std::size_t i = 0; i < mavlink_frames_.count; ++i) {
    const UdpPublisher::SendResult r = mavlink_out_->send(mavlink_frames_.frame[i].wire());
    status_.mavlink_frames.fetch_add(static_cast<std::uint64_t>(r.sent), rel);
    if (r.dropped > 0) {
      const auto n = status_.mavlink_dropped.fetch_add(1, rel) + 1;
      if (log_occurrence(n))
        log_.post(RtLogCode::kMavlinkDropped, RtLogLevel::kWarn, 0, static_cast<std::int64_t>(n));
    }
    if (r.failed > 0) {
      const auto n = status_.mavlink_errors.fetch_add(1, rel) + 1;
      if (log_occurrence(n))
        log_.post(RtLogCode::kMavlinkError, RtLogLevel::kWarn, 0,
                  mavlink_out_->stats(0).last_error);
    }
  }
}

void VoterLoop::beat() {
  health_.beat();
  VoterTuning t;
  if (!take_newest(tunings_, t)) return;
  // Automaton states, filters' alignment and pending sets are kept: the new
  // thresholds judge the next set.
  voter_.set_config(t.fdir);
  pairer_.set_config(t.pairing);
  setup_.fdir = t.fdir;
  setup_.pairing = t.pairing;
  health_.tuning_generation.store(t.generation, std::memory_order_release);
  log_.post(RtLogCode::kTuningApplied, RtLogLevel::kDebug, 0,
            static_cast<std::int64_t>(t.generation), 2);
}

void VoterLoop::run() {
  if (const int e = apply_thread_setup(setup_.thread); e != 0)
    log_.post(RtLogCode::kRealtimeFailed, RtLogLevel::kWarn, 0, e, 2);
  log_.post(RtLogCode::kThreadStarted, RtLogLevel::kDebug, 0, 2);
  const std::int64_t half_period = std::clamp<std::int64_t>(
      static_cast<std::int64_t>(5e8 / setup_.sample_rate), 100'000, kMaxSleepNs);
  const std::int64_t idle_period = seconds_to_ns(setup_.idle_output_period);
  last_publish_ns_ = last_voted_ns_ = monotonic_ns();
  mavlink_.set_boot_time(last_publish_ns_);
  AlignedFrames set;
  for (;;) {
    beat();
    pollfd fds[2] = {{wake_, POLLIN, 0}, {stop_, POLLIN, 0}};
    const timespec ts = to_timespec(half_period);
    (void)::ppoll(fds, 2, &ts, nullptr);
    if (fds[1].revents & POLLIN) break;
    if (fds[0].revents & POLLIN) {
      std::uint64_t n = 0;
      (void)::read(wake_, &n, sizeof n);  // resets the eventfd counter
    }
    for (int i = 0; i < setup_.imu_count; ++i) {
      FrameRing& ring = *rings_[static_cast<std::size_t>(i)];
      while (ring.pop(scratch_)) {
        if (!pairer_.push(scratch_)) status_.pair_rejected.fetch_add(1, std::memory_order_relaxed);
      }
    }
    std::int64_t now = monotonic_ns();
    while (pairer_.pop(now, set)) {
      const VotedAttitude& v = voter_.step(set);
      for (const MonitorEvent& e : voter_.events()) {
        // A link's Normal <-> Alert is one set without that IMU's sample (a frame
        // later than the pairing window): routine on a loaded computer, visible in
        // the datagram's link state, and at warning level it would flood the log
        // (a 10-minute TSan run: 1,300 such pairs, not one missed frame). Debug
        // level for those; every transition into or out of a fault stays a warning.
        const bool routine =
            e.sensor == Sensor::kLink && is_normal_or_alert(e.from) && is_normal_or_alert(e.to);
        static_assert(static_cast<int>(EventCause::kPreflight) == 1,
                      "rt_log.cpp reads cause 1 as the preflight check");
        log_.post(RtLogCode::kTransition, routine ? RtLogLevel::kDebug : RtLogLevel::kWarn, e.imu,
                  static_cast<std::int64_t>(e.sensor) | static_cast<std::int64_t>(e.unit) << 8 |
                      static_cast<std::int64_t>(e.cause) << 16,
                  (static_cast<std::int64_t>(e.from) << 8) | static_cast<std::int64_t>(e.to));
      }
      if (voter_.events_dropped() != events_dropped_) {
        events_dropped_ = voter_.events_dropped();
        log_.post(RtLogCode::kEventsDropped, RtLogLevel::kWarn, 0,
                  static_cast<std::int64_t>(events_dropped_));
      }
      publish_feeds(v);
      publish_warm(v.t_ns);
      publish(&v, now);
      idle_ = false;
      last_voted_ns_ = now;
      now = monotonic_ns();
    }
    if (now - last_publish_ns_ >= idle_period) {
      if (!idle_)
        log_.post(RtLogCode::kIdleOutput, RtLogLevel::kWarn, 0, (now - last_voted_ns_) / 1'000'000);
      idle_ = true;
      publish(nullptr, now);
    }
  }
}

}  // namespace ftimu::io
