// Where ftimud's log lines go. Under systemd (stdout is the journal, as
// $JOURNAL_STREAM says) each line starts with its syslog priority, "<3>" for
// an error, which journald strips and files as the entry's priority; no time
// stamp (the journal has its own) and no colour. Elsewhere: a time stamp and
// the level name, coloured on a terminal.
#pragma once

#include <string>

namespace ftimu::io {

// True when stdout is the stream $JOURNAL_STREAM names ("device:inode").
bool stdout_is_journal();

// Sets spdlog's default logger up as above, at `level` (trace … off).
void configure_logging(const std::string& level);

}  // namespace ftimu::io
