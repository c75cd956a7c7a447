// The false-alarm rate of a detection threshold, from fault-free data (issue 18, items
// 1-2: "its false-alarm rate per hour of healthy flight must be stated and measured").
//
// Why a model: an alarm rate worth flying is one in tens or hundreds of hours, and a
// user's fault-free logs are minutes to an hour long. Counting the alarms a threshold
// raises on them says nothing below one per log; the tail of the healthy statistic
// does. The statistic an automaton alerts on is the disagreement over its threshold
// held for the alert window (k_Z1, eqs. 24-29), so what is modelled is its *sustained*
// level: the smallest value over each window's length.
//
// How: the sustained level's maximum over blocks of `block` seconds (block maxima,
// extreme-value theory) follows a Gumbel law for the light-tailed statistics a
// vibrating difference makes; its two parameters are fitted by probability-weighted
// moments (Hosking, Wallis and Wood 1985: closed form, no iteration, robust on a few
// tens of blocks). A level u is then exceeded in a block with probability
// p(u) = 1 − exp(−exp(−(u − μ)/β)), i.e. at p · 3600/block alarms per hour (at small
// p each such block holds one excursion). The inverse gives the level for a rate.
// The Gumbel law is an assumption about the tail; the tool that uses this states the
// extrapolation (hours of data against the hours the rate is quoted for) and counts
// the alarms that really happened beside it.
#pragma once

#include <cstdint>
#include <deque>
#include <span>
#include <vector>

namespace ftimu::detail {

struct GumbelFit {
  double location = 0.0;  // μ
  double scale = 0.0;     // β > 0
  double block_s = 0.0;   // s per block
  int blocks = 0;         // how many block maxima it was fitted on
  bool valid() const { return blocks >= 2 && scale > 0.0; }
};

// Fits the maxima of blocks of `block_s` seconds; invalid (blocks < 2) when too few.
GumbelFit fit_block_maxima(std::span<const double> maxima, double block_s);
// Alarms per hour at which the sustained statistic exceeds `level`.
double exceedance_per_hour(const GumbelFit& fit, double level);
// The level exceeded `per_hour` times per hour (per_hour > 0; capped at a block's
// worth, one exceedance in every block).
double level_for_rate(const GumbelFit& fit, double per_hour);

// The sustained level of a sampled statistic and its maxima over consecutive blocks:
// push() every sample in time order. A sample's sustained level is the smallest value
// over the last `window` (at least the sample itself), as the automaton sees it: a
// value above a threshold for less than the window raises no alarm. Only complete
// blocks are kept.
class BlockMaxima {
 public:
  BlockMaxima(double window_s, double block_s);
  void push(std::int64_t t_ns, double value);
  const std::vector<double>& maxima() const { return maxima_; }
  double largest() const { return largest_; }  // of the sustained level, every sample
  double seconds() const { return static_cast<double>(maxima_.size()) * block_s_; }

 private:
  struct Point {
    std::int64_t t_ns;
    double value;
  };
  std::int64_t window_ns_;
  double block_s_;
  std::int64_t block_ns_;
  std::deque<Point> window_;  // a monotone queue: values rise from front to back
  std::int64_t block_start_ns_ = INT64_MIN;
  double block_max_ = 0.0;
  double largest_ = 0.0;
  std::vector<double> maxima_;
};

}  // namespace ftimu::detail
