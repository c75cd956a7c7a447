#include "ftimu/io/common/logging.hpp"

#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>
#include <memory>

#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

namespace ftimu::io {

namespace {

// "%*" → the sd-daemon(3) priority prefix of the message's level.
class SyslogPriority final : public spdlog::custom_flag_formatter {
 public:
  void format(const spdlog::details::log_msg& msg, const std::tm&,
              spdlog::memory_buf_t& dest) override {
    // trace, debug → 7 (debug); info → 6; warn → 4; error → 3; critical → 2.
    static constexpr char kPriority[] = {'7', '7', '6', '4', '3', '2', '6'};
    const auto level = static_cast<std::size_t>(msg.level);
    const char text[] = {'<', level < sizeof kPriority ? kPriority[level] : '6', '>'};
    dest.append(text, text + sizeof text);
  }
  std::unique_ptr<custom_flag_formatter> clone() const override {
    return std::make_unique<SyslogPriority>();
  }
};

}  // namespace

bool stdout_is_journal() {
  const char* stream = std::getenv("JOURNAL_STREAM");
  if (stream == nullptr) return false;
  unsigned long long dev = 0, ino = 0;
  if (std::sscanf(stream, "%llu:%llu", &dev, &ino) != 2) return false;
  struct stat st {};
  if (::fstat(1, &st) != 0) return false;
  return static_cast<unsigned long long>(st.st_dev) == dev &&
         static_cast<unsigned long long>(st.st_ino) == ino;
}

void configure_logging(const std::string& level) {
  std::shared_ptr<spdlog::logger> logger;
  if (stdout_is_journal()) {
    logger = std::make_shared<spdlog::logger>("ftimud",
                                              std::make_shared<spdlog::sinks::stdout_sink_mt>());
    auto f = std::make_unique<spdlog::pattern_formatter>();
    f->add_flag<SyslogPriority>('*').set_pattern("%*%v");
    logger->set_formatter(std::move(f));
  } else {
    logger = std::make_shared<spdlog::logger>(
        "ftimud", std::make_shared<spdlog::sinks::stdout_color_sink_mt>());
    logger->set_pattern("%Y-%m-%d %H:%M:%S.%e %^%l%$ %v");
  }
  logger->set_level(spdlog::level::from_str(level));
  // Every line reaches the journal at once: stdout to a socket or file is fully
  // buffered otherwise. Only the housekeeping and main threads log, a few
  // lines a second, so the write per line costs nothing that matters.
  logger->flush_on(spdlog::level::trace);
  spdlog::set_default_logger(logger);
}

}  // namespace ftimu::io
